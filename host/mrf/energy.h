// SPDX-License-Identifier: Apache-2.0
// Feature energy (000 Eq. 4) and the total MRF energy (Eq. 1-3).
//
// Ef[cell][c] = sum_k ( (f_k - mu_ck)^2 / (2 sigma_ck^2) + log(sqrt(2 pi) sigma_ck) ), computed
// once per scan, for the classes road (0), rough (1) and obstacle (2). Reading of Eq. 4 used
// here: the sum runs over the model's features k, mu and sigma are those of the class c being
// scored (not of the cell's current label only), so every cell gets three energies.
// The division by 2 sigma^2 is done as a product with inv_two_var = 1 / (2 sigma^2) (float,
// computed once), and the log terms are summed once per class: both the CPU and the shader
// use these same floats in the same order, so Ef agrees to the bit.
//
// Cells without returns (point count, feature 0, not > 0) get Ef = 0 and the label unknown (3);
// they stay unknown and are never sampled. Cells with returns are only ever sampled among road,
// rough and obstacle, so neighbours can never turn them unknown (an unknown neighbour adds +1 to
// every candidate label's Potts energy, so it does not change the draw).
// A feature value that is NaN or inf (remission_mean of a scan without remission) is a feature
// the cell lacks: its term is left out for every class, both parts, as by the minimum-count
// rule below; Ef is clamped to 1e30.
//
// Minimum-count rule (sparse cells): a term whose feature needs more points than the cell has
// (min_count, e.g. 2 for a spread, 3 for a plane residual: with fewer points the feature is 0 by
// construction and says nothing about the terrain) is left out of Ef for every class, both its
// quadratic and its log(sqrt(2 pi) sigma) part, i.e. the Gaussian is marginalised. Per term:
//   Ef(c) = sum_{k active} d_k^2 inv_two_var_ck  +  sum_{k active} log_ck   (two sums, in k order)
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/vkt.h"

namespace vkt {
class WorkerPool;  // host/common/worker_pool.h
}

namespace vkt::mrf {

// Per-cell features, rows x cols x stride floats, row-major, feature 0 = point count.
struct FeatureGrid {
  int rows = 0, cols = 0, stride = 0;
  std::span<const float> values;
  size_t cells() const { return size_t(rows) * size_t(cols); }
};

// The Gaussian class model of Eq. 4 for the three classes with returns.
struct EnergyModel {
  std::vector<int> feature_index;                  // which features of the cell vector enter Eq. 4
  std::array<std::vector<float>, 3> mean, stddev;  // per class (road, rough, obstacle), per term
  std::vector<uint32_t>
      min_count;  // per term: points the feature needs (empty: 1 for all), <= 65535
  // Per class and term (empty: none): 1 = one-sided, only values below the mean are penalised
  // (d = 0 when f > mu). Used for the obstacle class, whose features are all magnitudes
  // (spread, step, height above the ground): an obstacle taller or rougher than the mean
  // obstacle is no less an obstacle (see host/mrf/README.md, "One-sided obstacle energy").
  std::array<std::vector<uint8_t>, 3> one_sided;
  // Per class: a constant added to Ef after the Gaussian terms (a class prior / cost offset,
  // -log pi_c style; host/mrf/README.md "Class model"). 0 = plain Eq. 4. Must be finite.
  std::array<float, 3> offset{};
  // Mixture classes (host/mrf/README.md "Class model"): mean/stddev above are each
  // class's first Gaussian, weight_energy[c] = -log of its mixture weight (0 for a single
  // Gaussian); `extra` holds further Gaussians of a class over the same features. Ef(c) is the
  // least of (Eq. 4 of a component + its weight_energy) over the class's components, then +
  // offset[c] (hard-assignment mixture: the best-fitting component explains the cell).
  std::array<float, 3> weight_energy{};
  // Count gates: a component scores only cells whose point count is in [count_from, count_to)
  // (point-count bands); a class none of whose components applies gets Ef = 1e30.
  std::array<float, 3> count_from{0.0f, 0.0f, 0.0f};
  std::array<float, 3> count_to{INFINITY, INFINITY, INFINITY};
  struct Extra {
    int cls = 0;
    float weight_energy = 0.0f;
    float count_from = 0.0f, count_to = INFINITY;
    std::vector<float> mean, stddev;
    std::vector<float> inv_two_var, log_term;  // derived by prepare()
  };
  std::vector<Extra> extra;
  // The obstacle lock (seed 000: a single cell with strong obstacle evidence stays an obstacle
  // whatever its neighbours): a cell whose obstacle energy is below both drivable energies by
  // more than this margin gets kObstacleLockEnergy added to them, which no Potts term of 8
  // neighbours outweighs. +inf: off. Must not be NaN.
  float obstacle_lock = INFINITY;

  // Derived (by prepare()): 1 / (2 sigma^2) per class and term, sum_k log(sqrt(2 pi) sigma).
  std::array<std::vector<float>, 3> inv_two_var, log_term;  // log_term = log(sqrt(2 pi) sigma)
  std::array<float, 3> log_sum{};                           // sum of log_term (all terms active)
  // Derived: the components grouped by point-count band for the CPU path (as the shader takes
  // them): the count axis cut at every component's band ends; for each interval and class, the
  // components that score it, their means, 1 / (2 sigma^2), log terms (term-major: value t of
  // column j at [t * columns + j]) and weight energies, padded to kGroupWidth columns with
  // components of infinite weight (which never win the least). The columns of a group are
  // evaluated side by side, each its own sum in term order, so every energy is the scalar one.
  static constexpr int kGroupWidth = 8;
  struct Group {
    uint32_t first = 0, width = 0;  // columns [first, first + width), width a multiple of 8
  };
  struct CountInterval {
    float from = 0, to = 0;
    std::array<Group, 3> classes;
  };
  std::vector<CountInterval> intervals;
  std::vector<float> group_mean, group_inv, group_log, group_weight;
  uint32_t columns = 0;

