// SPDX-License-Identifier: Apache-2.0
#include "host/common/worker_pool.h"

#include <algorithm>

namespace vkt {
namespace {
// A short busy wait before sleeping: a scan's jobs follow each other within microseconds, and
// waking a sleeping thread (a futex and, in a VM, an interrupt to an idle vCPU) took longer than
// a Gibbs phase's work, so that two threads were no faster than one (perf/results/
// real-terrain.md, "The CPU path's threads"). About 50 us; then the thread sleeps on the
// condition variable, so an idle pool costs nothing.
constexpr int kSpins = 2000;
inline void relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#else
  std::this_thread::yield();
#endif
}
int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

void WorkerPool::warm_for(std::chrono::microseconds d) {
  if (size_ == 1) return;
  const int64_t until = now_ns() + std::chrono::duration_cast<std::chrono::nanoseconds>(d).count();
  {
    std::lock_guard lock(mutex_);  // a thread between its test and its wait sees it
    warm_until_ns_.store(until, std::memory_order_release);
  }
  if (d.count() > 0) start_.notify_all();
}

bool WorkerPool::warm() const { return now_ns() < warm_until_ns_.load(std::memory_order_acquire); }

WorkerPool::WorkerPool(int threads) {
  if (threads <= 0) threads = int(std::max(1u, std::thread::hardware_concurrency()));
  size_ = std::min(threads, kMaxThreads);
  threads_.reserve(size_t(size_ - 1));
  for (int t = 1; t < size_; ++t) threads_.emplace_back([this, t] { worker(t); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stop_.store(true);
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
  fn_ = fn;
  job_ = job;
  error_ = nullptr;
  pending_.store(size_ - 1, std::memory_order_relaxed);
  warm_until_ns_.store(0, std::memory_order_relaxed);  // the job warm_for was for has come
  {
    std::lock_guard lock(mutex_);
    generation_.fetch_add(1, std::memory_order_release);  // publishes fn_, job_, pending_
  }
  start_.notify_all();
  run_part(0);
  for (int i = 0; i < kSpins && pending_.load(std::memory_order_acquire) != 0; ++i) relax();
  if (pending_.load(std::memory_order_acquire) != 0) {
    std::unique_lock lock(mutex_);
    done_.wait(lock, [this] { return pending_.load(std::memory_order_acquire) == 0; });
  }
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void WorkerPool::worker(int t) {
  uint64_t seen = 0;
  for (;;) {
    // Spin: kSpins pauses, and on while warm_for's deadline is ahead (the clock read once in 64).
    for (int64_t i = 0;
         generation_.load(std::memory_order_acquire) == seen &&
         !stop_.load(std::memory_order_relaxed) && (i < kSpins || (i % 64 != 0 || warm()));
         ++i)
      relax();
    if (generation_.load(std::memory_order_acquire) == seen &&
        !stop_.load(std::memory_order_relaxed)) {
      std::unique_lock lock(mutex_);
      start_.wait(lock, [&] {
        return stop_.load(std::memory_order_relaxed) ||
               generation_.load(std::memory_order_acquire) != seen || warm();
      });
    }
    if (stop_.load()) return;
    if (generation_.load(std::memory_order_acquire) == seen) continue;  // woken to spin
    seen = generation_.load(std::memory_order_acquire);
    run_part(t);
    if (pending_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard lock(mutex_);  // the caller may be between its test and its wait
      done_.notify_one();
    }
  }
}

}  // namespace vkt
