// SPDX-License-Identifier: Apache-2.0
// Prints every experiments table and plot for fixed inputs (table1 Markdown + SVG, quality with
// and without the breakdown, the striper report of each result.json given, the sequence bars, the
// Pareto plane), so that two trees' writers can be compared byte for byte
// (perf/results/house-layout.md, "One table writer"). Not part of the build; from a build folder
// B of tree T:
//   c++ -O1 -std=gnu++20 [-DNEW_PARETO] -DVK_NO_PROTOTYPES -IT -I/usr/include/liblzf -IB/generated
//     -isystem /usr/include/eigen3 T/perf/compare/writer_dump.cpp -o dump
//     -Wl,--start-group B/perf/repro/libvkt_experiments.a B/host/*/libvkt_*.a B/libvkt_runtime.a
//     -Wl,--end-group -ldl -lpng -lz -lsvm -llzf -lpthread
//   ./dump STRIPER_OUT/result.json > writers.txt
// NEW_PARETO: the tree has perf/repro/pareto_plot.h (after 8e9fd5c), else classify::pareto_svg.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include "host/classify/update_rule.h"
#include "perf/repro/quality.h"
#include "perf/repro/striper_experiments.h"
#include "perf/repro/table1.h"
#ifdef NEW_PARETO
#include "perf/repro/pareto_plot.h"
#endif
using namespace vkt;
int main(int argc, char** argv) {
  std::vector<mrf::Table1Row> rows;
  int k = 0;
  for (const char* alg : {"basic", "feature", "vulkan", "other"})
    for (const char* sched : {"fixed", "stop"})
      for (float g : {20.f, 50.f, 100.f})
        for (const char* scope : {"sweeps", "scan_to_labels"}) {
          ++k;
          rows.push_back({alg, scope, sched, g, 12.5 + k, 50, 10.0 + 7.3 * k, 1.234 * k, 5.5 + k,
                          20.0 + 9.1 * k});
        }
  std::cout << "==table1.md\n" << mrf::table1_markdown(rows, "llvmpipe (LLVM 15.0.6, 256 bits)");
  std::cout << "==table1.svg\n" << mrf::table1_svg(rows, "llvmpipe (LLVM 15.0.6, 256 bits)");
  std::vector<mrf::SceneQuality> qs(2);
  for (int i = 0; i < 2; ++i) {
    auto& q = qs[i];
    q.scene = i ? "rural" : "urban";
    q.mrf.cells = 40000 + i;
    q.mrf.drivable_recall = 0.91234 + i * 0.01;
    q.ml.drivable_recall = 0.8111;
    q.mrf.obstacle_recall = 0.7777;
    q.ml.obstacle_recall = 0.6666;
    q.mrf.accuracy = 0.954321;
    q.ml.accuracy = 0.912345;
    q.isolated = 17;
    q.isolated_kept = 5 + i;
    q.obstacle_by_visibility = {{"visible", 100, 80, 90}, {"low", 0, 0, 0}, {"none", 3, 1, 2}};
    q.obstacle_by_source = {{"car", 10, 5, 6}};
    q.obstacle_by_count = {{"1-2", 7, 3, 4}};
    q.obstacle_by_height = {{"<0.5", 9, 2, 8}};
    q.drivable_by_count = {{"0", 11, 10, 9}};
  }
  std::cout << "==quality\n" << mrf::quality_markdown(qs, false);
  std::cout << "==quality breakdown\n" << mrf::quality_markdown(qs, true);
  for (int i = 1; i < argc; ++i) {
    std::ifstream f(argv[i]);
    auto j = nlohmann::json::parse(f);
    std::cout << "==report " << argv[i] << "\n" << striper::report_markdown(j);
  }
  std::vector<int32_t> truth, pred;
  for (int i = 0; i < 200; ++i) {
    truth.push_back((i / 50) % 4);
    pred.push_back((i % 17 == 0) ? (i / 50 + 1) % 4 : (i / 50) % 4);
  }
  pred[3] = 7;
  auto modes = classify::apply_update_rule(pred, 4, 0.75);
  std::cout << "==sequence\n"
            << striper::sequence_svg(truth, pred, modes, "combined features: test sequence");
  auto search = classify::pareto_search(pred, truth);
#ifdef NEW_PARETO
  std::cout << "==pareto\n" << experiments::pareto_svg(search);
#else
  std::cout << "==pareto\n" << classify::pareto_svg(search);
#endif
}
