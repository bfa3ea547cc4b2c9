// radiosity/util/progress.h — a terminal progress bar for long solves.
//
// Shows the unshot fraction on a log scale between its start and the
// convergence target, shots per second and an ETA (EstimateSecondsLeft: the
// recent exponential decay rate of the unshot power; or, for the display
// pass, the fraction of tiles rendered and a linear ETA). Draws to stderr only when
// stderr is a terminal and the caller did not ask for quiet; redraws at most
// ten times a second.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <mutex>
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

/// One redraw of a linear bar: "\rLABEL [=====>    ]  42.0% | DETAIL | ETA 12s   "; the ETA is
/// elapsed · (1 − f) / f, "--" below 2 % and at the end.
std::string FormatFractionLine(const std::string& label, double fraction, const std::string& detail,
                               double elapsed_s);
/// One redraw of the solve's bar: progress on a log scale from `start` (the unshot fraction
/// at 0 %, 1 before any shot) to `target`; `seconds_left` < 0 prints "ETA --".
std::string FormatSolveLine(const std::string& label, double unshot_fraction, double start,
                            double target, double shots_per_second, double seconds_left);

/// What a long phase (meshing, the sensors' gather) tells its caller: the fraction done, rising
/// to exactly 1 at its end, and a detail for the bar ("120/4000 surfaces"). Called by one thread
/// at a time; it must not change what the phase computes.
using ProgressCallback = std::function<void(double fraction, const std::string& detail)>;

/// Counts the items of a phase done by parallel workers and reports them to a ProgressCallback
/// (null: nothing, at the cost of one atomic add an item). Add() is thread-safe and never waits:
/// a worker reports only when no other is reporting (try_lock) and the permille done has changed,
/// so at most about 1000 reports a phase, and the fraction reported never goes down. done/total
/// is mapped onto [lo, hi] (one phase of several); Finish() reports hi.
class ProgressCounter {
 public:
  ProgressCounter(const ProgressCallback* callback, size_t total, std::string what, double lo = 0,
                  double hi = 1);
  void Add(size_t items = 1);
  void Finish();

 private:
  void Report(size_t done);
  const ProgressCallback* callback_;
  size_t total_;
  std::string what_;
  double lo_, hi_;
  std::atomic<size_t> done_{0};
  std::mutex report_;
  size_t last_permille_ = SIZE_MAX;  ///< under report_
};

class ProgressBar {
 public:
  /// enabled = false makes every call a no-op; AutoEnabled(quiet) tests isatty(stderr).
  /// `out` (default stderr) is where it draws: tests pass a file as a fake terminal.
  explicit ProgressBar(bool enabled, std::string label = "solve", std::FILE* out = nullptr);
  static bool AutoEnabled(bool quiet);
  /// The solve's bar: `unshot_fraction` on a log scale from 1 (no shot yet; so a resumed
  /// solve starts where its checkpoint was, not at 0 %) to `target`.
  void Update(double unshot_fraction, double target, uint64_t shots);
  /// Linear progress (e.g. the display pass: tiles done / tiles), with an ETA; `detail` is shown
  /// after the bar.
  void UpdateFraction(double fraction, const std::string& detail);
  /// UpdateFraction as a ProgressCallback (empty when disabled: the phase skips its reports). The
  /// bar must outlive the phase.
  ProgressCallback Callback();
  /// Ends the line (if anything was drawn); the destructor does it too, so that an error thrown
  /// during the phase starts on a line of its own.
  void Finish();
  ~ProgressBar() { Finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

 private:
  bool enabled_;
  std::string label_;
  std::FILE* out_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  uint64_t first_shots_ = UINT64_MAX;  ///< the shot count of the first Update (resumed: > 0)
  bool drawn_ = false;
  std::vector<ProgressSample> samples_;  ///< one per new shot count, thinned to ≤ 1024
};

}  // namespace beamrad
