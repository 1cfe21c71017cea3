// SPDX-License-Identifier: Apache-2.0
// Issue 31: "no allocation per message once warm". Every operator new of this test binary is
// counted. NodeCore on the Vulkan path (lavapipe here) classifies the same cloud a few times;
// once warm, neither the node's layer (the reader, the occupancy and labelled-cloud buffers) nor
// the library's classifier under it (TerrainClassifier with the same options, counted alone)
// may allocate: no per-scan strings, keys, timestamp arrays or ground-plane arrays (runtime/,
// host/sensors keep theirs). Counted: our C++ allocations; the driver's own (lavapipe's malloc)
// are not ours. The CPU path allocates per scan by design (terrain_classifier.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstdio>
#include <new>

#include "host/grid/class_model.h"
#include "host/mrf/classify_options.h"
#include "host/mrf/terrain_classifier.h"
#include "host/sim/scan_sim.h"
#include "ros/core/cloud2.h"
#include "ros/core/node_core.h"

namespace {
std::atomic<size_t> g_news{0};
std::atomic<bool> g_trap{false};
}  // namespace

// The replacements below pair malloc with free; GCC 12 flags the inlined free as mismatched with
// the new-expression it sees (a false positive for replaced global operators).
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

// Every form of the global operators is replaced, so that whatever a library allocates with
// (LLVM in lavapipe uses the nothrow form) is freed by the matching replacement: under ASan a
// block from its own nothrow new freed by ours was an alloc-dealloc mismatch (asan-all).
namespace {
void* counted_malloc(size_t n) noexcept {
  ++g_news;
  if (g_trap && std::getenv("VKT_TRAP_NEW")) __builtin_trap();  // gdb: who allocates
  return std::malloc(n ? n : 1);
}
void* counted_aligned(size_t n, std::align_val_t a) noexcept {
  ++g_news;
  const size_t align = std::max(size_t(a), sizeof(void*));
  return std::aligned_alloc(align, (std::max<size_t>(n, 1) + align - 1) / align * align);
}
}  // namespace

