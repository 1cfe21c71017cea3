// SPDX-License-Identifier: Apache-2.0
// Shaders (shaders/<name>.comp) this file drives:
//   energy  the feature energy Ef[cell][class] (000 Eq. 4) and the initial labels
#include "host/mrf/energy.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "host/common/worker_pool.h"
#include "host/grid/cell_feature_table.h"
#include "host/mrf/gibbs_math.h"

namespace vkt::mrf {
namespace {
constexpr float kEnergyClamp = 1e30f;  // bits 0x7149f2ca, as in energy.comp
}

void EnergyModel::prepare(int stride, const std::string& what) {
  size_t k = feature_index.size();
  if (k == 0) throw std::invalid_argument(what + ": the model has no features");
  if (stride > 32768) throw std::invalid_argument(what + ": more than 32768 cell features");
  for (int c = 0; c < 3; ++c) {
    if (mean[c].size() != k || stddev[c].size() != k) {
      throw std::invalid_argument(what + ": class " + std::to_string(c) + " has " +
                                  std::to_string(mean[c].size()) + " means and " +
                                  std::to_string(stddev[c].size()) + " deviations for " +
                                  std::to_string(k) + " features");
    }
  }
  for (size_t t = 0; t < k; ++t) {
    if (feature_index[t] < 0 || feature_index[t] >= stride) {
      throw std::invalid_argument(what + ": feature index " + std::to_string(feature_index[t]) +
                                  " outside the " + std::to_string(stride) + " cell features");
    }
  }
  if (min_count.empty()) min_count.assign(k, 1u);
  if (min_count.size() != k)
    throw std::invalid_argument(what + ": min_count needs one entry per feature");
  for (uint32_t m : min_count) {
    if (m > 65535u) throw std::invalid_argument(what + ": min_count above 65535");
  }
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(offset[c]))
      throw std::invalid_argument(what + ": class offsets must be finite");
    if (one_sided[c].empty()) one_sided[c].assign(k, 0);
    if (one_sided[c].size() != k)
      throw std::invalid_argument(what + ": one_sided needs one entry per feature");
  }
  for (int c = 0; c < 3; ++c) {
    inv_two_var[c].assign(k, 0.0f);
    log_term[c].assign(k, 0.0f);
    double logs = 0;
    for (size_t t = 0; t < k; ++t) {
      float s = stddev[c][t], m = mean[c][t];
      if (!(s > 0.0f) || !std::isfinite(s) || !std::isfinite(m)) {
        throw std::invalid_argument(what + ": class " + std::to_string(c) + " feature " +
                                    std::to_string(t) +
                                    " needs a finite mean and a standard "
                                    "deviation > 0");
      }
      inv_two_var[c][t] = float(1.0 / (2.0 * double(s) * double(s)));
      log_term[c][t] = float(std::log(std::sqrt(2.0 * std::numbers::pi) * double(s)));
      logs += std::log(std::sqrt(2.0 * std::numbers::pi) * double(s));
    }
    log_sum[c] = float(logs);
    if (!std::isfinite(weight_energy[c]))
      throw std::invalid_argument(what + ": weight energies must be finite");
    if (std::isnan(count_from[c]) || std::isnan(count_to[c]))
      throw std::invalid_argument(what + ": count gates must not be NaN");
  }
  if (std::isnan(obstacle_lock)) throw std::invalid_argument(what + ": obstacle_lock is NaN");
  for (auto& x : extra) {
    if (x.cls < 0 || x.cls > 2)
      throw std::invalid_argument(what + ": a mixture component's class must be 0, 1 or 2");
    if (x.mean.size() != k || x.stddev.size() != k) {
      throw std::invalid_argument(what +
                                  ": a mixture component needs one mean and deviation per feature");
    }
    if (!std::isfinite(x.weight_energy))
      throw std::invalid_argument(what + ": weight energies must be finite");
    x.inv_two_var.assign(k, 0.0f);
    x.log_term.assign(k, 0.0f);
    for (size_t t = 0; t < k; ++t) {
      float s = x.stddev[t], m = x.mean[t];
      if (!(s > 0.0f) || !std::isfinite(s) || !std::isfinite(m)) {
        throw std::invalid_argument(what +
                                    ": a mixture component needs finite means and deviations > 0");
      }
      x.inv_two_var[t] = float(1.0 / (2.0 * double(s) * double(s)));
      x.log_term[t] = float(std::log(std::sqrt(2.0 * std::numbers::pi) * double(s)));
    }
  }
  group_components();
}

