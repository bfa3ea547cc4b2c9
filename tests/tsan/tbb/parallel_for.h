// tests/tsan/tbb/parallel_for.h — TSan stand-in for TBB (tests/tsan/README.md):
// chunks of the grain size (ranges) or of one index, on the pool.
#pragma once

#include <algorithm>
#include <cstddef>

#include "tbb/blocked_range.h"
#include "tbb/detail_tsan_pool.h"

namespace tbb {

template <typename Value, typename Body>
void parallel_for(const blocked_range<Value>& range, const Body& body) {
  if (range.empty()) return;
  const size_t n = range.size(), grain = range.grainsize();
  const size_t chunks = (n + grain - 1) / grain;
  tsan_detail::GetPool().Run(chunks, tsan_detail::ActiveParallelism(), [&](size_t k) {
    const Value lo = range.begin() + Value(k * grain);
    const Value hi = k + 1 == chunks ? range.end() : lo + Value(grain);
    body(blocked_range<Value>(lo, hi, grain));
  });
}

template <typename Index, typename Function>
void parallel_for(Index first, Index last, const Function& f) {
  if (!(first < last)) return;
  const size_t n = size_t(last - first);
  tsan_detail::GetPool().Run(n, tsan_detail::ActiveParallelism(),
                             [&](size_t k) { f(Index(first + Index(k))); });
}

}  // namespace tbb
