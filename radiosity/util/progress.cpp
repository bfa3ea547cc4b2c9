#include "util/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>

namespace beamrad {

ProgressBar::ProgressBar(bool enabled, std::string label, std::FILE* out)
    : enabled_(enabled),
      label_(std::move(label)),
      out_(out ? out : stderr),
      start_(std::chrono::steady_clock::now()) {}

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

std::string FormatFractionLine(const std::string& label, double fraction, const std::string& detail,
                               double elapsed_s) {
  const double progress = std::clamp(fraction, 0.0, 1.0);
  std::string bar;
  char eta[32];
  BarAndEta(progress, elapsed_s, &bar, eta);
  char line[512];
  std::snprintf(line, sizeof line, "\r%s [%s] %5.1f%% | %s | ETA %s   ", label.c_str(), bar.c_str(),
                100 * progress, detail.c_str(), eta);
  return line;
}

std::string FormatSolveLine(const std::string& label, double unshot_fraction, double start,
                            double target, double shots_per_second, double seconds_left) {
  // Progress on a log scale: unshot power decays roughly exponentially with shots.
  double progress = 0;
  start = std::max(start, target * 1.0000001);
  const double span = std::log(start) - std::log(target);
  if (unshot_fraction > 0 && span > 0)
    progress = std::clamp((std::log(start) - std::log(unshot_fraction)) / span, 0.0, 1.0);
  else if (unshot_fraction <= 0)
    progress = 1;
  std::string bar;
  char eta[32];
  BarAndEta(progress, 0, &bar, eta);
  if (seconds_left >= 0)
    std::snprintf(eta, sizeof eta, "%.0fs", seconds_left);
  else
    std::snprintf(eta, sizeof eta, "--");
  char line[512];
  std::snprintf(line, sizeof line, "\r%s [%s] unshot %6.3f%% | %6.1f shots/s | ETA %s   ",
                label.c_str(), bar.c_str(), 100 * unshot_fraction, shots_per_second, eta);
  return line;
}

double EstimateSecondsLeft(const std::vector<ProgressSample>& samples, double target) {
  if (samples.size() < 8 || !(target > 0)) return -1;
  const ProgressSample& last = samples.back();
  if (last.unshot <= target) return 0;
  double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0;
  const ProgressSample* first = nullptr;
  for (const ProgressSample& s : samples) {
    if (s.shots < 0.5 * last.shots || !(s.unshot > 0)) continue;
    if (!first) first = &s;
    const double x = s.shots, y = std::log(s.unshot);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    n += 1;
  }
  if (n < 4 || !first || !(last.shots > first->shots)) return -1;
  const double denominator = n * sxx - sx * sx;
  if (!(denominator > 0)) return -1;
  const double rate = (n * sxy - sx * sy) / denominator;  // d log(unshot) / d shot
  if (!(rate < -1e-12)) return -1;                        // no decay to speak of
  const double shots_left = (std::log(target) - std::log(last.unshot)) / rate;
  const double seconds_per_shot = (last.seconds - first->seconds) / (last.shots - first->shots);
  const double left = std::max(0.0, shots_left) * seconds_per_shot;
  return std::isfinite(left) ? left : -1;
}

void ProgressBar::Update(double unshot_fraction, double target, uint64_t shots) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (first_shots_ == UINT64_MAX) first_shots_ = shots;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  if (samples_.empty() || double(shots) > samples_.back().shots) {
    samples_.push_back({double(shots), unshot_fraction, elapsed});
    if (samples_.size() > 1024) {  // keep every other one: the fit needs the shape, not all
      std::vector<ProgressSample> thinned;
      for (size_t i = 0; i < samples_.size(); i += 2) thinned.push_back(samples_[i]);
      if (thinned.back().shots != samples_.back().shots) thinned.push_back(samples_.back());
      samples_ = std::move(thinned);
    }
  }
  if (drawn_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  drawn_ = true;
  const double rate = elapsed > 0 ? double(shots - first_shots_) / elapsed : 0.0;
  std::fputs(FormatSolveLine(label_, unshot_fraction, 1.0, target, rate,
                             EstimateSecondsLeft(samples_, target))
                 .c_str(),
             out_);
  std::fflush(out_);
}

void ProgressBar::UpdateFraction(double fraction, const std::string& detail) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (drawn_ && now - last_draw_ < std::chrono::milliseconds(100) && fraction < 1) return;
  last_draw_ = now;
  drawn_ = true;
  std::fputs(FormatFractionLine(label_, fraction, detail,
                                std::chrono::duration<double>(now - start_).count())
                 .c_str(),
             out_);
  std::fflush(out_);
}

ProgressCounter::ProgressCounter(const ProgressCallback* callback, size_t total, std::string what,
                                 double lo, double hi)
    : callback_(callback && *callback ? callback : nullptr),
      total_(total),
      what_(std::move(what)),
      lo_(lo),
      hi_(hi) {}

void ProgressCounter::Add(size_t items) {
  if (!callback_) return;
  done_.fetch_add(items, std::memory_order_relaxed);
  std::unique_lock<std::mutex> lock(report_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  // Read under the lock: the counter only grows, so the reports never go down.
  Report(std::min(done_.load(std::memory_order_relaxed), total_));
}

void ProgressCounter::Finish() {
  if (!callback_) return;
  std::lock_guard<std::mutex> lock(report_);
  last_permille_ = SIZE_MAX;
  Report(total_);
}

void ProgressCounter::Report(size_t done) {
  const size_t permille = total_ > 0 ? done * 1000 / total_ : 1000;
  if (permille == last_permille_) return;
  last_permille_ = permille;
  const double f = total_ > 0 ? double(done) / double(total_) : 1.0;
  (*callback_)(done == total_ ? hi_ : lo_ + (hi_ - lo_) * f,
               std::to_string(done) + "/" + std::to_string(total_) + " " + what_);
}

ProgressCallback ProgressBar::Callback() {
  if (!enabled_) return {};
  return [this](double fraction, const std::string& detail) { UpdateFraction(fraction, detail); };
}

void ProgressBar::Finish() {
  if (enabled_ && drawn_) std::fputs("\n", out_);
  drawn_ = false;
}

}  // namespace beamrad
