#include "host/eval/evaluate.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace vkt::eval {
namespace {
constexpr const char* kNames[4] = {"road", "rough", "obstacle", "unknown"};
double ratio(uint64_t a, uint64_t b) {
  return b ? double(a) / double(b) : std::numeric_limits<double>::quiet_NaN();
}
nlohmann::json number_or_null(double v) {
  return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v);
}
}  // namespace

Evaluation evaluate_labels(std::span<const uint8_t> truth, std::span<const uint8_t> labels) {
  if (truth.size() != labels.size()) {
    throw std::invalid_argument("truth has " + std::to_string(truth.size()) + " cells, labels " +
                                std::to_string(labels.size()));
  }
  Evaluation e;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] == kIgnoredTruth && labels[i] <= 3) {
      ++e.ignored_cells;
      continue;
    }
    if (truth[i] > 3 || labels[i] > 3) {
      throw std::invalid_argument("cell " + std::to_string(i) + ": class id " +
                                  std::to_string(std::max(truth[i], labels[i])) + " above 3");
    }
    ++e.confusion[truth[i]][labels[i]];
  }
  return evaluation_from_confusion(e.confusion, e.ignored_cells);
}

Evaluation evaluation_from_confusion(const std::array<std::array<uint64_t, 4>, 4>& confusion,
                                     uint64_t ignored_cells) {
  Evaluation e;
  e.confusion = confusion;
  e.ignored_cells = ignored_cells;
  for (const auto& row : confusion)
    for (uint64_t v : row) e.cells += v;
  uint64_t correct = 0;
  for (int c = 0; c < 4; ++c) {
    uint64_t row = 0, col = 0;
    for (int k = 0; k < 4; ++k) row += e.confusion[c][k], col += e.confusion[k][c];
    e.recall[c] = ratio(e.confusion[c][c], row);
    e.precision[c] = ratio(e.confusion[c][c], col);
    correct += e.confusion[c][c];
  }
  uint64_t drivable = 0, drivable_ok = 0;
  for (int t = 0; t < 2; ++t) {
    for (int p = 0; p < 4; ++p) drivable += e.confusion[t][p];
    drivable_ok += e.confusion[t][0] + e.confusion[t][1];
  }
  e.drivable_recall = ratio(drivable_ok, drivable);
  e.obstacle_recall = e.recall[2];
  e.accuracy = ratio(correct, e.cells);
  e.unknown_cells = e.confusion[3][3];
  e.observed_cells = e.cells - e.unknown_cells;
  e.observed_accuracy = ratio(correct - e.unknown_cells, e.observed_cells);
  return e;
}

nlohmann::json Evaluation::to_json() const {
  nlohmann::json j;
  j["classes"] = {"road", "rough", "obstacle", "unknown"};
  j["confusion"] = confusion;
  nlohmann::json r = nlohmann::json::object(), p = nlohmann::json::object();
  for (int c = 0; c < 4; ++c) {
    r[kNames[c]] = number_or_null(recall[c]);
    p[kNames[c]] = number_or_null(precision[c]);
  }
  j["recall"] = r;
  j["precision"] = p;
  j["drivable_recall"] = number_or_null(drivable_recall);
  j["obstacle_recall"] = number_or_null(obstacle_recall);
  j["accuracy"] = number_or_null(accuracy);
  j["cells"] = cells;
  j["observed_accuracy"] = number_or_null(observed_accuracy);
  j["observed_cells"] = observed_cells;
  j["unknown_cells"] = unknown_cells;
  j["ignored_cells"] = ignored_cells;
  return j;
}

std::string Evaluation::table() const {
  std::string out =
      "| truth \\ label | road | rough | obstacle | unknown | recall "
      "|\n|---|---|---|---|---|---|\n";
  char buf[256];
  auto fmt = [&](double v) {
    if (std::isnan(v)) return std::string("-");
    std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * v);
    return std::string(buf);
  };
  for (int t = 0; t < 4; ++t) {
    std::snprintf(buf, sizeof buf, "| %s | %llu | %llu | %llu | %llu | ", kNames[t],
                  (unsigned long long)confusion[t][0], (unsigned long long)confusion[t][1],
                  (unsigned long long)confusion[t][2], (unsigned long long)confusion[t][3]);
    out += buf;
    out += fmt(recall[t]) + " |\n";
  }
  out += "| precision |";
  for (int c = 0; c < 4; ++c) out += " " + fmt(precision[c]) + " |";
  out += "  |\n\ndrivable recall " + fmt(drivable_recall) + ", obstacle recall " +
         fmt(obstacle_recall) + ", accuracy " + fmt(observed_accuracy) + " over the " +
         std::to_string(observed_cells) + " observed cells (with points); " +
         std::to_string(unknown_cells) + " of " + std::to_string(cells) +
         " cells have no points (unknown in truth and labels)" +
         (ignored_cells ? "; " + std::to_string(ignored_cells) + " ignored cells left out" : "") +
         "\n";
  return out;
}

}  // namespace vkt::eval
