// tests/tsan/tbb/detail_tsan_pool.h — the worker pool behind the TSan
// stand-ins for TBB (tests/tsan/README.md). Header-only; inline statics are
// shared by every translation unit.
#pragma once

#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace tbb {
namespace tsan_detail {

// At least 2, so that there is something to race even on one core.
inline int HardwareThreads() {
  return int(std::max(2u, std::thread::hardware_concurrency()));
}

// global_control's stack of max_allowed_parallelism values (the smallest wins).
struct Limits {
  std::mutex mutex;
  std::vector<size_t> values;
};
inline Limits& GetLimits() {
  static Limits limits;
  return limits;
}
inline size_t ActiveParallelism() {
  Limits& l = GetLimits();
  std::lock_guard<std::mutex> lock(l.mutex);
  size_t v = size_t(HardwareThreads());
  for (size_t x : l.values) v = std::min(v, x);
  return std::max<size_t>(1, v);
}

inline thread_local bool t_inside_body = false;

class Pool {
 public:
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }

  // Runs chunk(k) for k in [0, chunks) on `threads` threads (the caller
  // included), chunk k on participant k mod threads: every participant really
  // runs (TSan only sees races between accesses that happen on two threads).
  void Run(size_t chunks, size_t threads, const std::function<void(size_t)>& chunk) {
    if (chunks == 0) return;
    if (t_inside_body || threads <= 1 || chunks == 1) {  // nested or serial: inline
      const bool was_inside = t_inside_body;
      t_inside_body = true;
      for (size_t k = 0; k < chunks; ++k) chunk(k);
      t_inside_body = was_inside;
      return;
    }
    std::lock_guard<std::mutex> one_job(run_mutex_);
    const size_t helpers = std::min(threads, chunks) - 1;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      while (workers_.size() < helpers) workers_.emplace_back([this] { WorkerLoop(); });
      job_ = &chunk;
      chunks_ = chunks;
      participants_ = helpers + 1;
      next_seat_ = 1;
      finished_ = 0;
      ++generation_;
    }
    wake_.notify_all();
    Work(0);
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return finished_ == helpers; });
    job_ = nullptr;
  }

 private:
  void Work(size_t seat) {
    const bool was_inside = t_inside_body;
    t_inside_body = true;
    for (size_t k = seat; k < chunks_; k += participants_) (*job_)(k);
    t_inside_body = was_inside;
  }

  void WorkerLoop() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      wake_.wait(lock, [&] { return stop_ || next_seat_ < participants_; });
      if (stop_) return;
      const size_t seat = next_seat_++;
      lock.unlock();
      Work(seat);
      lock.lock();
      ++finished_;
      done_.notify_all();
    }
  }

  std::mutex run_mutex_, mutex_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> workers_;
  const std::function<void(size_t)>* job_ = nullptr;
  size_t chunks_ = 0, participants_ = 0, next_seat_ = 0, finished_ = 0;
  uint64_t generation_ = 0;
  bool stop_ = false;
};

inline Pool& GetPool() {
  static Pool pool;
  return pool;
}

}  // namespace tsan_detail
}  // namespace tbb
