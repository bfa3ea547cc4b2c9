// tests/util/progress_test.cpp — the solve's ETA model (radiosity/util/progress.h).
#include "util/progress.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <thread>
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

std::string Bar(int filled) {  // the 30-character bar of a progress line
  std::string bar(size_t(filled), '=');
  if (filled < 30) bar += '>';
  bar.resize(30, ' ');
  return "[" + bar + "]";
}

// The printer's text, against the rule it states: a linear bar of 30 with the elapsed-time ETA.
TEST(ProgressLine, FractionLineGivesTheBarPercentAndLinearEta) {
  const std::string half = FormatFractionLine("render", 0.5, "3/6 tiles", 10);
  EXPECT_EQ(half, "\rrender " + Bar(15) + "  50.0% | 3/6 tiles | ETA 10s   ");
  const std::string quarter = FormatFractionLine("sensors", 0.25, "25/100 points", 3);
  EXPECT_NE(quarter.find(Bar(7)), std::string::npos) << quarter;    // int(0.25·30) = 7
  EXPECT_NE(quarter.find("ETA 9s"), std::string::npos) << quarter;  // 3 · 0.75 / 0.25
  EXPECT_NE(FormatFractionLine("mesh", 0.01, "", 5).find("ETA --"), std::string::npos);
  EXPECT_NE(FormatFractionLine("mesh", 1, "", 5).find(Bar(30) + " 100.0%"), std::string::npos);
}

// The solve's bar is on a log scale from `start` to the target.
TEST(ProgressLine, SolveLineIsLogarithmicFromTheStart) {
  // 1 → 0.01: 0.1 is half way.
  const std::string line = FormatSolveLine("solve", 0.1, 1.0, 0.01, 12.5, 42);
  EXPECT_EQ(line, "\rsolve " + Bar(15) + " unshot 10.000% |   12.5 shots/s | ETA 42s   ");
  EXPECT_NE(FormatSolveLine("solve", 0.1, 1.0, 0.01, 1, -1).find("ETA --"), std::string::npos);
  // 1 → 0.001: 0.01 is two thirds.
  EXPECT_NE(FormatSolveLine("solve", 0.01, 1.0, 0.001, 1, 1).find(Bar(20)), std::string::npos);
}

// A bar drawing into a fake terminal (a file): a solve resumed at 10 % unshot of a 1 %
// target starts its bar half way, not at 0 %; a disabled bar draws nothing.
TEST(ProgressBar, ResumedSolveStartsAtItsProgressAndDisabledDrawsNothing) {
  std::FILE* terminal = std::tmpfile();
  ASSERT_NE(terminal, nullptr);
  {
    ProgressBar bar(true, "solve", terminal);
    bar.Update(0.1, 0.01, 500);  // the first update after --resume (500 shots done before)
    bar.Finish();
  }
  ProgressBar quiet(false, "solve", terminal);
  quiet.Update(0.05, 0.01, 501);
  quiet.UpdateFraction(0.5, "x");
  quiet.Finish();
  std::rewind(terminal);
  std::string text;
  char buffer[512];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, terminal)) > 0) text.append(buffer, n);
  std::fclose(terminal);
  EXPECT_EQ(text.rfind("\rsolve " + Bar(15) + " unshot 10.000% |", 0), 0u) << text;
  EXPECT_EQ(text.back(), '\n');                               // Finish ends the line
  EXPECT_EQ(text.find("5.000%"), std::string::npos) << text;  // the disabled bar's
  EXPECT_EQ(std::count(text.begin(), text.end(), '\r'), 1) << text;
}

// The counter of a parallel phase: from several threads at once the fractions told never go
// down, map onto [lo, hi] and end at hi; at most one report a permille; none without a callback.
TEST(ProgressCounter, ParallelAddsReportRisingFractionsEndingAtHi) {
  std::vector<double> told;
  std::vector<std::string> details;
  const ProgressCallback callback = [&](double f, const std::string& d) {
    told.push_back(f);  // the counter calls one at a time
    details.push_back(d);
  };
  constexpr size_t kItems = 20000;
  ProgressCounter counter(&callback, kItems, "things", 0.25, 0.75);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (size_t i = 0; i < kItems / 4; ++i) counter.Add();
    });
  for (std::thread& t : threads) t.join();
  counter.Finish();
  ASSERT_FALSE(told.empty());
  EXPECT_LE(told.size(), 1002u);
  for (size_t i = 0; i < told.size(); ++i) {
    EXPECT_GE(told[i], 0.25);
    EXPECT_LE(told[i], 0.75);
    if (i > 0) {
      EXPECT_GE(told[i], told[i - 1]) << i;
    }
  }
  EXPECT_EQ(told.back(), 0.75);
  EXPECT_EQ(details.back(), "20000/20000 things");

  const ProgressCallback none;
  ProgressCounter silent(&none, 10, "x");  // an empty callback: Add and Finish do nothing
  silent.Add();
  silent.Finish();
  ProgressCounter null(nullptr, 10, "x");
  null.Add();
  null.Finish();
  // A disabled bar gives an empty callback (the phases skip their reports), an enabled one draws.
  EXPECT_FALSE(ProgressBar(false, "mesh").Callback());
  std::FILE* terminal = std::tmpfile();
  ASSERT_NE(terminal, nullptr);
  {
    ProgressBar bar(true, "mesh", terminal);
    bar.Callback()(1, "3/3 surfaces");
  }  // the destructor ends the line
  std::rewind(terminal);
  char buffer[256] = {};
  const size_t n = std::fread(buffer, 1, sizeof buffer - 1, terminal);
  std::fclose(terminal);
  EXPECT_EQ(std::string(buffer, n), FormatFractionLine("mesh", 1, "3/3 surfaces", 0) + "\n");
}

}  // namespace
}  // namespace beamrad
