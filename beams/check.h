// beams/check.h — invariant checks, the base every beamrad library shares.
//
//   BEAMRAD_CHECK(cond, what)   always on: a broken invariant of the
//                               algorithm (energy that went negative, an
//                               index out of range) stops the program with
//                               the condition, the file:line and `what`,
//                               instead of producing garbage.
//   BEAMRAD_DCHECK(cond, what)  on in debug builds (no NDEBUG) and in the
//                               sanitizer builds (BEAMRAD_DCHECKS, set by
//                               -DBEAMRAD_SANITIZE=ON), off in Release:
//                               checks too costly for the inner loops.
//
// These are for programming errors only; bad input is reported with
// InputError (radiosity/util/error.h) and a file:line.
#pragma once

#include <cstdio>
#include <cstdlib>

namespace beamrad {

[[noreturn]] inline void CheckFailed(const char* condition, const char* file, int line,
                                     const char* what) {
  std::fprintf(stderr, "beamrad: internal error: %s:%d: check failed: %s (%s)\n", file, line,
               condition, what);
  std::abort();
}

}  // namespace beamrad

#define BEAMRAD_CHECK(cond, what) \
  ((cond) ? (void)0 : ::beamrad::CheckFailed(#cond, __FILE__, __LINE__, what))

#if !defined(NDEBUG) || defined(BEAMRAD_DCHECKS)
#define BEAMRAD_DCHECK(cond, what) BEAMRAD_CHECK(cond, what)
#else
#define BEAMRAD_DCHECK(cond, what) ((void)0)
#endif
