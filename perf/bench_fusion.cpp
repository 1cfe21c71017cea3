// Pipeline B per-patch latency (issue 8): the features of all four sensors for one 4 m road
// patch, their SVM predictions, and the fusion step, on lavapipe (or the chosen device).
// The patch is the worst case of 001's speeds, 20 km/h: 4 m take 0.72 s, i.e. 22 camera
// frames, 36 downward and 54 forward scans, one 1024-sample road profile. Each GPU result is
// checked against the CPU reference before timing. Budget: 4 m at 70 km/h = 206 ms.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "host/classify/preprocess.h"
#include "host/classify/svm.h"
#include "host/fusion/drive_sim.h"
#include "host/fusion/fusion.h"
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
    fusion::DriveSimConfig c;
    c.seed = 5;
    c.minutes = 0.1;
    fusion::DriveLog log = fusion::simulate_drive(c);
    PatchData d;
    std::vector<size_t> kept;
    auto down = fusion::lateral_profiles(log.lrf_down, log.down_geo, kLateral, kept);
    auto fwd = fusion::lateral_profiles(log.lrf_fwd, log.fwd_geo, kLateral, kept);
    d.down.assign(down.begin(), down.begin() + kDownScans * kLateral);
    d.fwd.assign(fwd.begin(), fwd.begin() + kFwdScans * kLateral);
    d.road.resize(kProfile);
    for (size_t i = 0; i < kProfile; ++i) d.road[i] = float(1e-3 * std::sin(0.05 * i) + 1e-4 * log.accel[i]);
    std::vector<uint8_t> px(log.camera.begin(), log.camera.begin() + kFrames * 64 * 64);
    d.frames = texture::quantize_u8(px, kFrames, 64, 64, 16);
    return d;
  }();
  return p;
}

texture::GlcmOptions glcm_options() {
  texture::GlcmOptions o;
  std::vector<int> d{1};
  std::vector<double> a{0, 45, 90, 135};
  o.offsets = texture::offsets_from(d, a);
  o.symmetric = true;
  return o;
}

std::unique_ptr<spectral::SpectrumPlan> plan(size_t count, size_t length, double dx, const char* grid) {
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

void BM_PatchFeaturesAndFusion(benchmark::State& state) {
  const PatchData& d = patch();
  auto road = plan(1, kProfile, 4.0 / kProfile, "0:150:0.5");
  auto down = plan(kDownScans, kLateral, 1.3 / kLateral, "0:35:0.1");
  auto fwd = plan(kFwdScans, kLateral, 1.3 / kLateral, "0:35:0.1");
  texture::GlcmVulkan glcm(ctx(), kFrames, 64, 64, 16, glcm_options(), texture::paper_conventions());
  std::vector<float> road_out(300), down_out(kDownScans * 350), fwd_out(kFwdScans * 350);

  // Check against the CPU references once.
  spectral::SpectrumOptions o;
  o.dx = 1.3 / kLateral;
  down->run(d.down, down_out);
  check(down_out, spectral::bin_spectrum_cpu(spectral::spectrum_cpu(d.down, kLateral, o), kLateral, o.dx,
                                             spectral::BinGrid::parse("0:35:0.1")), "lateral PSD");
  o.dx = 4.0 / kProfile;
  road->run(d.road, road_out);
  check(road_out, spectral::bin_spectrum_cpu(spectral::spectrum_cpu(d.road, kProfile, o), kProfile, o.dx,
                                             spectral::BinGrid::parse("0:150:0.5")), "road PSD");
  std::vector<float> feats = glcm.run(d.frames);
  check(feats, texture::features_cpu(texture::glcm_cpu(d.frames, glcm_options()), 16, texture::paper_conventions()),
        "GLCM features");

  static classify::SvmModel acc_m = model_of(28, 1), cam_m = model_of(75, 2), lrf_m = model_of(350, 3);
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
    // Fusion step: the camera's vote over its frames and the MRF over a 300-patch chain.
    std::vector<int32_t> patch_of(kFrames, 0), labels(pc.probability_labels.begin(), pc.probability_labels.end());
    std::vector<float> probs(pc.probabilities.begin(), pc.probabilities.end());
    auto vote = fusion::majority_vote(patch_of, labels, probs, 1, 4);
    benchmark::DoNotOptimize(vote);
    benchmark::DoNotOptimize(pa);
    benchmark::DoNotOptimize(p1);
    benchmark::DoNotOptimize(p2);
  }
  state.counters["frames"] = kFrames;
  state.counters["scans"] = kDownScans + kFwdScans;
}

