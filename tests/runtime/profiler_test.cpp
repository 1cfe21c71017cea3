// SPDX-License-Identifier: Apache-2.0
// Profiler: GPU timestamps are positive and consistent with wall time; tables and traces.
#include "runtime/profiler.h"

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "host/selfcheck/saxpy.h"
#include "tests/support/vk_test.h"

namespace vkt {
namespace {

class ProfilerTest : public test::VulkanTest {};

TEST_F(ProfilerTest, GpuRegionsArePositiveAndWithinWallTime) {
  if (!ctx().info().timestamps) GTEST_SKIP() << "device without timestamps";
  const uint32_t n = 1 << 20;
  auto x = test::random_floats(n, 1), y = test::random_floats(n, 2);
  Buffer<float> bx(ctx(), std::span<const float>(x)), by(ctx(), std::span<const float>(y));
  Kernel k(ctx(), "saxpy", {256, 1, 1});
  CommandList list(ctx());
  list.begin();
  for (int i = 0; i < 5; ++i) {
    list.begin_region("saxpy");
    list.dispatch(k, {&bx, &by}, selfcheck::SaxpyPush{n, 0.5f}, {n});
    list.end_region();
  }
  list.begin_region("tail");
  list.dispatch(k, {&bx, &by}, selfcheck::SaxpyPush{n, 0.5f}, {n});
  list.end_region();
  list.end();
  Profiler p;
  auto t0 = std::chrono::steady_clock::now();
  list.run(&p);
  double wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  ASSERT_EQ(p.passes().size(), 2u);
  const PassStats& s = p.passes()[0];
  EXPECT_EQ(s.name, "saxpy");
  EXPECT_EQ(s.calls, 5u);
  EXPECT_GT(s.total_ms, 0.0);
  EXPECT_GT(s.max_ms, 0.0);
  EXPECT_LE(s.max_ms, s.total_ms);
  EXPECT_NEAR(s.mean_ms() * 5, s.total_ms, 1e-9);
  double gpu_sum = s.total_ms + p.passes()[1].total_ms;
  EXPECT_LE(gpu_sum, wall_ms * 1.05 + 0.05) << "GPU time cannot exceed the wall time around it";
  EXPECT_LE(list.last_gpu_ms(), wall_ms * 1.05 + 0.05);
  EXPECT_GE(list.last_gpu_ms(), s.total_ms * 0.99);
}

TEST(ProfilerCpu, TableJsonAndTrace) {
  Profiler p;
  { Profiler::CpuScope a(&p, "binning"); }
  p.record("sweep", 1.0, 2.0, "gpu");
  p.record("sweep", 3.0, 4.0, "gpu");
  auto j = p.passes_json();
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[1]["name"], "sweep");
  EXPECT_EQ(j[1]["calls"], 2);
  EXPECT_DOUBLE_EQ(j[1]["total_ms"].get<double>(), 6.0);
  EXPECT_DOUBLE_EQ(j[1]["mean_ms"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(j[1]["max_ms"].get<double>(), 4.0);
  std::ostringstream table;
  p.print_table(table);
  EXPECT_NE(table.str().find("sweep"), std::string::npos);

  std::string path = test::temp_dir("trace") + "/t.json";
  p.write_trace(path);
  std::ifstream in(path);
  auto trace = nlohmann::json::parse(in);
  ASSERT_TRUE(trace.contains("traceEvents"));
  int complete = 0;
  for (auto& e : trace["traceEvents"]) complete += e["ph"] == "X";
  EXPECT_EQ(complete, 3);
  EXPECT_THROW(p.write_trace("/nonexistent-dir/x/t.json"), std::runtime_error);
}

// A list recorded again with other regions reports only the new recording's (its region
// entries are reused, not cleared: CommandList keeps their names' storage).
TEST_F(ProfilerTest, ARerecordedListReportsOnlyItsNewRegions) {
  if (!ctx().info().timestamps) GTEST_SKIP() << "device without timestamps";
  const uint32_t n = 1 << 12;
  auto x = test::random_floats(n, 3), y = test::random_floats(n, 4);
  Buffer<float> bx(ctx(), std::span<const float>(x)), by(ctx(), std::span<const float>(y));
  Kernel k(ctx(), "saxpy", {256, 1, 1});
  CommandList list(ctx());
  for (const std::vector<const char*>& names :
       {std::vector<const char*>{"a_region_name_longer_than_sso", "second", "third"},
        std::vector<const char*>{"x"}}) {
    list.begin();
    for (const char* name : names) {
      list.begin_region(name);
      list.dispatch(k, {&bx, &by}, selfcheck::SaxpyPush{n, 0.5f}, {n});
      list.end_region();
    }
    list.end();
    Profiler p;
    list.run(&p);
    ASSERT_EQ(p.passes().size(), names.size());
    for (size_t i = 0; i < names.size(); ++i) {
      EXPECT_EQ(p.passes()[i].name, names[i]);
      EXPECT_EQ(p.passes()[i].calls, 1u);
    }
  }
}

// zero(): the passes stay, their figures start again (what a classifier does per scan);
// Profiler(false) keeps the table and no trace events.
TEST(ProfilerCpu, ZeroKeepsThePassesAndATableOnlyProfilerKeepsNoEvents) {
  Profiler p(false);
  p.record("bin_points_scatter", 0, 2.0);
  p.record("cell_features_clear", 2, 1.0, "gpu");
  p.record("bin_points_scatter", 3, 4.0);
  EXPECT_TRUE(p.events().empty());
  ASSERT_EQ(p.passes().size(), 2u);
  EXPECT_EQ(p.passes()[0].calls, 2u);
  EXPECT_DOUBLE_EQ(p.passes()[0].total_ms, 6.0);
  EXPECT_DOUBLE_EQ(p.passes()[0].max_ms, 4.0);
  p.zero();
  ASSERT_EQ(p.passes().size(), 2u);
  for (const PassStats& s : p.passes()) {
    EXPECT_EQ(s.calls, 0u) << s.name;
    EXPECT_EQ(s.total_ms, 0.0) << s.name;
    EXPECT_EQ(s.max_ms, 0.0) << s.name;
  }
  p.record("cell_features_clear", 5, 0.5);
  EXPECT_EQ(p.passes()[1].calls, 1u);
  EXPECT_DOUBLE_EQ(p.passes()[1].total_ms, 0.5);
  Profiler traced;
  traced.record("a", 0, 1.0);
  traced.zero();
  EXPECT_TRUE(traced.events().empty());
  EXPECT_EQ(traced.passes().size(), 1u);
}

TEST(ProfilerCpu, NullProfilerScopeIsANoOp) {
  Profiler::CpuScope s(nullptr, "nothing");
  SUCCEED();
}

}  // namespace
}  // namespace vkt