void EnergyModel::group_components() {
  const size_t k = feature_index.size();
  std::vector<float> cuts{-INFINITY, INFINITY};
  for (int c = 0; c < 3; ++c) cuts.insert(cuts.end(), {count_from[c], count_to[c]});
  for (const auto& x : extra) cuts.insert(cuts.end(), {x.count_from, x.count_to});
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  struct Column {
    const float *mean, *inv, *log;
    float weight;
  };
  std::vector<std::vector<Column>> table;  // per interval and class: the columns in model order
  intervals.clear();
  for (size_t i = 0; i + 1 < cuts.size(); ++i) {
    CountInterval band;
    band.from = cuts[i];
    band.to = cuts[i + 1];
    const float count = band.from;  // every count of [from, to) is in the same components' bands
    for (int c = 0; c < 3; ++c) {
      std::vector<Column> cols;
      if (count >= count_from[c] && count < count_to[c])
        cols.push_back(
            {mean[c].data(), inv_two_var[c].data(), log_term[c].data(), weight_energy[c]});
      for (const auto& x : extra)
        if (x.cls == c && count >= x.count_from && count < x.count_to)
          cols.push_back({x.mean.data(), x.inv_two_var.data(), x.log_term.data(), x.weight_energy});
      table.push_back(std::move(cols));
    }
    intervals.push_back(band);
  }
  columns = 0;
  for (size_t i = 0; i < intervals.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const size_t n = table[i * 3 + size_t(c)].size();
      intervals[i].classes[size_t(c)] = {
          columns, uint32_t((n + kGroupWidth - 1) / kGroupWidth * kGroupWidth)};
      columns += intervals[i].classes[size_t(c)].width;
    }
  }
  group_mean.assign(k * columns, 0.0f);
  group_inv.assign(k * columns, 0.0f);
  group_log.assign(k * columns, 0.0f);
  group_weight.assign(columns, INFINITY);  // padding: never the least
  for (size_t i = 0; i < intervals.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const Group& g = intervals[i].classes[size_t(c)];
      const std::vector<Column>& cols = table[i * 3 + size_t(c)];
      for (size_t j = 0; j < cols.size(); ++j) {
        const size_t col = g.first + j;
        group_weight[col] = cols[j].weight;
        for (size_t t = 0; t < k; ++t) {
          group_mean[t * columns + col] = cols[j].mean[t];
          group_inv[t * columns + col] = cols[j].inv[t];
          group_log[t * columns + col] = cols[j].log[t];
        }
      }
    }
  }
}

uint32_t feature_min_count(const std::string& name) {
  const grid::CellFeatureInfo* f = grid::find_cell_feature(name);
  return f ? f->min_count : 1u;
}

namespace {
// Eq. 4 of one Gaussian (both sums, in term order), as add_term/finish_energy in the shader.
float gaussian_energy(const float* f, const EnergyModel& model, const std::vector<float>& mean,
                      const std::vector<float>& inv, const std::vector<float>& lt,
                      const std::vector<uint8_t>& one_sided) {
  float e = 0.0f, logs = 0.0f;
  const float count = f[0];
  for (size_t t = 0; t < model.feature_index.size(); ++t) {
    if (count < float(model.min_count[t])) continue;
    float v = f[model.feature_index[t]];
    if (!std::isfinite(v)) continue;  // a feature the cell lacks: marginalised, both parts
    logs = logs + lt[t];
    float d = v - mean[t];
    if (one_sided[t] && d > 0.0f) d = 0.0f;
    float term = d * d * inv[t];
    e = e + term;
  }
  e = e + logs;
  return e;
}
}  // namespace

