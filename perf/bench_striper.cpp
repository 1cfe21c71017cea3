// SPDX-License-Identifier: Apache-2.0
// Pipeline C (seed 002, issue 9): one laser-line image to a terrain class on the current device
// (VK_ICD_FILENAMES picks lavapipe here). The striper runs at 15 Hz: the budget is 66.7 ms.
//   BM_LineExtract/gpu|cpu   the laser-line pass alone (640 x 480 -> 640 points)
//   BM_ImageToClass/gpu|cpu  pixels -> line -> profile -> |Y| -> PCA, GLCM band -> features,
//                            PNN (combined features, 4 x 8 training images) -> class
//   BM_RenderImage           the simulator, one 640 x 480 image (no PNG)
// Every GPU benchmark first checks its result against the CPU reference.
// Run: build/bin/bench_striper --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <stdexcept>

#include "host/sim/striper_sim.h"
#include "host/striper/classifier.h"

namespace {

using namespace vkt;

Context& context() {
  static auto ctx = std::make_unique<Context>();
  return *ctx;
}

striper::Calibration calibration() {
  sim::StriperGeometry g;
  striper::Calibration c;
  glm::dmat3 h = g.homography();
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.h[r * 3 + k] = h[k][r];
  return c;
}

sim::StriperImage image(int terrain, uint64_t seed) {
  sim::StriperImageSpec s;
  s.terrain = sim::StriperTerrain(terrain);
  s.seed = seed;
  return sim::render_striper_image(sim::StriperGeometry{}, s);
}

void BM_LineExtract(benchmark::State& state) {
  const bool gpu = state.range(0) == 1;
  auto img = image(2, 77);
  auto cal = calibration();
  std::vector<striper::LinePoint> ref(640), got(640);
  striper::extract_line_cpu(cal, img.image.pixels, 640, 480, 1, {}, ref);
  std::unique_ptr<striper::LineExtractor> ex;
  if (gpu) {
    ex = std::make_unique<striper::LineExtractor>(context(), cal, 640, 480, 1);
    ex->run(img.image.pixels, 1, got);
    for (int i = 0; i < 640; ++i)
      if (got[i].strength != ref[i].strength || std::abs(got[i].row - ref[i].row) > 1e-3f) {
        state.SkipWithError("GPU line differs from the CPU reference");
        return;
      }
  }
  for (auto _ : state) {
    if (gpu)
      ex->run(img.image.pixels, 1, got);
    else
      striper::extract_line_cpu(cal, img.image.pixels, 640, 480, 1, {}, got);
    benchmark::DoNotOptimize(got.data());
  }
  state.SetLabel(gpu ? context().info().name : "cpu");
}
BENCHMARK(BM_LineExtract)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("gpu")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// A combined-features classifier fitted on a few simulated images (the model is not what is timed).
struct Model {
  striper::ImageFeatures train, valid;
  std::vector<int32_t> ltr, lva;
  striper::StriperClassifier classifier;
};

const Model& model() {
  static std::unique_ptr<Model> m = [] {
    auto mm = std::make_unique<Model>();
    striper::FeatureExtractor fx(nullptr, calibration(), {}, 1);
    for (int set = 0; set < 2; ++set)
      for (int t = 0; t < 4; ++t)
        for (int i = 0; i < 8; ++i) {
          auto img = image(t, 1000 * set + 10 * t + i);
          std::string name = "train";
          auto f = fx.run(img.image.pixels, 1, std::span<const std::string>(&name, 1));
          (set ? mm->valid : mm->train).append(f);
          (set ? mm->lva : mm->ltr).push_back(t);
        }
    mm->classifier = striper::fit_classifier(nullptr, striper::FeatureSet::Combined, mm->train,
                                             mm->ltr, mm->valid, mm->lva, 10);
    return mm;
  }();
  return *m;
}

void BM_ImageToClass(benchmark::State& state) {
  const bool gpu = state.range(0) == 1;
  const Model& m = model();
  auto img = image(3, 4242);
  std::string name = "bench.png";
  std::span<const std::string> names(&name, 1);
  striper::FeatureExtractor cpu(nullptr, calibration(), {}, 1);
  int32_t expect = m.classifier.predict(nullptr, cpu.run(img.image.pixels, 1, names))[0];
  std::unique_ptr<striper::FeatureExtractor> gfx;
  std::unique_ptr<striper::PnnRunner> runner;
  if (gpu) {
    gfx = std::make_unique<striper::FeatureExtractor>(&context(), calibration(),
                                                      striper::FeatureConfig{}, 1);
    runner = std::make_unique<striper::PnnRunner>(context(), m.classifier, 1);
    if (runner->predict(gfx->run(img.image.pixels, 1, names))[0] != expect) {
      state.SkipWithError("GPU class differs from the CPU reference");
      return;
    }
  }
  for (auto _ : state) {
    int32_t c = gpu ? runner->predict(gfx->run(img.image.pixels, 1, names))[0]
                    : m.classifier.predict(nullptr, cpu.run(img.image.pixels, 1, names))[0];
    benchmark::DoNotOptimize(c);
  }
  state.SetLabel(gpu ? context().info().name : "cpu");
}
BENCHMARK(BM_ImageToClass)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("gpu")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_RenderImage(benchmark::State& state) {
  uint64_t seed = 1;
  for (auto _ : state) {
    auto img = image(int(seed % 4), seed);
    ++seed;
    benchmark::DoNotOptimize(img.image.pixels.data());
  }
}
BENCHMARK(BM_RenderImage)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
