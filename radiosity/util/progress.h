// radiosity/util/progress.h — a terminal progress bar for long solves.
//
// Shows the unshot fraction on a log scale between its start and the
// convergence target, shots per second and an ETA (EstimateSecondsLeft: the
// recent exponential decay rate of the unshot power; or, for the display
// pass, the fraction of tiles rendered and a linear ETA). Draws to stderr only when
// stderr is a terminal and the caller did not ask for quiet; redraws at most
// ten times a second.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace beamrad {

struct ProgressSample {
  double shots = 0, unshot = 0, seconds = 0;
};

/// Seconds until the unshot fraction reaches `target`, from samples in the order taken:
/// log(unshot) fitted as a straight line in the shots over the most recent half of them (the
/// recent decay rate), extrapolated to `target`, at the recent seconds per shot. Progressive
/// refinement's decay slows as the unshot light spreads over more patches: extrapolating
/// the average rate since the start (the first shots, of the emitters, are the steepest)
/// promises too early an end and keeps growing; the recent rate does much less so. Negative
/// when it cannot tell yet (too few shots, or no decay).
double EstimateSecondsLeft(const std::vector<ProgressSample>& samples, double target);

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
  std::vector<ProgressSample> samples_;  ///< one per new shot count, thinned to ≤ 1024
};

}  // namespace beamrad
