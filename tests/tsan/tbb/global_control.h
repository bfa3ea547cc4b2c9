// tests/tsan/tbb/global_control.h — TSan stand-in for TBB (tests/tsan/README.md).
#pragma once

#include <algorithm>
#include <cstddef>
#include <mutex>

#include "tbb/detail_tsan_pool.h"

namespace tbb {

class global_control {
 public:
  enum parameter { max_allowed_parallelism, thread_stack_size };
  global_control(parameter p, size_t value) : parameter_(p), value_(value) {
    if (p != max_allowed_parallelism) return;
    tsan_detail::Limits& l = tsan_detail::GetLimits();
    std::lock_guard<std::mutex> lock(l.mutex);
    l.values.push_back(std::max<size_t>(1, value));
  }
  ~global_control() {
    if (parameter_ != max_allowed_parallelism) return;
    tsan_detail::Limits& l = tsan_detail::GetLimits();
    std::lock_guard<std::mutex> lock(l.mutex);
    auto it = std::find(l.values.rbegin(), l.values.rend(), std::max<size_t>(1, value_));
    if (it != l.values.rend()) l.values.erase(std::next(it).base());
  }
  global_control(const global_control&) = delete;
  global_control& operator=(const global_control&) = delete;
  static size_t active_value(parameter p) {
    return p == max_allowed_parallelism ? tsan_detail::ActiveParallelism() : 0;
  }

 private:
  parameter parameter_;
  size_t value_;
};

}  // namespace tbb
