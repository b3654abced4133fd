#pragma once
// A fixed set of threads running queued jobs in FIFO order.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace lsp::planner {

class WorkerPool {
 public:
  /// threads: number of workers, >= 1.
  explicit WorkerPool(int threads);
  /// Runs the jobs still queued, then joins.
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Queues a job; a job must not throw (an escaping exception is logged and dropped).
  void submit(std::function<void()> job);
  /// Stops accepting jobs, finishes the queued ones and joins the threads. Idempotent.
  void shutdown();
  int size() const { return static_cast<int>(threads_.size()); }

 private:
  void run();

  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::function<void()>> jobs_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace lsp::planner
