// SPDX-License-Identifier: Apache-2.0
// A fixed set of threads that run one job at a time over the parts [0, size()): the CPU path's
// cell features, feature energies and Gibbs phases, split by rows. Made once (a classifier owns
// one): running a job allocates nothing (the ROS node's no-allocation-per-message test) and
// starts no thread. The calling thread does part 0 itself. Every job here splits work whose
// results do not depend on the split (per-cell values, exact integer sums, counter-based random
// numbers), so the labels are the same for any number of threads (tests/common).
#pragma once
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

namespace vkt {

class WorkerPool {
 public:
  /// The most threads a pool starts (`threads` <= 0 takes hardware_concurrency() up to this).
  static constexpr int kMaxThreads = 16;

  /// `threads` parts: 1 starts no thread; <= 0 one a hardware thread (at most kMaxThreads).
  explicit WorkerPool(int threads = 1);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// How many parts a job is split into (the caller's thread included).
  int size() const { return size_; }

  /// Runs job(t) for every part t in [0, size()), part 0 on the calling thread, and returns when
  /// all have returned. An exception thrown by a part is rethrown here (the first one).
  /// Not reentrant: one job at a time, from one thread.
  template <class Job>
  void run(Job&& job) {
    using J = std::remove_reference_t<Job>;
    run_erased([](void* j, int t) { (*static_cast<J*>(j))(t); },
               const_cast<void*>(static_cast<const void*>(&job)));
  }

  /// Keeps the threads awake until the next job, for at most `d` from now: a sleeping thread is
  /// woken and spins instead of sleeping, so that a job that comes within `d` finds it running;
  /// that job ends the warm spell (after it the threads spin briefly and sleep as always). For a
  /// caller that knows a job is near after an idle spell (the ROS node, as a cloud arrives after
  /// 90 ms without one: it calls this before reading the cloud). warm_for(0) ends it early. Jobs
  /// and results are unaffected; the cost is the spinning threads' CPU time until the job.
  /// Call it from the thread that calls run().
  void warm_for(std::chrono::microseconds d);

  /// Part t of `parts` of the range [0, n): [first, second), contiguous and in order.
  static std::pair<int, int> split(int n, int t, int parts) {
    return {int(int64_t(n) * t / parts), int(int64_t(n) * (t + 1) / parts)};
  }

 private:
  void run_erased(void (*fn)(void*, int), void* job);
  void worker(int t);
  void run_part(int t);
  bool warm() const;  // warm_for's deadline is ahead

  int size_ = 1;
  std::vector<std::thread> threads_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  void (*fn_)(void*, int) = nullptr;
  void* job_ = nullptr;
  std::atomic<uint64_t> generation_{0};  // one a job: a worker runs each generation once
  std::atomic<int> pending_{0};          // workers still in the current job
  std::atomic<bool> stop_{false};
  std::atomic<int64_t> warm_until_ns_{0};  // steady_clock: idle threads spin until then or a job
  std::exception_ptr error_;               // written under mutex_, read by the caller after the job
};

}  // namespace vkt