float class_feature_energy(const float* f, const EnergyModel& model, int c) {
  const float count = f[0];
  float best = INFINITY;
  if (count >= model.count_from[c] && count < model.count_to[c]) {
    best = gaussian_energy(f, model, model.mean[c], model.inv_two_var[c], model.log_term[c],
                           model.one_sided[c]);
    best = best + model.weight_energy[c];
  }
  for (const auto& x : model.extra) {
    if (x.cls != c || !(count >= x.count_from && count < x.count_to)) continue;
    float e = gaussian_energy(f, model, x.mean, x.inv_two_var, x.log_term, model.one_sided[c]);
    e = e + x.weight_energy;
    best = std::min(best, e);
  }
  best = best + model.offset[c];
  return std::min(best, kEnergyClamp);
}

namespace {
// class_feature_energy of every class from the model's count-band groups: the same sums in the
// same order per component (columns side by side, kGroupWidth at a time), the least over the
// same components (exact, so its order does not matter).
void grouped_energies(const float* f, const EnergyModel& model, float* e) {
  constexpr int W = EnergyModel::kGroupWidth;
  const float count = f[0];
  const EnergyModel::CountInterval* band = nullptr;
  for (const auto& b : model.intervals)
    if (count >= b.from && count < b.to) band = &b;
  const size_t k = model.feature_index.size(), columns = model.columns;
  for (int c = 0; c < 3; ++c) {
    float best = INFINITY;
    const EnergyModel::Group g = band ? band->classes[size_t(c)] : EnergyModel::Group{};
    for (uint32_t j0 = g.first; j0 < g.first + g.width; j0 += W) {
      float sum[W] = {}, logs[W] = {};
      for (size_t t = 0; t < k; ++t) {
        if (count < float(model.min_count[t])) continue;
        const float v = f[model.feature_index[t]];
        if (!std::isfinite(v)) continue;  // a feature the cell lacks: both parts left out
        const bool one_sided = model.one_sided[size_t(c)][t] != 0;
        const float* mu = &model.group_mean[t * columns + j0];
        const float* inv = &model.group_inv[t * columns + j0];
        const float* lt = &model.group_log[t * columns + j0];
        for (int j = 0; j < W; ++j) {
          logs[j] = logs[j] + lt[j];
          float d = v - mu[j];
          if (one_sided && d > 0.0f) d = 0.0f;
          sum[j] = sum[j] + d * d * inv[j];
        }
      }
      for (int j = 0; j < W; ++j) {
        float x = sum[j] + logs[j];
        x = x + model.group_weight[j0 + uint32_t(j)];
        best = std::min(best, x);
      }
    }
    best = best + model.offset[size_t(c)];
    e[c] = std::min(best, kEnergyClamp);
  }
}
}  // namespace

void cell_feature_energies(const float* f, const EnergyModel& model, float* e) {
  if (model.columns > 0 || !model.intervals.empty()) {
    grouped_energies(f, model, e);
  } else {
    for (int c = 0; c < 3; ++c) e[c] = class_feature_energy(f, model, c);
  }
  // The lock, as energy.comp: the sum, the comparison and the clamp in float.
  if (e[2] + model.obstacle_lock < std::min(e[0], e[1])) {
    for (int c = 0; c < 2; ++c) e[c] = std::min(e[c] + kObstacleLockEnergy, kEnergyClamp);
  }
}

void check_features(const FeatureGrid& g, const std::string& what) {
  if (g.rows <= 0 || g.cols <= 0) throw std::invalid_argument(what + ": empty grid");
  if (g.stride < 1) throw std::invalid_argument(what + ": no features per cell");
  if (g.values.size() != g.cells() * size_t(g.stride)) {
    throw std::invalid_argument(what + ": " + std::to_string(g.values.size()) + " values for " +
                                std::to_string(g.rows) + " x " + std::to_string(g.cols) + " x " +
                                std::to_string(g.stride));
  }
}

