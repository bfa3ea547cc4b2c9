// radiosity/util/progress.h — a terminal progress bar for long solves.
//
// Shows the unshot fraction on a log scale between its start and the
// convergence target, shots per second and an ETA extrapolated from the
// recent exponential decay of the unshot power (or, for the display pass, the
// fraction of tiles rendered and a linear ETA). Draws to stderr only when
// stderr is a terminal and the caller did not ask for quiet; redraws at most
// ten times a second.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace beamrad {

class ProgressBar {
 public:
  /// enabled = false makes every call a no-op; AutoEnabled(quiet) tests isatty(stderr).
  explicit ProgressBar(bool enabled, std::string label = "solve");
  static bool AutoEnabled(bool quiet);
  void Update(double unshot_fraction, double target, uint64_t shots);
  /// Linear progress (e.g. the display pass: tiles done / tiles), with an ETA; `detail` is shown
  /// after the bar.
  void UpdateFraction(double fraction, const std::string& detail);
  void Finish();

 private:
  bool enabled_;
  std::string label_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  double start_fraction_ = -1;
  bool drawn_ = false;
};

}  // namespace beamrad
