// SPDX-License-Identifier: Apache-2.0
// `bench scans --interval-ms` (perf/ros_latency.py's paced bench: the classifier called as the
// ROS node calls it, a cloud every 100 ms): the idle time is between the calls and not in the
// per-scan time; the JSON states it; a bad value is one error line. Simulated scans.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/vk_test.h"

namespace vkt::ros {
namespace {
namespace fs = std::filesystem;
using test::run_vkterrain;

TEST(BenchScans, IntervalIdlesBetweenCallsAndIsNotTimed) {
  const std::string dir = test::temp_dir("bench_interval");
  auto r = run_vkterrain("simulate scan --seed 3 --out " + dir + "/sim");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string bench = "bench scans " + dir + "/sim/scan.bin --backend cpu --json --repeat 4";
  const auto start = std::chrono::steady_clock::now();
  r = run_vkterrain(bench + " --interval-ms 400");
  const double wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["interval_ms"].get<double>(), 400.0);
  EXPECT_EQ(j["repeat"].get<int>(), 4);
  EXPECT_GE(wall_ms, 3 * 400.0) << "three idle spells between four calls";
  // Not in the per-scan time: no call took the 400 ms idle (a scan takes far less).
  EXPECT_LT(j["per_scan_ms"]["min"].get<double>(), 400.0);
  r = run_vkterrain(bench);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["interval_ms"].get<double>(), 0.0);  // back to back
  for (const char* bad : {"-1", "x", "10001", "nan"}) {
    r = run_vkterrain(bench + " --interval-ms " + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_EQ(test::lines(r.err).size(), 1u) << r.err;
    EXPECT_NE(r.err.find("--interval-ms"), std::string::npos) << r.err;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace vkt::ros