EnergyField feature_energy_cpu(const FeatureGrid& g, const EnergyModel& model) {
  EnergyField field;
  feature_energy_cpu(g, model, field);
  return field;
}

namespace {
void check_choice(const FeatureGrid& g, const CellModelChoice& second) {
  if (!second.model) throw std::invalid_argument("feature_energy: the second model is missing");
  if (second.choice.size() != g.cells())
    throw std::invalid_argument("feature_energy: " + std::to_string(second.choice.size()) +
                                " model choices for " + std::to_string(g.cells()) + " cells");
  if (second.features) {
    check_features(*second.features, "the second model's features");
    if (second.features->rows != g.rows || second.features->cols != g.cols ||
        second.features->stride != g.stride)
      throw std::invalid_argument("feature_energy: the second model's features differ in shape");
  }
}
}  // namespace

void feature_energy_cpu(const FeatureGrid& g, const EnergyModel& model, EnergyField& field,
                        WorkerPool* pool, const CellModelChoice* second) {
  check_features(g);
  if (second) check_choice(g, *second);
  field.rows = g.rows;
  field.cols = g.cols;
  field.ef.assign(g.cells() * 4, 0.0f);
  field.initial.assign(g.cells(), kUnknownLabel);
  const int parts = pool ? pool->size() : 1;
  const float* second_values =
      second && second->features ? second->features->values.data() : g.values.data();
  const auto cells = [&](int t) {  // each cell's energies depend on its own features only
    const auto [c0, c1] = WorkerPool::split(int(g.cells()), t, parts);
    for (size_t cell = size_t(c0); cell < size_t(c1); ++cell) {
      const bool other = second && second->choice[cell] != 0;
      const float* f = (other ? second_values : g.values.data()) + cell * size_t(g.stride);
      if (!(f[0] > 0.0f)) continue;
      float* e = field.ef.data() + cell * 4;
      cell_feature_energies(f, other ? *second->model : model, e);
      field.initial[cell] = e[0] <= e[1] && e[0] <= e[2] ? 0 : (e[1] <= e[2] ? 1 : 2);
    }
  };
  if (pool)
    pool->run(cells);
  else
    cells(0);
}

double total_energy(const EnergyField& field, std::span<const uint8_t> labels, float alpha,
                    bool eight) {
  if (labels.size() != field.cells())
    throw std::invalid_argument("total_energy: label count differs");
  double total = 0;
  for (int y = 0; y < field.rows; ++y) {
    for (int x = 0; x < field.cols; ++x) {
      size_t i = size_t(y) * field.cols + x;
      uint32_t degree = 0;
      uint32_t packed =
          count_neighbours(labels.data(), x, y, field.rows, field.cols, eight, degree);
      uint8_t l = labels[i];
      int same = int((packed >> (8 * l)) & 255u);
      total += double(int(degree) - 2 * same);
      if (l < 3) total += double(alpha) * double(field.ef[i * 4 + l]);
    }
  }
  return total;
}

namespace {
// The extra mixture components grouped by count band for the shader: the sorted distinct band
// ends cut the count axis into intervals [lo, hi); each interval lists, in model order, the
// components whose band holds all of it (a component of overlapping bands is listed in each).
// A cell's count lies in at most one interval, and the components listed there are exactly those
// class_feature_energy takes for it, in its order, so the per-class min sees the same sequence.
struct BandInterval {
  float lo, hi;
  std::vector<size_t> components;  // indices into EnergyModel::extra
};

std::vector<BandInterval> band_intervals(const EnergyModel& model) {
  std::vector<float> ends;
  for (const auto& x : model.extra) {
    ends.push_back(x.count_from);
    ends.push_back(x.count_to);
  }
  std::sort(ends.begin(), ends.end());
  ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
  std::vector<BandInterval> out;
  for (size_t j = 0; j + 1 < ends.size(); ++j) {
    BandInterval b{ends[j], ends[j + 1], {}};
    for (size_t x = 0; x < model.extra.size(); ++x) {
      const auto& e = model.extra[x];
      if (e.count_from <= b.lo && e.count_to >= b.hi) b.components.push_back(x);
    }
    if (!b.components.empty()) out.push_back(std::move(b));
  }
  return out;
}

size_t term_count(const EnergyModel& model) {
  size_t k = model.feature_index.size(), n = 3 * k;
  for (const auto& b : band_intervals(model)) n += 1 + b.components.size() * (k + 1);
  return n;
}
}  // namespace

