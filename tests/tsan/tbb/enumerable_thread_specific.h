// tests/tsan/tbb/enumerable_thread_specific.h — TSan stand-in for TBB
// (tests/tsan/README.md): one T per thread that asks (default-constructed, or
// a copy of the exemplar given to the constructor, as TBB's), in a deque
// (stable references), found under a mutex.
#pragma once

#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

namespace tbb {

template <typename T>
class enumerable_thread_specific {
 public:
  using iterator = typename std::deque<T>::iterator;
  using const_iterator = typename std::deque<T>::const_iterator;

  enumerable_thread_specific() = default;
  explicit enumerable_thread_specific(const T& exemplar) : exemplar_(exemplar) {}
  enumerable_thread_specific(const enumerable_thread_specific&) = delete;
  enumerable_thread_specific& operator=(const enumerable_thread_specific&) = delete;

  T& local() {
    bool exists;
    return local(exists);
  }
  T& local(bool& exists) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto [it, inserted] = index_.emplace(std::this_thread::get_id(), values_.size());
    exists = !inserted;
    if (inserted) {
      if (exemplar_)
        values_.push_back(*exemplar_);
      else
        values_.emplace_back();
    }
    return values_[it->second];
  }
  size_t size() const { return values_.size(); }
  bool empty() const { return values_.empty(); }
  void clear() {
    values_.clear();
    index_.clear();
  }
  iterator begin() { return values_.begin(); }
  iterator end() { return values_.end(); }
  const_iterator begin() const { return values_.begin(); }
  const_iterator end() const { return values_.end(); }

 private:
  std::mutex mutex_;
  std::deque<T> values_;
  std::map<std::thread::id, size_t> index_;
  std::optional<T> exemplar_;
};

}  // namespace tbb