void* operator new(size_t n) {
  if (void* p = counted_malloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n) {
  if (void* p = counted_malloc(n)) return p;
  throw std::bad_alloc();
}
void* operator new(size_t n, const std::nothrow_t&) noexcept { return counted_malloc(n); }
void* operator new[](size_t n, const std::nothrow_t&) noexcept { return counted_malloc(n); }
void* operator new(size_t n, std::align_val_t a) {
  if (void* p = counted_aligned(n, a)) return p;
  throw std::bad_alloc();
}
void* operator new[](size_t n, std::align_val_t a) {
  if (void* p = counted_aligned(n, a)) return p;
  throw std::bad_alloc();
}
void* operator new(size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_aligned(n, a);
}
void* operator new[](size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return counted_aligned(n, a);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, size_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

namespace vkt::ros {
namespace {

// A simulated scan as an unorganised PointCloud2 of x, y, z, intensity floats (16-byte points).
struct SimCloud {
  explicit SimCloud(uint64_t seed) {
    sim::ScanSimOptions so;
    so.seed = seed;
    scan = sim::simulate_scan(so);
    view.height = 1;
    view.width = uint32_t(scan.points.size());
    view.point_step = 16;
    view.row_step = 16 * view.width;
    view.fields = fields.data();
    view.field_count = fields.size();
    view.data = reinterpret_cast<const uint8_t*>(scan.points.data());
    view.size = scan.points.size() * 16;
  }
  SimCloud(const SimCloud&) = delete;  // the view points into this object's vectors
  SimCloud& operator=(const SimCloud&) = delete;
  sim::SimulatedScan scan;
  std::vector<Cloud2Field> fields = {{"x", 0, kFloat32, 1},
                                     {"y", 4, kFloat32, 1},
                                     {"z", 8, kFloat32, 1},
                                     {"intensity", 12, kFloat32, 1}};
  Cloud2View view;
};

TEST(NodeAlloc, NodeLayerAllocatesNothingPerCloudOnceWarmOnVulkan) {
  // The validation layer (ctest turns it on) is C++ and allocates per command through the
  // operator new counted here: this count is ours, so the layer is off for this case (every
  // other case, and the graph test, runs the same path with it on).
  setenv("VKTERRAIN_VALIDATION", "0", 1);
  const SimCloud input(2);
  const sim::SimulatedScan& scan = input.scan;
  const Cloud2View& v = input.view;
  std::unique_ptr<NodeCore> core;
  try {
    core = std::make_unique<NodeCore>(Parameters{{"backend", "vulkan"}, {"model", "sim"}});
  } catch (const std::exception& e) {
    GTEST_SKIP() << "no Vulkan device: " << e.what();
  }
  CloudError e;
  for (int k = 0; k < 2; ++k) ASSERT_NE(core->process(v, &e), nullptr) << e.text;  // warm
  size_t before = g_news.load();
  g_trap = true;
  for (int k = 0; k < 3; ++k) ASSERT_NE(core->process(v, &e), nullptr) << e.text;
  g_trap = false;
  const size_t node = g_news.load() - before;
  EXPECT_EQ(core->backend(), "vulkan");
  core.reset();

  // The library alone, the same options (the node's: model sim, point labels, 2^17 points).
  Context ctx;
  const grid::ClassModel model = grid::ClassModel::builtin();
  mrf::ClassifyValues values;
  values.model = "sim";
  mrf::ClassifierOptions o = mrf::classifier_options(values, model);
  o.max_points = mrf::kFirstMaxPoints;
  o.point_labels = true;
  mrf::TerrainClassifier ref(&ctx, model, o);
  for (int k = 0; k < 2; ++k) ref.classify(scan.points);
  before = g_news.load();
  g_trap = true;
  for (int k = 0; k < 3; ++k) ref.classify(scan.points);
  g_trap = false;
  const size_t library = g_news.load() - before;
  std::printf("allocations in 3 warm clouds: node %zu, the library's classifier alone %zu\n", node,
              library);
  EXPECT_EQ(library, 0u) << "the classifier allocates per scan once warm (VKT_TRAP_NEW=1 under "
                            "gdb: who)";
  EXPECT_EQ(node, 0u) << "the node allocates per cloud once warm";
}

// The layers (with the posterior of 32 sweeps, as classify --layers) and the temporal fusion
// (a pose a cloud, as tf2 gives it) once warm: their buffers are reused too.
TEST(NodeAlloc, LayersAndTemporalAllocateNothingPerCloudOnceWarmOnVulkan) {
  setenv("VKTERRAIN_VALIDATION", "0", 1);  // as above: the layer's allocations are not ours
  const SimCloud input(3);
  const Cloud2View& v = input.view;
  std::unique_ptr<NodeCore> core;
  try {
    core = std::make_unique<NodeCore>(Parameters{
        {"backend", "vulkan"}, {"model", "sim"}, {"layers", "true"}, {"temporal", "true"}});
  } catch (const std::exception& e) {
    GTEST_SKIP() << "no Vulkan device: " << e.what();
  }
  CloudError e;
  RigidTransform t;
  auto cloud = [&](int k) {
    t.translation[0] = 0.5 * (k % 4);  // back and forth: the store's cells are reused
    const NodeOutput* out = core->process(v, &e, &t);
    ASSERT_NE(out, nullptr) << e.text;
    ASSERT_NE(out->posterior, nullptr);
    ASSERT_TRUE(out->fused);
  };
  for (int k = 0; k < 8; ++k) cloud(k);  // warm
  const size_t before = g_news.load();
  for (int k = 8; k < 11; ++k) cloud(k);
  const size_t node = g_news.load() - before;
  std::printf("allocations in 3 warm clouds with layers and temporal: %zu\n", node);
  EXPECT_EQ(node, 0u) << "the layers or the temporal fusion allocate per cloud once warm";
}

}  // namespace
}  // namespace vkt::ros