FeatureEnergyPass::FeatureEnergyPass(Context& ctx, int rows, int cols, int stride,
                                     const EnergyModel& model)
    : rows_(rows),
      cols_(cols),
      stride_(stride),
      terms_(ctx, term_count(model) * 4),
      no_choice_(ctx, 1),
      kernel_(ctx, "energy", {64, 1, 1}) {
  if (model.inv_two_var[0].size() != model.feature_index.size()) {
    throw std::invalid_argument("FeatureEnergyPass: call EnergyModel::prepare() first");
  }
  size_t k = model.feature_index.size();
  const std::vector<BandInterval> bands = band_intervals(model);
  std::vector<float> terms(term_count(model) * 4, 0.0f);
  auto put = [&](float* term, int c, size_t t, float mean, float inv_two_var, float log_term) {
    // feature index (bits 0-14), one-sided flag (bit 15), min_count (bits 16-31)
    term[0] = std::bit_cast<float>(uint32_t(model.feature_index[t]) |
                                   (uint32_t(model.one_sided[c][t] != 0) << 15) |
                                   (model.min_count[t] << 16));
    term[1] = mean;
    term[2] = inv_two_var;
    term[3] = log_term;
  };
  for (int c = 0; c < 3; ++c) {
    for (size_t t = 0; t < k; ++t) {
      put(terms.data() + (c * k + t) * 4, c, t, model.mean[c][t], model.inv_two_var[c][t],
          model.log_term[c][t]);
    }
  }
  // The band table (one entry per interval: first term index of its components, lo, hi, end),
  // then each interval's components: a header (class, weight energy) and its k terms.
  size_t next = 3 * k + bands.size();
  for (size_t j = 0; j < bands.size(); ++j) {
    float* entry = terms.data() + (3 * k + j) * 4;
    entry[0] = std::bit_cast<float>(uint32_t(next));
    entry[1] = bands[j].lo;
    entry[2] = bands[j].hi;
    for (size_t x : bands[j].components) {
      const auto& e = model.extra[x];
      float* head = terms.data() + next * 4;
      head[0] = std::bit_cast<float>(uint32_t(e.cls));
      head[1] = e.weight_energy;
      for (size_t t = 0; t < k; ++t)
        put(head + (t + 1) * 4, e.cls, t, e.mean[t], e.inv_two_var[t], e.log_term[t]);
      next += k + 1;
    }
    entry[3] = std::bit_cast<float>(uint32_t(next));
  }
  if (next > UINT32_MAX) throw std::invalid_argument("FeatureEnergyPass: too many components");
  terms_.upload(terms);
  push_.cells = uint32_t(size_t(rows) * size_t(cols));
  push_.stride = uint32_t(stride);
  push_.terms_per_class = uint32_t(k);
  push_.bands = uint32_t(bands.size());
  for (int c = 0; c < 3; ++c) push_.offset[c] = model.offset[c];
  push_.obstacle_lock = model.obstacle_lock;
  for (int c = 0; c < 3; ++c) push_.weight_energy[c] = model.weight_energy[c];
  for (int c = 0; c < 3; ++c) push_.count_from[c] = model.count_from[c];
  for (int c = 0; c < 3; ++c) push_.count_to[c] = model.count_to[c];
  push_.cell_select = kAllCells;
  no_choice_.fill_bytes(0);
}

