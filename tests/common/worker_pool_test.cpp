// SPDX-License-Identifier: Apache-2.0
// WorkerPool: every part runs once a job, on size() distinct threads (part 0 on the caller's),
// many jobs in a row, the split covers a range in order, an exception reaches the caller;
// warm_for (threads kept spinning) changes no job, ends early with warm_for(0) and never holds up
// the pool's destruction.
#include "host/common/worker_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace vkt {
namespace {

TEST(WorkerPool, EveryPartRunsOnceAJobOnItsOwnThread) {
  for (int threads : {1, 2, 4}) {
    WorkerPool pool(threads);
    ASSERT_EQ(pool.size(), threads);
    for (int job = 0; job < 200; ++job) {
      std::vector<std::atomic<int>> runs(size_t(pool.size()));
      std::vector<std::thread::id> ids(size_t(pool.size()));
      pool.run([&](int t) {
        runs[size_t(t)]++;
        ids[size_t(t)] = std::this_thread::get_id();
      });
      for (auto& r : runs) EXPECT_EQ(r.load(), 1);
      EXPECT_EQ(ids[0], std::this_thread::get_id()) << "part 0 runs on the caller's thread";
      EXPECT_EQ(std::set<std::thread::id>(ids.begin(), ids.end()).size(), size_t(threads));
    }
  }
}

TEST(WorkerPool, ZeroTakesTheHardwareThreadsAndTheSplitCoversTheRange) {
  WorkerPool pool(0);
  EXPECT_GE(pool.size(), 1);
  EXPECT_LE(pool.size(), WorkerPool::kMaxThreads);
  for (int n : {0, 1, 7, 200}) {
    for (int parts : {1, 2, 3, 16}) {
      int next = 0;
      for (int t = 0; t < parts; ++t) {
        const auto [a, b] = WorkerPool::split(n, t, parts);
        EXPECT_EQ(a, next);
        EXPECT_GE(b, a);
        next = b;
      }
      EXPECT_EQ(next, n);
    }
  }
}

TEST(WorkerPool, APartsExceptionReachesTheCallerAndThePoolGoesOn) {
  WorkerPool pool(3);
  EXPECT_THROW(pool.run([](int t) {
    if (t == 2) throw std::runtime_error("part 2");
  }),
               std::runtime_error);
  std::atomic<int> sum{0};
  pool.run([&](int t) { sum += t; });
  EXPECT_EQ(sum.load(), 0 + 1 + 2);
}

TEST(WorkerPool, WarmForRunsEveryJobAsWithoutIt) {
  using namespace std::chrono_literals;
  for (int threads : {1, 2, 3}) {
    WorkerPool pool(threads);
    for (int job = 0; job < 100; ++job) {
      if (job % 3 == 0) pool.warm_for(job % 2 ? 0us : 20000us);  // on, off, between jobs too
      std::vector<std::atomic<int>> runs(size_t(pool.size()));
      std::vector<std::thread::id> ids(size_t(pool.size()));
      pool.run([&](int t) {
        runs[size_t(t)]++;
        ids[size_t(t)] = std::this_thread::get_id();
      });
      for (auto& r : runs) ASSERT_EQ(r.load(), 1) << threads << " threads, job " << job;
      EXPECT_EQ(std::set<std::thread::id>(ids.begin(), ids.end()).size(), size_t(threads));
      if (job % 10 == 5) std::this_thread::sleep_for(1ms);  // past the short spin: asleep, woken
    }
    pool.warm_for(0us);
  }
}

TEST(WorkerPool, AWarmPoolIsDestroyedAtOnceAndAColdOneWakesForAJob) {
  using namespace std::chrono_literals;
  const auto start = std::chrono::steady_clock::now();
  {
    WorkerPool pool(2);
    pool.warm_for(std::chrono::microseconds(std::chrono::seconds(60)));
    std::this_thread::sleep_for(5ms);  // the thread is spinning now
  }
  // The destructor stops a spinning thread, not after the minute warm_for asked for.
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(30));
  WorkerPool pool(2);
  pool.warm_for(5ms);
  std::this_thread::sleep_for(20ms);  // the deadline has passed: the thread sleeps again
  std::atomic<int> sum{0};
  pool.run([&](int t) { sum += t + 1; });
  EXPECT_EQ(sum.load(), 1 + 2);
}

}  // namespace
}  // namespace vkt
