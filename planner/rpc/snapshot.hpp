#pragma once
// An immutable state shared by concurrent readers and replaced whole: readers take a shared_ptr and
// keep using what they took, so requests in flight finish on the snapshot they started with.

#include <memory>
#include <mutex>

namespace lsp::planner {

template <class T>
class Snapshot {
 public:
  explicit Snapshot(std::shared_ptr<const T> initial = nullptr) : current_(std::move(initial)) {}

  /// The current snapshot (may be null before the first set).
  std::shared_ptr<const T> get() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return current_;
  }

  /// Makes `next` current. The previous snapshot dies when its last reader lets go, outside the lock.
  void set(std::shared_ptr<const T> next) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      current_.swap(next);
    }
  }

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const T> current_;
};

}  // namespace lsp::planner