void FeatureEnergyPass::record(CommandList& list, const Buffer<float>& features, Buffer<float>& ef,
                               Buffer<uint32_t>& labels) {
  size_t cells = size_t(rows_) * size_t(cols_);
  if (features.size() < cells * size_t(stride_) || ef.size() < cells * 4 || labels.size() < cells) {
    throw std::invalid_argument("FeatureEnergyPass: buffers smaller than the grid");
  }
  list.dispatch(kernel_, {&features, &terms_, &ef, &labels, &no_choice_}, push_, {uint32_t(cells)});
}

void FeatureEnergyPass::record(CommandList& list, const Buffer<float>& features, Buffer<float>& ef,
                               Buffer<uint32_t>& labels, const Buffer<uint32_t>& cell_model,
                               uint32_t select) {
  size_t cells = size_t(rows_) * size_t(cols_);
  if (features.size() < cells * size_t(stride_) || ef.size() < cells * 4 || labels.size() < cells ||
      cell_model.size() < cells) {
    throw std::invalid_argument("FeatureEnergyPass: buffers smaller than the grid");
  }
  if (select == kAllCells) throw std::invalid_argument("FeatureEnergyPass: select a model");
  FeatureEnergyPush push = push_;
  push.cell_select = select;
  list.dispatch(kernel_, {&features, &terms_, &ef, &labels, &cell_model}, push, {uint32_t(cells)});
}

EnergyField feature_energy_vulkan(Context& ctx, const FeatureGrid& g, const EnergyModel& model,
                                  Profiler* profiler) {
  check_features(g);
  Buffer<float> features(ctx, g.values);
  Buffer<float> ef(ctx, g.cells() * 4);
  Buffer<uint32_t> labels(ctx, g.cells());
  ef.fill_bytes(0xff);  // poison: an unwritten element shows up as NaN
  labels.fill_bytes(0xff);
  FeatureEnergyPass pass(ctx, g.rows, g.cols, g.stride, model);
  CommandList list(ctx);
  list.begin();
  list.begin_region("feature_energy");
  pass.record(list, features, ef, labels);
  list.end_region();
  list.end();
  list.run(profiler);
  EnergyField field;
  field.rows = g.rows;
  field.cols = g.cols;
  field.ef = ef.download();
  auto l = labels.download();
  field.initial.assign(l.begin(), l.end());
  for (uint32_t v : l) {
    if (v > 3) throw std::runtime_error("feature_energy: the shader left a label unwritten");
  }
  return field;
}

EnergyField feature_energy_vulkan(Context& ctx, const FeatureGrid& g, const EnergyModel& model,
                                  const CellModelChoice& second, Profiler* profiler) {
  check_features(g);
  check_choice(g, second);
  Buffer<float> features(ctx, g.values);
  std::optional<Buffer<float>> other;
  if (second.features) other.emplace(ctx, second.features->values);
  std::vector<uint32_t> wide(second.choice.begin(), second.choice.end());
  Buffer<uint32_t> choice(ctx, std::span<const uint32_t>(wide));
  Buffer<float> ef(ctx, g.cells() * 4);
  Buffer<uint32_t> labels(ctx, g.cells());
  ef.fill_bytes(0xff);  // poison: an unwritten element shows up as NaN
  labels.fill_bytes(0xff);
  FeatureEnergyPass first_pass(ctx, g.rows, g.cols, g.stride, model);
  FeatureEnergyPass second_pass(ctx, g.rows, g.cols, g.stride, *second.model);
  CommandList list(ctx);
  list.begin();
  list.begin_region("feature_energy");
  first_pass.record(list, features, ef, labels, choice, 0);
  second_pass.record(list, other ? *other : features, ef, labels, choice, 1);
  list.end_region();
  list.end();
  list.run(profiler);
  EnergyField field;
  field.rows = g.rows;
  field.cols = g.cols;
  field.ef = ef.download();
  auto l = labels.download();
  field.initial.assign(l.begin(), l.end());
  for (uint32_t v : l) {
    if (v > 3) throw std::runtime_error("feature_energy: the shader left a label unwritten");
  }
  return field;
}

}  // namespace vkt::mrf
