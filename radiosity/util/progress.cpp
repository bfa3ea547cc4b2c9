#include "util/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace beamrad {

ProgressBar::ProgressBar(bool enabled, std::string label)
    : enabled_(enabled), label_(std::move(label)), start_(std::chrono::steady_clock::now()) {}

bool ProgressBar::AutoEnabled(bool quiet) {
  return !quiet && isatty(fileno(stderr));
}

namespace {

// "[=====>    ]" for progress in [0, 1], and the ETA extrapolated from the elapsed time.
void BarAndEta(double progress, double elapsed, std::string* bar, char (&eta)[32]) {
  std::snprintf(eta, sizeof eta, "--");
  if (progress > 0.02 && progress < 1)
    std::snprintf(eta, sizeof eta, "%.0fs", elapsed * (1 - progress) / progress);
  constexpr int kWidth = 30;
  const int filled = int(progress * kWidth);
  bar->assign(size_t(filled), '=');
  if (filled < kWidth) *bar += '>';
  bar->resize(kWidth, ' ');
}

}  // namespace

void ProgressBar::Update(double unshot_fraction, double target, uint64_t shots) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (start_fraction_ < 0) start_fraction_ = std::max(unshot_fraction, target * 1.0000001);
  if (drawn_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  drawn_ = true;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  // Progress on a log scale: unshot power decays roughly exponentially with shots.
  double progress = 0;
  const double span = std::log(start_fraction_) - std::log(target);
  if (unshot_fraction > 0 && span > 0)
    progress = std::clamp((std::log(start_fraction_) - std::log(unshot_fraction)) / span, 0.0, 1.0);
  else if (unshot_fraction <= 0)
    progress = 1;
  std::string bar;
  char eta[32];
  BarAndEta(progress, elapsed, &bar, eta);
  std::fprintf(stderr, "\r%s [%s] unshot %6.3f%% | %6.1f shots/s | ETA %s   ", label_.c_str(),
               bar.c_str(), 100 * unshot_fraction, elapsed > 0 ? shots / elapsed : 0.0, eta);
  std::fflush(stderr);
}

void ProgressBar::UpdateFraction(double fraction, const std::string& detail) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_draw_ < std::chrono::milliseconds(100) && fraction < 1) return;
  last_draw_ = now;
  drawn_ = true;
  const double progress = std::clamp(fraction, 0.0, 1.0);
  std::string bar;
  char eta[32];
  BarAndEta(progress, std::chrono::duration<double>(now - start_).count(), &bar, eta);
  std::fprintf(stderr, "\r%s [%s] %5.1f%% | %s | ETA %s   ", label_.c_str(), bar.c_str(),
               100 * progress, detail.c_str(), eta);
  std::fflush(stderr);
}

void ProgressBar::Finish() {
  if (enabled_ && drawn_) std::fprintf(stderr, "\n");
  drawn_ = false;
}

}  // namespace beamrad
