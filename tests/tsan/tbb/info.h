// tests/tsan/tbb/info.h — TSan stand-in for TBB (tests/tsan/README.md).
#pragma once

#include "tbb/detail_tsan_pool.h"

namespace tbb {
namespace info {
inline int default_concurrency() {
  return tsan_detail::HardwareThreads();
}
}  // namespace info
}  // namespace tbb
