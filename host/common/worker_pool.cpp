// SPDX-License-Identifier: Apache-2.0
#include "host/common/worker_pool.h"

#include <algorithm>

namespace vkt {

WorkerPool::WorkerPool(int threads) {
  if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
  size_ = std::min(threads, kMaxThreads);
  threads_.reserve(size_t(size_ - 1));
  for (int t = 1; t < size_; ++t) threads_.emplace_back([this, t] { worker(t); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (auto& th : threads_) th.join();
}

void WorkerPool::run_part(int t) {
  try {
    fn_(job_, t);
  } catch (...) {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = std::current_exception();
  }
}

void WorkerPool::run_erased(void (*fn)(void*, int), void* job) {
  if (size_ == 1) {
    fn(job, 0);
    return;
  }
  {
    std::lock_guard lock(mutex_);
    fn_ = fn;
    job_ = job;
    pending_ = size_ - 1;
    error_ = nullptr;
    ++generation_;
  }
  start_.notify_all();
  run_part(0);
  std::unique_lock lock(mutex_);
  done_.wait(lock, [this] { return pending_ == 0; });
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void WorkerPool::worker(int t) {
  uint64_t seen = 0;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    run_part(t);
    bool last;
    {
      std::lock_guard lock(mutex_);
      last = --pending_ == 0;
    }
    if (last) done_.notify_one();
  }
}

}  // namespace vkt
