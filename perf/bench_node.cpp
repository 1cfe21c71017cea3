// SPDX-License-Identifier: Apache-2.0
// What vkterrain_node's core adds to the classifier, in one process and without ROS (issue 31
// item 4; perf/results/ros.md): the ten kitti_raw_10 scans (../shared) as PointCloud2 views
// (x, y, z, intensity float32, 16 bytes a point, as `convert` writes them), and per cloud
//   BM_Classifier/B          AutoPathClassifier::classify on the scan read once, as `bench scans`
//                            runs it (max_points = the largest scan, point labels on)
//   BM_NodeCore/B            NodeCore::process on the cloud: reader, classify, occupancy,
//                            labelled cloud (the node's whole work but ROS's)
//   BM_ClassifierPaced/B, BM_NodeCorePaced/B
//                            the same with 60 ms idle before each cloud (untimed), as a 10 Hz
//                            lidar leaves the node idle between clouds
// B: 0 the CPU path, 1 Vulkan (lavapipe here). Manual time: the call alone, per cloud.
// Run from the repository root (../shared beside it):
//   build/bin/bench_node --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <thread>
#include <vector>

#include "host/grid/model_names.h"
#include "host/io/point_cloud.h"
#include "host/io/remission.h"
#include "host/mrf/auto_path.h"
#include "host/mrf/classify_options.h"
#include "ros/core/node_core.h"
#include "runtime/vkt.h"

namespace {
namespace fs = std::filesystem;

const char* kScans = "../shared/data/real/kitti_raw_10";

struct Clouds {
  std::vector<vkt::io::Scan> scans;
  std::vector<std::vector<uint8_t>> data;  // each scan as PointCloud2 bytes
  std::vector<vkt::ros::Cloud2Field> fields = {{"x", 0, vkt::ros::kFloat32, 1},
                                               {"y", 4, vkt::ros::kFloat32, 1},
                                               {"z", 8, vkt::ros::kFloat32, 1},
                                               {"intensity", 12, vkt::ros::kFloat32, 1}};
  vkt::ros::Cloud2View view(size_t k) const {
    vkt::ros::Cloud2View v;
    v.height = 1;
    v.width = uint32_t(scans[k].points.size());
    v.point_step = 16;
    v.row_step = 16 * v.width;
    v.fields = fields.data();
    v.field_count = fields.size();
    v.data = data[k].data();
    v.size = data[k].size();
    return v;
  }
};

const Clouds* clouds() {
  static std::unique_ptr<Clouds> c;
  if (c) return c.get();
  if (!fs::is_directory(kScans)) return nullptr;
  c = std::make_unique<Clouds>();
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kScans))
    if (e.path().extension() == ".bin") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    vkt::io::Scan s = vkt::io::read_scan(f.string());
    vkt::io::normalise_remission(s.points, s.reflectivity);  // as bench scans
    const auto* bytes = reinterpret_cast<const uint8_t*>(s.points.data());
    c->data.emplace_back(bytes, bytes + s.points.size() * 16);
    c->scans.push_back(std::move(s));
  }
  return c.get();
}

vkt::Context* context(bool vulkan) {
  static std::unique_ptr<vkt::Context> ctx;
  if (vulkan && !ctx) ctx = std::make_unique<vkt::Context>();
  return vulkan ? ctx.get() : nullptr;
}

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

void idle(bool paced) {
  if (paced) std::this_thread::sleep_for(std::chrono::milliseconds(60));
}

void run_classifier(benchmark::State& st, bool paced) {
  const Clouds* c = clouds();
  if (!c) return st.SkipWithError("../shared/data/real/kitti_raw_10 absent");
  const bool vulkan = st.range(0) == 1;
  const vkt::grid::ClassModel model = vkt::grid::class_model_named("real");
  vkt::mrf::ClassifyValues values;
  vkt::mrf::ClassifierOptions o = vkt::mrf::classifier_options(values, model);
  size_t most = 1;
  for (const auto& s : c->scans) most = std::max(most, s.points.size());
  o.max_points = most;
  o.point_labels = true;
  vkt::mrf::AutoPathClassifier classifier(context(vulkan), model, o, 0, false);
  size_t k = 0;
  for (auto _ : st) {
    idle(paced);
    const auto t = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(classifier.classify(c->scans[k++ % c->scans.size()].points));
    st.SetIterationTime(ms_since(t));
  }
}

void run_node(benchmark::State& st, bool paced) {
  const Clouds* c = clouds();
  if (!c) return st.SkipWithError("../shared/data/real/kitti_raw_10 absent");
  vkt::ros::NodeCore core(vkt::ros::Parameters{{"backend", st.range(0) == 1 ? "vulkan" : "cpu"}});
  vkt::ros::CloudError e;
  size_t k = 0;
  for (auto _ : st) {
    idle(paced);
    const auto t = std::chrono::steady_clock::now();
    const vkt::ros::NodeOutput* out = core.process(c->view(k++ % c->scans.size()), &e);
    st.SetIterationTime(ms_since(t));
    if (!out) return st.SkipWithError(e.text.c_str());
  }
}

void BM_Classifier(benchmark::State& st) { run_classifier(st, false); }
void BM_NodeCore(benchmark::State& st) { run_node(st, false); }
void BM_ClassifierPaced(benchmark::State& st) { run_classifier(st, true); }
void BM_NodeCorePaced(benchmark::State& st) { run_node(st, true); }

}  // namespace

// 60 clouds a run (six loops of the ten scans), the first run's first clouds warming up.
BENCHMARK(BM_Classifier)
    ->Arg(0)
    ->Arg(1)
    ->UseManualTime()
    ->Iterations(60)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NodeCore)
    ->Arg(0)
    ->Arg(1)
    ->UseManualTime()
    ->Iterations(60)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ClassifierPaced)
    ->Arg(0)
    ->Arg(1)
    ->UseManualTime()
    ->Iterations(60)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NodeCorePaced)
    ->Arg(0)
    ->Arg(1)
    ->UseManualTime()
    ->Iterations(60)
    ->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
