// tests/util/progress_test.cpp — the solve's ETA model (radiosity/util/progress.h).
#include "util/progress.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

namespace beamrad {
namespace {

// u(n) for n = 1 … shots, at s seconds a shot.
std::vector<ProgressSample> Decay(int shots, const std::function<double(double)>& u, double s) {
  std::vector<ProgressSample> samples;
  for (int n = 1; n <= shots; ++n) samples.push_back({double(n), u(n), s * n});
  return samples;
}

TEST(SolveEta, ExponentialDecayIsExtrapolatedExactly) {
  // 0.5·e^(−0.02 n) reaches 1e-3 at n = ln(500)/0.02 ≈ 310.7 shots; at 0.1 s a shot from 100.
  const auto u = [](double n) { return 0.5 * std::exp(-0.02 * n); };
  const double expected = (std::log(500.0) / 0.02 - 100) * 0.1;
  EXPECT_NEAR(EstimateSecondsLeft(Decay(100, u, 0.1), 1e-3), expected, 1e-6 * expected);
}

// A slowing decay, u = e^(−0.3 √n), reaches 1e-3 at n = (ln(1000)/0.3)² ≈ 530 shots. The
// ETA of the average rate since the start (the bar's old one) promised an end far too early
// and kept moving it; the recent rate's estimate is nearer the truth at every point.
TEST(SolveEta, RecentRateIsNearerTheTruthThanTheAverageRate) {
  const auto u = [](double n) { return std::exp(-0.3 * std::sqrt(n)); };
  const double target = 1e-3, true_finish = std::pow(std::log(1000.0) / 0.3, 2);
  const std::vector<ProgressSample> all = Decay(520, u, 1);
  for (int n : {50, 100, 200, 400}) {
    const std::vector<ProgressSample> so_far(all.begin(), all.begin() + n);
    const double left = EstimateSecondsLeft(so_far, target);
    ASSERT_GE(left, 0) << n;
    const double finish = so_far.back().seconds + left;
    const double progress =
        std::log(all.front().unshot / so_far.back().unshot) / std::log(all.front().unshot / target);
    const double average_rate_finish = so_far.back().seconds / progress;
    EXPECT_LT(std::fabs(finish - true_finish), std::fabs(average_rate_finish - true_finish))
        << "at shot " << n << ": " << finish << " vs " << average_rate_finish;
  }
}

TEST(SolveEta, CannotTellWithoutADecay) {
  const auto half = [](double n) { return 0.5 / n; };
  EXPECT_LT(EstimateSecondsLeft(Decay(5, half, 1), 1e-3), 0);  // too few shots
  EXPECT_LT(EstimateSecondsLeft(Decay(
                                    50, [](double) { return 0.5; }, 1),
                                1e-3),
            0);
  EXPECT_EQ(EstimateSecondsLeft(Decay(
                                    50, [](double) { return 1e-4; }, 1),
                                1e-3),
            0);  // there
}

}  // namespace
}  // namespace beamrad