  // Checks sizes, indices (< stride) and sigma > 0 (finite); throws std::invalid_argument
  // naming `what`. Fills the derived fields.
  void prepare(int stride, const std::string& what = "model");
  void group_components();  // fills intervals and the group_* arrays (prepare's last step)
};

// The points a cell feature needs to carry information (the minimum-count rule above): its
// min_count in host/grid/cell_feature_table.h (2 for height_std and height_range, 3 for
// height_disturbance, ...), 1 for a name the table lacks.
uint32_t feature_min_count(const std::string& feature_name);

// Ef for one cell and one class (the Basic algorithm calls this inside its sweeps).
float class_feature_energy(const float* cell_features, const EnergyModel& model, int c);
// Energy added to a locked cell's road and rough energies (EnergyModel::obstacle_lock).
constexpr float kObstacleLockEnergy = 1000.0f;
// Ef of all three classes of an occupied cell (class_feature_energy), then the obstacle lock.
void cell_feature_energies(const float* cell_features, const EnergyModel& model, float* ef);

// Ef (4 floats per cell: road, rough, obstacle, 0) and the initial labels (per-cell maximum
// likelihood: the class of least Ef, ties to the lower id; unknown for empty cells).
struct EnergyField {
  int rows = 0, cols = 0;
  std::vector<float> ef;         // rows * cols * 4
  std::vector<uint8_t> initial;  // rows * cols
  size_t cells() const { return size_t(rows) * size_t(cols); }
};

// A second class model for some cells (the temporal classifier, host/temporal/README.md "Two
// class models"): a cell whose choice is 1 takes its energies from `model`, on `features` when
// given (the same rows, cols and stride; else the grid of the first model), and its empty-cell
// test from those features; a cell whose choice is 0 from the first model, as without a choice.
struct CellModelChoice {
  std::span<const uint8_t> choice;        // rows x cols, 0 or 1
  const EnergyModel* model = nullptr;     // the second model (prepared)
  const FeatureGrid* features = nullptr;  // the second model's features (nullptr: the same)
};

void check_features(const FeatureGrid& grid, const std::string& what = "features");
EnergyField feature_energy_cpu(const FeatureGrid& grid, const EnergyModel& model);
// The same into `field`, whose storage a warm caller reuses (no allocation per scan); with a
// pool the cells are split over its threads (the same energies: each cell's are its own).
// With `second`, its chosen cells from its model (above).
void feature_energy_cpu(const FeatureGrid& grid, const EnergyModel& model, EnergyField& field,
                        WorkerPool* pool = nullptr, const CellModelChoice* second = nullptr);

// Total energy sum over all cells of EN + alpha * Ef(label) (unknown cells: EN only), in double.
// EN over the 8 (eight = true) or 4 neighbours, each pair counted from both sides, as in Eq. 1.
double total_energy(const EnergyField& field, std::span<const uint8_t> labels, float alpha,
                    bool eight);

// Push constants of shaders/energy.comp.
struct FeatureEnergyPush {
  uint32_t cells, stride, terms_per_class;
  uint32_t bands;       // count-band intervals of the extra components (energy.cpp band_intervals)
  float offset[3];      // EnergyModel::offset
  float obstacle_lock;  // EnergyModel::obstacle_lock
  float weight_energy[3];  // EnergyModel::weight_energy
  uint32_t cell_select;    // kAllCells, or only the cells whose CellModel entry equals it
  float count_from[3];     // EnergyModel::count_from, count_to
  float pad4;
  float count_to[3];
  float pad5;
};
static_assert(sizeof(FeatureEnergyPush) == 80);

constexpr uint32_t kAllCells = 0xffffffffu;

// The Vulkan pass: features buffer (cells x stride) -> ef (4 floats per cell) + labels (uint).
class FeatureEnergyPass {
 public:
  FeatureEnergyPass(Context& ctx, int rows, int cols, int stride, const EnergyModel& model);
  void record(CommandList& list, const Buffer<float>& features, Buffer<float>& ef,
              Buffer<uint32_t>& labels);
  // Only the cells whose `cell_model` entry (one uint a cell) equals `select`; the others'
  // ef and labels are left as they are (a second pass with another model writes them).
  void record(CommandList& list, const Buffer<float>& features, Buffer<float>& ef,
              Buffer<uint32_t>& labels, const Buffer<uint32_t>& cell_model, uint32_t select);

 private:
  int rows_, cols_, stride_;
  FeatureEnergyPush push_{};
  Buffer<float> terms_;
  Buffer<uint32_t> no_choice_;  // bound when every cell is scored
  Kernel kernel_;
};

// Convenience for tests and the CLI: uploads `grid`, runs the pass, downloads the field.
EnergyField feature_energy_vulkan(Context& ctx, const FeatureGrid& grid, const EnergyModel& model,
                                  Profiler* profiler = nullptr);
// With a second model for the chosen cells (CellModelChoice): two dispatches into one field.
EnergyField feature_energy_vulkan(Context& ctx, const FeatureGrid& grid, const EnergyModel& model,
                                  const CellModelChoice& second, Profiler* profiler = nullptr);

}  // namespace vkt::mrf
