// radiosity/util/timer.h — wall-clock timing of phases (monotonic clock).
#pragma once

#include <chrono>

namespace beamrad {

using Clock = std::chrono::steady_clock;

/// Seconds elapsed since `since` on the monotonic clock.
inline double SecondsSince(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

}  // namespace beamrad