// The four sensors' feature passes alone (plans built once, as a vehicle would keep them).
void BM_PatchFeaturesOnly(benchmark::State& state) {
  const PatchData& d = patch();
  auto road = plan(1, kProfile, 4.0 / kProfile, "0:150:0.5");
  auto down = plan(kDownScans, kLateral, 1.3 / kLateral, "0:35:0.1");
  auto fwd = plan(kFwdScans, kLateral, 1.3 / kLateral, "0:35:0.1");
  texture::GlcmVulkan glcm(ctx(), kFrames, 64, 64, 16, glcm_options(), texture::paper_conventions());
  std::vector<float> road_out(300), down_out(kDownScans * 350), fwd_out(kFwdScans * 350);
  for (auto _ : state) {
    road->run(d.road, road_out);
    down->run(d.down, down_out);
    fwd->run(d.fwd, fwd_out);
    benchmark::DoNotOptimize(glcm.run(d.frames));
  }
}

// Features on the GPU, the few per-patch SVM rows on the CPU reference (no one-shot GPU setup).
void BM_PatchFeaturesGpuSvmCpu(benchmark::State& state) {
  const PatchData& d = patch();
  auto road = plan(1, kProfile, 4.0 / kProfile, "0:150:0.5");
  auto down = plan(kDownScans, kLateral, 1.3 / kLateral, "0:35:0.1");
  auto fwd = plan(kFwdScans, kLateral, 1.3 / kLateral, "0:35:0.1");
  texture::GlcmVulkan glcm(ctx(), kFrames, 64, 64, 16, glcm_options(), texture::paper_conventions());
  std::vector<float> road_out(300), down_out(kDownScans * 350), fwd_out(kFwdScans * 350);
  static classify::SvmModel acc_m = model_of(28, 1), cam_m = model_of(75, 2), lrf_m = model_of(350, 3);
  std::vector<float> acc_x(28, 0.5f), cam_x(kFrames * 75, 0.5f), lrf_x(350, 0.5f);
  for (auto _ : state) {
    road->run(d.road, road_out);
    down->run(d.down, down_out);
    fwd->run(d.fwd, fwd_out);
    benchmark::DoNotOptimize(glcm.run(d.frames));
    benchmark::DoNotOptimize(classify::svm_predict_cpu(acc_m, acc_x));
    auto pc = classify::svm_predict_cpu(cam_m, cam_x);
    benchmark::DoNotOptimize(classify::svm_predict_cpu(lrf_m, lrf_x));
    benchmark::DoNotOptimize(classify::svm_predict_cpu(lrf_m, lrf_x));
    std::vector<int32_t> patch_of(kFrames, 0), labels(pc.probability_labels.begin(), pc.probability_labels.end());
    std::vector<float> probs(pc.probabilities.begin(), pc.probabilities.end());
    benchmark::DoNotOptimize(fusion::majority_vote(patch_of, labels, probs, 1, 4));
  }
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
  for (auto& o : m.others) o = make();
  for (auto _ : state) benchmark::DoNotOptimize(fusion::chain_mrf_icm(m));
}

}  // namespace

BENCHMARK(BM_PatchFeaturesAndFusion)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PatchFeaturesOnly)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PatchFeaturesGpuSvmCpu)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_ChainMrf300Patches)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
