// SPDX-License-Identifier: Apache-2.0
// Pipeline B per-patch latency (issue 8): the features of all four sensors for one 4 m road
// patch, their normalisation + PCA and SVM predictions, and the fusion step, on lavapipe (or the
// chosen device); BM_PatchResident/1 is the resident path, /0 its CPU reference,
// BM_PatchOneShotSvm the previous path (one-shot GPU SVM calls).
// The patch is the worst case of 001's speeds, 20 km/h: 4 m take 0.72 s, i.e. 22 camera
// frames, 36 downward and 54 forward scans, one 1024-sample road profile. Each GPU result is
// checked against the CPU reference before timing. Budget: 4 m at 70 km/h = 206 ms.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "host/classify/preprocess.h"
#include "host/classify/svm.h"
#include "host/sim/drive_sim.h"
#include "host/fusion/fusion.h"
#include "host/fusion/patch_classifier.h"
#include "host/fusion/pipeline.h"
#include "host/fusion/sensor_features.h"
#include "host/texture/features.h"
#include "host/texture/glcm.h"
#include "host/texture/glcm_vulkan.h"
#include "runtime/vkt.h"

namespace {

using namespace vkt;

constexpr size_t kFrames = 22, kDownScans = 36, kFwdScans = 54, kProfile = 1024, kLateral = 64;

struct PatchData {
  std::vector<float> road, down, fwd;  // profiles
  texture::LevelBatch frames;
};

Context& ctx() {
  static std::unique_ptr<Context> c = std::make_unique<Context>(ContextOptions{});
  return *c;
}

const PatchData& patch() {
  static PatchData p = [] {
    sim::DriveSimConfig c;
    c.seed = 5;
    c.minutes = 0.1;
    fusion::DriveLog log = sim::simulate_drive(c);
    PatchData d;
    std::vector<size_t> kept;
    auto down = fusion::lateral_profiles(log.lrf_down, log.down_geo, kLateral, kept);
    auto fwd = fusion::lateral_profiles(log.lrf_fwd, log.fwd_geo, kLateral, kept);
    d.down.assign(down.begin(), down.begin() + kDownScans * kLateral);
    d.fwd.assign(fwd.begin(), fwd.begin() + kFwdScans * kLateral);
    d.road.resize(kProfile);
    for (size_t i = 0; i < kProfile; ++i)
      d.road[i] = float(1e-3 * std::sin(0.05 * i) + 1e-4 * log.accel[i]);
    std::vector<uint8_t> px(log.camera.begin(), log.camera.begin() + kFrames * 64 * 64);
    d.frames = texture::quantize_u8(px, kFrames, 64, 64, 16);
    return d;
  }();
  return p;
}

texture::GlcmOptions glcm_options() { return fusion::camera_glcm_options(); }

std::unique_ptr<spectral::SpectrumPlan> plan(size_t count, size_t length, double dx,
                                             const char* grid) {
  spectral::SpectrumPlan::Config c;
  c.count = count;
  c.length = length;
  c.options.dx = dx;
  c.bins = true;
  c.grid = spectral::BinGrid::parse(grid);
  return std::make_unique<spectral::SpectrumPlan>(ctx(), c);
}

double check(const std::vector<float>& got, const std::vector<double>& ref, const char* what) {
  double num = 0, den = 0;
  for (size_t i = 0; i < ref.size(); ++i) {
    num += (got[i] - ref[i]) * (got[i] - ref[i]);
    den += ref[i] * ref[i];
  }
  double e = std::sqrt(num / den);
  if (!(e < 1e-4)) {
    std::fprintf(stderr, "bench_fusion: %s differs from the CPU reference (%.3g)\n", what, e);
    std::exit(1);
  }
  return e;
}

// A trained RBF-SVM of the pipeline's size (4 classes, ~100 support vectors) on random features.
classify::SvmModel model_of(uint32_t dims, uint32_t seed) {
  std::vector<float> x(120 * dims);
  std::vector<int32_t> y(120);
  uint32_t s = seed;
  for (auto& v : x) v = float((s = s * 1664525u + 1013904223u) >> 8) * 0x1.0p-24f;
  for (size_t i = 0; i < y.size(); ++i) y[i] = int32_t(i % 4);
  classify::SvmParams p;
  p.C = 10;
  return classify::svm_fit(x, dims, y, p);
}

// "Before": the features on resident plans but each SVM through one-shot svm_predict_vulkan
// (pipeline built and support vectors uploaded per call), on random models of the pipeline's size.
void BM_PatchOneShotSvm(benchmark::State& state) {
  const PatchData& d = patch();
  auto road = plan(1, kProfile, 4.0 / kProfile, "0:150:0.5");
  auto down = plan(kDownScans, kLateral, 1.3 / kLateral, "0:35:0.1");
  auto fwd = plan(kFwdScans, kLateral, 1.3 / kLateral, "0:35:0.1");
  texture::GlcmVulkan glcm(ctx(), kFrames, 64, 64, 16, glcm_options(),
                           texture::paper_conventions());
  std::vector<float> road_out(300), down_out(kDownScans * 350), fwd_out(kFwdScans * 350);

  // Check against the CPU references once.
  spectral::SpectrumOptions o;
  o.dx = 1.3 / kLateral;
  down->run(d.down, down_out);
  check(down_out,
        spectral::bin_spectrum_cpu(spectral::spectrum_cpu(d.down, kLateral, o), kLateral, o.dx,
                                   spectral::BinGrid::parse("0:35:0.1")),
        "lateral PSD");
  o.dx = 4.0 / kProfile;
  road->run(d.road, road_out);
  check(road_out,
        spectral::bin_spectrum_cpu(spectral::spectrum_cpu(d.road, kProfile, o), kProfile, o.dx,
                                   spectral::BinGrid::parse("0:150:0.5")),
        "road PSD");
  std::vector<float> feats = glcm.run(d.frames);
  check(feats,
        texture::features_cpu(texture::glcm_cpu(d.frames, glcm_options()), 16,
                              texture::paper_conventions()),
        "GLCM features");

  static classify::SvmModel acc_m = model_of(28, 1), cam_m = model_of(75, 2),
                            lrf_m = model_of(350, 3);
  std::vector<float> acc_x(28, 0.5f), cam_x(kFrames * 75, 0.5f), lrf_x(350, 0.5f);
  for (auto _ : state) {
    road->run(d.road, road_out);
    down->run(d.down, down_out);
    fwd->run(d.fwd, fwd_out);
    feats = glcm.run(d.frames);
    auto pa = classify::svm_predict_vulkan(ctx(), acc_m, acc_x);
    auto pc = classify::svm_predict_vulkan(ctx(), cam_m, cam_x);
    auto p1 = classify::svm_predict_vulkan(ctx(), lrf_m, lrf_x);
    auto p2 = classify::svm_predict_vulkan(ctx(), lrf_m, lrf_x);
    std::vector<int32_t> patch_of(kFrames, 0),
        labels(pc.probability_labels.begin(), pc.probability_labels.end());
    std::vector<float> probs(pc.probabilities.begin(), pc.probabilities.end());
    auto vote = fusion::majority_vote(patch_of, labels, probs, 1, 4);
    benchmark::DoNotOptimize(vote);
    benchmark::DoNotOptimize(pa);
    benchmark::DoNotOptimize(p1);
    benchmark::DoNotOptimize(p2);
  }
}

// The models of pipeline B trained (CPU) on a simulated drive, and one of its patches at 20 km/h
// as raw sensor data: 22 frames, 36 downward and 54 forward scans, one road profile.
struct Trained {
  fusion::DriveLog log;
  fusion::FuseResult result;
  fusion::PatchInput input;
};
// search: the default models (stretch split, cross-validated C and gamma); false: a terrain
// split with C = 10 and gamma = 1/dims (fewer support vectors), for a side-by-side figure.
Trained make_trained(bool search) {
  {
    Trained t;
    sim::DriveSimConfig c;
    c.seed = 5;
    c.minutes = 1.5;
    c.write_png = false;
    t.log = sim::simulate_drive(c);
    fusion::FuseConfig fc;
    if (!search) {
      fc.svm_search = false;
      fc.split = fusion::TrainSplit::Terrain;
      fc.sensor_weights =
          fusion::FuseConfig::SensorWeights::Probability;  // no CV score without the search
    }
    t.result = fusion::run_fusion(t.log, fc, nullptr);
    const auto& l = t.log;
    t.input.lrf_down.assign(l.lrf_down.begin(), l.lrf_down.begin() + kDownScans * l.down_geo.beams);
    t.input.lrf_fwd.assign(l.lrf_fwd.begin(), l.lrf_fwd.begin() + kFwdScans * l.fwd_geo.beams);
    t.input.frames.assign(l.camera.begin(), l.camera.begin() + kFrames * 64 * 64);
    t.input.road = patch().road;
    return t;
  }
}
const Trained& trained(bool search = true) {
  static Trained now = make_trained(true);
  if (search) return now;
  static Trained before = make_trained(false);
  return before;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty()      ? 0.0
         : v.size() % 2 ? v[v.size() / 2]
                        : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// "After": the whole per-patch path resident (fusion::PatchClassifier): features of the four
// sensors, normalisation + PCA and SVM per sensor on the device, the camera's vote and the chain
// MRF step on the host. Counters: median and max per patch, and the median of each stage.
// Arg 0: the CPU reference of the same path (every stage on the host), for comparison. Second
// arg: 1 the default models, 0 the fixed C = 10 ones (fewer support vectors).
void BM_PatchResident(benchmark::State& state) {
  const Trained& t = trained(state.range(1) == 1);
  bool gpu = state.range(0) == 1;
  fusion::FeatureConfig fcfg;
  fusion::PatchClassifier pc(gpu ? &ctx() : nullptr, *t.result.models, fcfg, t.log);
  if (gpu) {  // the device path agrees with the CPU reference on this patch
    fusion::PatchClassifier ref(nullptr, *t.result.models, fcfg, t.log);
    auto a = pc.classify(t.input), b = ref.classify(t.input);
    for (int s = 0; s < fusion::kSensorCount; ++s)
      if (a.label[s] != b.label[s] || std::fabs(a.confidence[s] - b.confidence[s]) > 1e-3f) {
        std::fprintf(stderr, "bench_fusion: sensor %d: device label %d (%.4f) != CPU %d (%.4f)\n",
                     s, a.label[s], a.confidence[s], b.label[s], b.confidence[s]);
        std::exit(1);
      }
  }
  constexpr int kSensors = fusion::kSensorCount;
  std::vector<double> total, feat[kSensors], cls[kSensors], fus;
  for (auto _ : state) {
    benchmark::DoNotOptimize(pc.classify(t.input));
    const auto& ms = pc.last_ms();
    total.push_back(ms.total);
    for (int s = 0; s < kSensors; ++s) {
      feat[s].push_back(ms.features[s]);
      cls[s].push_back(ms.classify[s]);
    }
    fus.push_back(ms.fusion);
  }
  state.counters["median_ms"] = median(total);
  state.counters["max_ms"] = *std::max_element(total.begin(), total.end());
  std::vector<double> sorted = total;
  std::sort(sorted.begin(), sorted.end());
  state.counters["p99_ms"] =
      sorted[std::min(sorted.size() - 1, size_t(0.99 * double(sorted.size())))];
  state.counters["over_200ms"] =
      double(std::count_if(total.begin(), total.end(), [](double v) { return v > 200.0; }));
  for (int s = 0; s < kSensors; ++s) {
    const std::string key = fusion::kSensors[s].cli;
    state.counters[key + "_feat_ms"] = median(feat[s]);
    state.counters[key + "_svm_ms"] = median(cls[s]);
    state.counters[key + "_svs"] = double((*t.result.models)[s].svm.support_vectors());
  }
  state.counters["fusion_ms"] = median(fus);
  state.counters["patches"] = double(total.size());
}

void BM_ChainMrf300Patches(benchmark::State& state) {
  fusion::ChainMrf m;
  uint32_t s = 7;
  auto rnd = [&] { return (s = s * 1664525u + 1013904223u) >> 8; };
  auto make = [&] {
    fusion::PatchLabels p;
    for (int i = 0; i < 300; ++i) {
      p.label.push_back(int32_t(rnd() % 4));
      p.confidence.push_back(float(rnd() % 1000) / 1000.0f);
    }
    return p;
  };
  m.forward = make();
  for (int k = 0; k < 3; ++k) m.others.push_back(make());  // 001's u, w, v
  for (auto _ : state) benchmark::DoNotOptimize(fusion::chain_mrf_icm(m));
}

}  // namespace

BENCHMARK(BM_PatchOneShotSvm)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PatchResident)
    ->Args({1, 1})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Args({0, 0})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(3.0);
BENCHMARK(BM_ChainMrf300Patches)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
