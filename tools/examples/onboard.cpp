// SPDX-License-Identifier: Apache-2.0
// The onboard library API in a short program (README, "Library"): a vehicle's software holds
// one TerrainClassifier for its lifetime and calls classify() once per scan.
//   bin/example_onboard [--cpu] [scans]
// Here the scans come from the simulator; on a vehicle they come from the sensor driver.
#include <cstdio>
#include <cstring>
#include <memory>

#include "host/grid/class_model.h"
#include "host/mrf/terrain_classifier.h"
#include "host/sim/scan_sim.h"
#include "runtime/vkt.h"

int main(int argc, char** argv) {
  bool cpu = argc > 1 && std::strcmp(argv[1], "--cpu") == 0;
  int scans = argc > 1 + int(cpu) ? std::atoi(argv[1 + int(cpu)]) : 3;
  try {
    // Once, at start-up: device, model, grid and schedule; pipelines and buffers are made here.
    std::unique_ptr<vkt::Context> ctx;
    if (!cpu) ctx = std::make_unique<vkt::Context>();
    vkt::mrf::ClassifierOptions options;  // 100 x 100 m at 0.5 m, alpha 0.8, 8 neighbours
    options.max_points = 200000;
    vkt::mrf::TerrainClassifier classifier(ctx.get(), vkt::grid::ClassModel::builtin(), options);

    for (int i = 0; i < scans; ++i) {
      vkt::sim::ScanSimOptions sim;
      sim.seed = uint64_t(i + 1);
      vkt::io::PointCloud points = vkt::sim::simulate_scan(sim).points;

      // Once per scan: points in, labels out (valid until the next call; one thread at a time).
      const vkt::mrf::ScanResult& r = classifier.classify(points);
      std::printf(
          "scan %d: %zu points -> %d x %d cells, obstacle %zu, road %zu, rough %zu, unknown %zu; "
          "%d sweeps; %.2f ms (cell features %.2f, energy %.2f, sweeps %.2f)\n",
          i, points.size(), r.rows, r.cols, r.cells[2], r.cells[0], r.cells[1], r.cells[3],
          r.sweeps.sweeps, r.timings.total_ms, r.timings.features_ms, r.timings.energy_ms,
          r.timings.sweeps_ms);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "example_onboard: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
