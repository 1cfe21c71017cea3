// SPDX-License-Identifier: Apache-2.0
// Shaders (shaders/<name>.comp) this file drives:
//   gibbs_pack / gibbs_unpack  labels <-> the packed bytes gibbs_chromatic updates in place
//   gibbs_chromatic            one colour of one sweep (the default schedule)
//   gibbs_synchronous          one sweep from a snapshot (000 Sec. IV-B)
//   gibbs_stop_args            the early stop: the next sweeps' indirect workgroup counts
//   gibbs_naive                the naive baseline of perf/bench_mrf.cpp
//   gibbs_tiled                several sweeps per dispatch over tiles with halos (GPUs)
//   gibbs_tiled_final          gibbs_tiled with the early stop: the last output copied back
//   gibbs_posterior            the posterior counts' sweeps at the final temperature
#include "host/mrf/gibbs.h"

#include <algorithm>
#include <barrier>
#include <cmath>
#include <stdexcept>
#include <string>
#include <thread>

#include "host/common/philox.h"
#include "host/common/worker_pool.h"
#include "host/mrf/gibbs_math.h"

namespace vkt::mrf {

const char* to_string(CpuAlgorithm a) {
  switch (a) {
    case CpuAlgorithm::Basic: return "basic";
    case CpuAlgorithm::Feature: return "feature";
    case CpuAlgorithm::Multicore: return "multicore";
  }
  return "?";
}

void Schedule::check() const {
  auto bad = [](const std::string& what) { throw std::invalid_argument("schedule: " + what); };
  if (!(t0 > 0.0f) || !std::isfinite(t0))
    bad("start temperature must be > 0, got " + std::to_string(t0));
  if (!(rate > 0.0f && rate <= 1.0f)) bad("rate must be in (0, 1], got " + std::to_string(rate));
  if (!(tmin >= 0.0f) || !std::isfinite(tmin))
    bad("end temperature must be >= 0, got " + std::to_string(tmin));
  if (max_sweeps < 0 || max_sweeps > 100000)
    bad("sweeps must be in [0, 100000], got " + std::to_string(max_sweeps));
  if (!(stop_fraction >= 0.0 && stop_fraction <= 1.0)) bad("stop fraction must be in [0, 1]");
  if (stop_every < 1 || stop_every > 100000)
    bad("stop_every must be in [1, 100000], got " + std::to_string(stop_every));
}

const char* to_string(GibbsKernel k) {
  switch (k) {
    case GibbsKernel::Fast: return "gibbs_chromatic";
    case GibbsKernel::Naive: return "gibbs_naive";
    case GibbsKernel::Tiled: return "gibbs_tiled";
    case GibbsKernel::Auto: return "auto";
  }
  return "?";
}

TiledShape tiled_shape(const MrfOptions& o, GibbsTiling tiling, uint32_t shared_limit) {
  if (tiling.tile <= 0 || tiling.tile % 8 != 0 || tiling.tile > 1024)
    throw std::invalid_argument(
        "gibbs: the tile must be a positive multiple of 8 up to 1024, got " +
        std::to_string(tiling.tile));
  if (tiling.sweeps < 1 || tiling.sweeps > 64)
    throw std::invalid_argument("gibbs: sweeps per dispatch must be in [1, 64], got " +
                                std::to_string(tiling.sweeps));
  TiledShape t;
  t.tile = tiling.tile;
  t.sweeps = tiling.sweeps;
  // The early stop is tested between dispatches only: k must divide stop_every.
  if (o.schedule.stop_fraction > 0.0) {
    while (o.schedule.stop_every % t.sweeps != 0) --t.sweeps;
  }
  const int colours = o.eight() ? 4 : 2;
  t.halo_y = colours * t.sweeps;
  t.halo_x = (t.halo_y + 7) / 8 * 8;
  t.width = t.tile + 2 * t.halo_x;
  t.height = t.tile + 2 * t.halo_y;
  // Per loaded cell a label and three energies; the per-sweep change counters.
  t.shared_bytes = size_t(t.width) * size_t(t.height) * 16 + size_t(t.sweeps) * 4;
  t.fits = o.update == Update::Chromatic && t.shared_bytes <= shared_limit;
  return t;
}

std::vector<float> Schedule::temperatures() const {
  check();
  std::vector<float> t;
  for (int s = 0; s < max_sweeps; ++s) {
    double T = double(t0) * std::pow(double(rate), double(s));
    if (T < double(tmin) || T < 1e-30) break;
    t.push_back(float(T));
  }
  return t;
}

uint32_t Schedule::stop_threshold(size_t cells) const {
  if (stop_fraction <= 0.0) return 0;
  return std::max<uint32_t>(1, uint32_t(std::ceil(stop_fraction * double(cells))));
}

namespace {
// Blocks of four cells of one colour per row in the chromatic order (Philox counters, and
// gibbs_chromatic's invocations): ceil(ceil(cols / 2) / 4).
uint32_t blocks_per_row(int cols) { return ((uint32_t(cols) + 1) / 2 + 3) / 4; }

// Everything one sweep phase needs; the phase's rows are split over threads.
struct Sweeper {
  const EnergyField& field;
  const MrfOptions& o;
  CpuAlgorithm algorithm;
  const FeatureGrid* features;
  const EnergyModel* model;
  int rows, cols;

  // Ef of a cell: precomputed (Feature, Multicore) or recomputed (Basic).
  void energies(size_t index, float* ef) const {
    if (algorithm != CpuAlgorithm::Basic) {
      std::copy_n(field.ef.data() + index * 4, 3, ef);
      return;
    }
    const float* f = features->values.data() + index * size_t(features->stride);
    cell_feature_energies(f, *model, ef);
  }

  // Rows of a phase: chromatic 8-neighbourhood colours use every other row.
  int phase_rows(int colour) const {
    if (o.update == Update::Chromatic && o.eight()) return (rows - (colour >> 1) + 1) / 2;
    return rows;
  }

  // Updates rows [ry0, ry1) of colour `colour` in place; returns the cells changed.
  uint32_t chromatic(uint8_t* labels, int colour, int sweep, float inv_t, int ry0, int ry1) const {
    uint32_t blocks = blocks_per_row(cols);
    uint32_t changed = 0;
    float ef[3];
    for (int ry = ry0; ry < ry1; ++ry) {
      int y = o.eight() ? 2 * ry + (colour >> 1) : ry;
      int px = o.eight() ? (colour & 1) : ((colour + y) & 1);
      const uint8_t* row = labels + size_t(y) * cols;
      for (uint32_t bx = 0; bx < blocks; ++bx) {
        // Far from the sensor most cells are unknown (never sampled): a block with none to
        // sample skips its Philox draw, which nothing else reads (the shader does the same).
        bool any = false;
        for (int j = 0; j < 4; ++j) {
          int x = px + 2 * int(4 * bx + j);
          any |= x < cols && row[x] != kUnknownLabel;
        }
        if (!any) continue;
        auto r = philox4x32_10({uint32_t(y) * blocks + bx, uint32_t(sweep), uint32_t(colour), 0},
                               {o.seed, o.stream});
        for (int j = 0; j < 4; ++j) {
          int x = px + 2 * int(4 * bx + j);
          if (x >= cols) break;
          size_t index = size_t(y) * cols + x;
          uint8_t old = labels[index];
          if (old == kUnknownLabel) continue;
          uint32_t degree = 0;
          uint32_t packed = count_neighbours(labels, x, y, rows, cols, o.eight(), degree);
          energies(index, ef);
          uint8_t next = gibbs_choose(packed, degree, ef, o.alpha, inv_t, philox_uniform(r[j]));
          if (next != old) {
            labels[index] = next;
            ++changed;
          }
        }
      }
    }
    return changed;
  }

  // Synchronous: rows [y0, y1) of `out` from the snapshot `in`.
  uint32_t synchronous(const uint8_t* in, uint8_t* out, int sweep, float inv_t, int y0,
                       int y1) const {
    uint32_t blocks = uint32_t((cols + 3) / 4);
    uint32_t changed = 0;
    float ef[3];
    for (int y = y0; y < y1; ++y) {
      for (int x = 0; x < cols; ++x) {
        size_t index = size_t(y) * cols + x;
        uint8_t old = in[index];
        if (old == kUnknownLabel) {
          out[index] = old;
          continue;
        }
        auto r = philox4x32_10({uint32_t(y) * blocks + uint32_t(x) / 4, uint32_t(sweep), 4, 0},
                               {o.seed, o.stream});
        uint32_t degree = 0;
        uint32_t packed = count_neighbours(in, x, y, rows, cols, o.eight(), degree);
        energies(index, ef);
        uint8_t next = gibbs_choose(packed, degree, ef, o.alpha, inv_t, philox_uniform(r[x & 3]));
        out[index] = next;
        changed += next != old;
      }
    }
    return changed;
  }
};

}  // namespace

namespace {
SweepStats run_gibbs_cpu(const EnergyField& field, std::span<uint8_t> labels, const MrfOptions& o,
                         CpuAlgorithm algorithm, int threads, const FeatureGrid* features,
                         const EnergyModel* model, WorkerPool* pool) {
  if (labels.size() != field.cells())
    throw std::invalid_argument("gibbs: label count differs from the grid");
  if (algorithm == CpuAlgorithm::Basic) {
    if (!features || !model)
      throw std::invalid_argument("gibbs: the Basic algorithm needs the features and the model");
    check_features(*features);
    if (features->rows != field.rows || features->cols != field.cols) {
      throw std::invalid_argument("gibbs: features and energy field differ in shape");
    }
  }
  const std::vector<float> temps = o.schedule.temperatures();
  const uint32_t threshold = o.schedule.stop_threshold(field.cells());
  Sweeper sw{field, o, algorithm, features, model, field.rows, field.cols};
  const int colours = o.colours();
  int workers =
      pool ? pool->size()
      : algorithm == CpuAlgorithm::Multicore
          ? (threads > 0 ? threads : int(std::max(1u, std::thread::hardware_concurrency())))
          : 1;
  workers = std::min(workers, std::max(1, field.rows / 2));

  std::vector<uint8_t> other(o.update == Update::Synchronous ? labels.size() : 0);
  uint8_t* buffers[2] = {labels.data(), other.data()};
  SweepStats stats;
  std::vector<uint32_t> changed(size_t(workers), 0);
  bool stop = false;
  int sweep = 0, colour = 0;

  // Runs after every phase, on one thread: sums the counts, advances sweep/colour, decides stop.
  auto phase_done = [&]() noexcept {
    if (++colour < colours) return;
    uint32_t total = 0;
    for (auto& c : changed) total += std::exchange(c, 0u);
    stats.changes.push_back(total);
    colour = 0;
    ++sweep;
    stats.sweeps = sweep;
    if (sweep >= int(temps.size()) ||
        (threshold > 0 && total < threshold && o.schedule.stop_tested_after(sweep - 1)))
      stop = true;
  };
  auto phase = [&](int t) {  // part t of the current colour's rows
    int n = sw.phase_rows(colour);
    int r0 = int(int64_t(n) * t / workers), r1 = int(int64_t(n) * (t + 1) / workers);
    float inv_t = float(1.0 / double(temps[size_t(sweep)]));
    if (o.update == Update::Synchronous) {
      changed[size_t(t)] +=
          sw.synchronous(buffers[sweep & 1], buffers[(sweep + 1) & 1], sweep, inv_t, r0, r1);
    } else {
      changed[size_t(t)] += sw.chromatic(labels.data(), colour, sweep, inv_t, r0, r1);
    }
  };
  auto work = [&](int t, auto&& sync) {
    while (!stop) {
      phase(t);
      sync();
    }
  };
  if (temps.empty()) return stats;
  if (pool && workers > 1) {  // a phase a job: the pool's return is the barrier
    while (!stop) {
      pool->run([&](int t) {
        if (t < workers) phase(t);
      });
      phase_done();
    }
  } else if (workers == 1) {
    work(0, [&] { phase_done(); });
  } else {
    std::barrier barrier(workers, phase_done);
    std::vector<std::thread> threads;
    for (int t = 1; t < workers; ++t)
      threads.emplace_back([&, t] { work(t, [&] { barrier.arrive_and_wait(); }); });
    work(0, [&] { barrier.arrive_and_wait(); });
    for (auto& th : threads) th.join();
  }
  if (o.update == Update::Synchronous && (stats.sweeps & 1))
    std::copy(other.begin(), other.end(), labels.begin());
  return stats;
}
}  // namespace

SweepStats gibbs_cpu(const EnergyField& field, std::span<uint8_t> labels, const MrfOptions& o,
                     CpuAlgorithm algorithm, int threads, const FeatureGrid* features,
                     const EnergyModel* model) {
  return run_gibbs_cpu(field, labels, o, algorithm, threads, features, model, nullptr);
}

SweepStats gibbs_cpu(const EnergyField& field, std::span<uint8_t> labels, const MrfOptions& o,
                     WorkerPool& pool) {
  return run_gibbs_cpu(field, labels, o, CpuAlgorithm::Feature, 0, nullptr, nullptr, &pool);
}

namespace {
void check_posterior_sweeps(int sweeps) {
  if (sweeps < 1 || sweeps > 10000)
    throw std::invalid_argument("gibbs: posterior sweeps must be in [1, 10000], got " +
                                std::to_string(sweeps));
}
// 1 / the chain's temperature: `temperature` when > 0, else the schedule's last.
float posterior_inv_t(const MrfOptions& o, float temperature) {
  if (!(temperature >= 0.0f) || !std::isfinite(temperature) || temperature > 1e6f)
    throw std::invalid_argument("gibbs: the posterior temperature must be in [0, 1e6], got " +
                                std::to_string(temperature));
  const std::vector<float> temps = o.schedule.temperatures();
  if (temps.empty()) throw std::invalid_argument("gibbs: posterior counts need a schedule");
  return float(1.0 / double(temperature > 0.0f ? temperature : temps.back()));
}
// The chain's options: the chromatic update of the schedule's neighbourhood.
MrfOptions posterior_options(const MrfOptions& o) {
  MrfOptions c = o;
  c.update = Update::Chromatic;
  c.schedule.stop_fraction = 0.0;
  return c;
}
}  // namespace

std::vector<uint32_t> posterior_counts_cpu(const EnergyField& field,
                                           std::span<const uint8_t> labels, const MrfOptions& o,
                                           int sweeps, float temperature) {
  check_posterior_sweeps(sweeps);
  if (labels.size() != field.cells())
    throw std::invalid_argument("gibbs: label count differs from the grid");
  const float inv_t = posterior_inv_t(o, temperature);
  const std::vector<float> temps = o.schedule.temperatures();
  const MrfOptions c = posterior_options(o);
  Sweeper sw{field, c, CpuAlgorithm::Feature, nullptr, nullptr, field.rows, field.cols};
  std::vector<uint8_t> chain(labels.begin(), labels.end());
  std::vector<uint32_t> counts(field.cells() * 3, 0);
  for (int k = 0; k < sweeps; ++k) {
    const int sweep = int(temps.size()) + k;
    for (int colour = 0; colour < c.colours(); ++colour)
      sw.chromatic(chain.data(), colour, sweep, inv_t, 0, sw.phase_rows(colour));
    for (size_t i = 0; i < chain.size(); ++i)
      if (chain[i] != kUnknownLabel) ++counts[i * 3 + chain[i]];
  }
  return counts;
}

void posterior_from_counts(std::span<const uint32_t> counts, std::span<const uint8_t> labels,
                           int sweeps, std::span<float> out) {
  check_posterior_sweeps(sweeps);
  if (counts.size() != labels.size() * 3 || out.size() != counts.size())
    throw std::invalid_argument("gibbs: posterior counts of another grid size");
  for (size_t i = 0; i < labels.size(); ++i)
    for (size_t l = 0; l < 3; ++l)
      out[i * 3 + l] = labels[i] == kUnknownLabel ? NAN : float(counts[i * 3 + l]) / float(sweeps);
}

// ---- Vulkan ---------------------------------------------------------------------------------

namespace {
// Auto: Tiled on GPU paths, Fast on CPU devices; Tiled falls back to Fast where it does not fit
// or for the synchronous update.
GibbsKernel resolve_kernel(Context& ctx, const MrfOptions& o, GibbsKernel k, GibbsTiling tiling) {
  if (k == GibbsKernel::Auto) k = ctx.info().cpu_paths() ? GibbsKernel::Fast : GibbsKernel::Tiled;
  if (k == GibbsKernel::Tiled && !tiled_shape(o, tiling, ctx.info().shared_memory_bytes).fits)
    k = GibbsKernel::Fast;
  return k;
}
const char* shader_for(const MrfOptions& o, GibbsKernel k) {
  if (o.update == Update::Synchronous) return "gibbs_synchronous";
  if (k == GibbsKernel::Tiled) return "gibbs_tiled";
  return k == GibbsKernel::Naive ? "gibbs_naive" : "gibbs_chromatic";
}
std::array<uint32_t, 3> local_size_for(const MrfOptions& o, GibbsKernel k) {
  if (o.update == Update::Synchronous || k == GibbsKernel::Naive) return {8, 8, 1};
  return {64, 1, 1};  // gibbs_chromatic: one-dimensional over the colour's blocks; gibbs_tiled
}
bool uses_packed(const MrfOptions& o, GibbsKernel k) {
  return o.update == Update::Chromatic && k == GibbsKernel::Fast;
}
uint32_t pitch_for(int cols) { return (uint32_t(cols) + 3) / 4; }
// Specialization constants 3, 4 of gibbs_chromatic: the colour (4: from the push constants)
// and the blocks per row.
std::vector<uint32_t> chromatic_constants(uint32_t colour, int cols) {
  return {colour, blocks_per_row(cols)};
}
// Specialization constants 3..7 of gibbs_tiled: T, the halo's columns and rows, k, eight.
std::vector<uint32_t> constants_for(const MrfOptions& o, GibbsKernel k, int cols,
                                    const TiledShape& t) {
  if (k == GibbsKernel::Tiled && o.update == Update::Chromatic) {
    return {uint32_t(t.tile), uint32_t(t.halo_x), uint32_t(t.halo_y), uint32_t(t.sweeps),
            o.eight() ? 1u : 0u};
  }
  return uses_packed(o, k) ? chromatic_constants(4, cols) : std::vector<uint32_t>{};
}
bool tiled_run(const MrfOptions& o, GibbsKernel k) {
  return k == GibbsKernel::Tiled && o.update == Update::Chromatic;
}
}  // namespace

GibbsPass::GibbsPass(Context& ctx, int rows, int cols, const MrfOptions& options,
                     GibbsKernel kernel, GibbsTiling tiling)
    : rows_(rows),
      cols_(cols),
      options_(options),
      which_(resolve_kernel(ctx, options, kernel, tiling)),
      shape_(tiled_run(options, which_)
                 ? tiled_shape(options, tiling, ctx.info().shared_memory_bytes)
                 : TiledShape{}),
      temperatures_(options.schedule.temperatures()),
      stop_threshold_(options.schedule.stop_threshold(size_t(rows) * size_t(cols))),
      // gibbs_tiled: one more slot, the marker of the last dispatch that ran
      counts_(ctx, std::max<size_t>(1, temperatures_.size()) + 1),
      scratch_(ctx, options.update == Update::Synchronous || tiled_run(options, which_)
                        ? size_t(rows) * size_t(cols)
                        : 1),
      packed_(ctx, uses_packed(options, which_) ? size_t(rows) * pitch_for(cols) : 1),
      stop_args_(ctx, skips_stopped_sweeps() ? std::max<size_t>(1, temperatures_.size()) * 12 : 1),
      kernel_(ctx, shader_for(options, which_), local_size_for(options, which_),
              constants_for(options, which_, cols, shape_)) {
  if (rows <= 0 || cols <= 0) throw std::invalid_argument("gibbs: empty grid");
  kernel = which_;
  if (tiled_run(options, kernel)) {
    std::vector<float> inv(std::max<size_t>(1, temperatures_.size()), 0.0f);
    for (size_t s = 0; s < temperatures_.size(); ++s)
      inv[s] = float(1.0 / double(temperatures_[s]));
    inv_t_ = std::make_unique<Buffer<float>>(ctx, inv);
    if (stop_threshold_ > 0) {
      tiled_final_ =
          std::make_unique<Kernel>(ctx, "gibbs_tiled_final", std::array<uint32_t, 3>{64, 1, 1});
    }
  }
  if (uses_packed(options, kernel)) {
    // One pipeline per colour (specialization constant 3): byte positions fold to constants.
    if (options.eight()) {
      for (uint32_t c = 0; c < 4; ++c) {
        colour_kernels_.push_back(std::make_unique<Kernel>(
            ctx, "gibbs_chromatic", local_size_for(options, kernel), chromatic_constants(c, cols)));
      }
    }
    pack_ = std::make_unique<Kernel>(ctx, "gibbs_pack", std::array<uint32_t, 3>{8, 8, 1});
    unpack_ = std::make_unique<Kernel>(ctx, "gibbs_unpack", std::array<uint32_t, 3>{8, 8, 1});
  }
  // Sweep 0 is dispatched directly; the counts of the later sweeps are written by the list itself.
  if (skips_stopped_sweeps()) {
    stop_args_kernel_ =
        std::make_unique<Kernel>(ctx, "gibbs_stop_args", std::array<uint32_t, 3>{1, 1, 1});
  }
}

std::vector<GibbsPass::SweepDispatch> GibbsPass::sweep_dispatches() {
  const uint32_t rows = uint32_t(rows_), cols = uint32_t(cols_);
  std::vector<SweepDispatch> d;
  if (options_.update == Update::Synchronous || which_ == GibbsKernel::Naive) {
    for (int c = 0; c < options_.colours(); ++c)
      d.push_back({&kernel_, {cols, rows}, kernel_.groups_for({cols, rows})});
    return d;
  }
  for (int c = 0; c < options_.colours(); ++c) {
    uint32_t colour_rows = options_.eight() ? (rows - uint32_t(c >> 1) + 1) / 2 : rows;
    Kernel* k = colour_kernels_.empty() ? &kernel_ : colour_kernels_[size_t(c)].get();
    Extent elements{blocks_per_row(cols_) * colour_rows};
    d.push_back({k, elements, k->groups_for(elements)});
  }
  return d;
}

void GibbsPass::record(CommandList& list, const Buffer<float>& ef, Buffer<uint32_t>& labels) {
  size_t cells = size_t(rows_) * size_t(cols_);
  if (ef.size() < cells * 4 || labels.size() < cells)
    throw std::invalid_argument("gibbs: buffers smaller than the grid");
  if (temperatures_.empty()) return;
  list.fill(counts_, 0);
  if (tiled_run(options_, which_)) {
    record_tiled(list, ef, labels);
    return;
  }
  const GibbsPackPush pack{uint32_t(rows_), uint32_t(cols_), pitch_for(cols_), 0};
  if (pack_) {
    list.concurrent();
    list.dispatch(*pack_, {&labels, &packed_}, pack, {pack.pitch, pack.rows});
  }
  GibbsPush push{uint32_t(rows_),
                 uint32_t(cols_),
                 0,
                 0,
                 options_.seed,
                 options_.stream,
                 options_.eight() ? 1u : 0u,
                 stop_threshold_,
                 options_.alpha,
                 0.0f,
                 0};
  const std::vector<SweepDispatch> dispatches = sweep_dispatches();
  GibbsStopArgsPush args{0, stop_threshold_, uint32_t(dispatches.size()), 0, {}, {}};
  for (size_t d = 0; d < dispatches.size(); ++d) {
    args.groups_x[d] = dispatches[d].groups.x;
    args.groups_y[d] = dispatches[d].groups.y;
  }
  for (size_t s = 0; s < temperatures_.size(); ++s) {
    push.sweep = uint32_t(s);
    push.inv_t = float(1.0 / double(temperatures_[s]));
    // The stop is tested before the first sweep of each stop group (every sweep by default);
    // the group's other sweeps use the workgroup counts written for its first.
    const size_t group = size_t(options_.schedule.stop_group_start(int(s)));
    push.stop_sweep = uint32_t(group);
    // (Sweeps of the first group have nothing to test: they run directly.)
    const bool indirect = skips_stopped_sweeps() && group > 0;
    if (indirect && group == s) {
      args.sweep = uint32_t(s);
      list.dispatch(*stop_args_kernel_, {&counts_, &stop_args_}, args, {1});
    }
    // Dispatch d of sweep s, directly or with the counts gibbs_stop_args wrote.
    auto issue = [&](size_t d, std::initializer_list<const BufferBase*> buffers) {
      push.colour = options_.update == Update::Synchronous ? 4u : uint32_t(d);
      Kernel& k = *dispatches[d].kernel;
      if (indirect) {
        list.dispatch_indirect(k, buffers, push, stop_args_, (group * 4 + d) * 12);
      } else {
        list.dispatch(k, buffers, push, dispatches[d].elements);
      }
    };
    for (size_t d = 0; d < dispatches.size(); ++d) {
      if (options_.update == Update::Synchronous) {
        Buffer<uint32_t>& in = (s & 1) ? scratch_ : labels;
        Buffer<uint32_t>& out = (s & 1) ? labels : scratch_;
        issue(d, {&ef, &in, &out, &counts_});
      } else if (which_ == GibbsKernel::Naive) {
        issue(d, {&ef, &labels, &counts_});
      } else {
        issue(d, {&ef, &packed_, &counts_});
      }
    }
  }
  if (options_.update == Update::Synchronous && (temperatures_.size() & 1))
    list.copy(scratch_, labels);
  if (unpack_) list.dispatch(*unpack_, {&packed_, &labels}, pack, {pack.cols, pack.rows});
}

// gibbs_tiled: dispatch d runs sweeps d k .. d k + k - 1 (fewer in the last), reads label
// buffer d mod 2 (0: `labels`, 1: scratch_) and writes the other. With the early stop, dispatch
// d > 0 is indirect: gibbs_stop_args writes its workgroup counts before the first dispatch of
// each stop group (k divides stop_every), and gibbs_tiled_final copies the last output back.
void GibbsPass::record_tiled(CommandList& list, const Buffer<float>& ef, Buffer<uint32_t>& labels) {
  const int k = shape_.sweeps, sweeps = int(temperatures_.size());
  const int dispatches = (sweeps + k - 1) / k;
  const Extent groups{uint32_t((cols_ + shape_.tile - 1) / shape_.tile),
                      uint32_t((rows_ + shape_.tile - 1) / shape_.tile)};
  kernel_.check_groups(groups);
  const uint32_t marker_slot = uint32_t(std::max<size_t>(1, temperatures_.size()));
  GibbsTiledPush push{uint32_t(rows_), uint32_t(cols_), 0, 0,
                      options_.seed,   options_.stream, 0, marker_slot,
                      options_.alpha,  {0, 0, 0}};
  GibbsStopArgsPush args{0, stop_threshold_, 1, 0, {groups.x, 0, 0, 0}, {groups.y, 0, 0, 0}};
  for (int d = 0; d < dispatches; ++d) {
    const int first = d * k;
    push.first_sweep = uint32_t(first);
    push.sweeps = uint32_t(std::min(k, sweeps - first));
    push.marker = uint32_t(d + 1);
    Buffer<uint32_t>& in = (d & 1) ? scratch_ : labels;
    Buffer<uint32_t>& out = (d & 1) ? labels : scratch_;
    const size_t group = size_t(options_.schedule.stop_group_start(first));
    if (stop_threshold_ > 0 && group > 0) {  // the first stop group runs directly
      if (group == size_t(first)) {
        args.sweep = uint32_t(first);
        list.dispatch(*stop_args_kernel_, {&counts_, &stop_args_}, args, {1});
      }
      list.dispatch_indirect(kernel_, {&ef, &in, &out, &counts_, inv_t_.get()}, push, stop_args_,
                             group * 4 * 12);
    } else {
      list.dispatch_groups(kernel_, {&ef, &in, &out, &counts_, inv_t_.get()}, push, groups);
    }
  }
  if (stop_threshold_ > 0) {
    const GibbsTiledFinalPush fin{uint32_t(size_t(rows_) * size_t(cols_)), marker_slot, {0, 0}};
    list.dispatch(*tiled_final_, {&counts_, &scratch_, &labels}, fin, {fin.cells});
  } else if (dispatches & 1) {
    list.copy(scratch_, labels);
  }
}

SweepStats GibbsPass::stats() const {
  SweepStats st;
  st.sweeps = int(temperatures_.size());
  if (stop_threshold_ == 0) return st;
  auto counts = counts_.download();
  for (size_t s = 0; s < temperatures_.size(); ++s) {
    st.changes.push_back(counts[s]);
    if (counts[s] < stop_threshold_ && options_.schedule.stop_tested_after(int(s))) {
      st.sweeps = int(s) + 1;
      break;
    }
  }
  return st;
}

SweepStats gibbs_vulkan(Context& ctx, const EnergyField& field, std::span<uint8_t> labels,
                        const MrfOptions& options, Profiler* profiler, GibbsKernel kernel,
                        GibbsTiling tiling) {
  if (labels.size() != field.cells())
    throw std::invalid_argument("gibbs: label count differs from the grid");
  Buffer<float> ef(ctx, field.ef);
  std::vector<uint32_t> wide(labels.begin(), labels.end());
  Buffer<uint32_t> lab(ctx, wide);
  GibbsPass pass(ctx, field.rows, field.cols, options, kernel, tiling);
  CommandList list(ctx);
  list.begin();
  list.begin_region("gibbs");
  pass.record(list, ef, lab);
  list.end_region();
  list.end();
  list.run(profiler);
  lab.download(std::span<uint32_t>(wide));
  for (size_t i = 0; i < wide.size(); ++i) {
    if (wide[i] > 3)
      throw std::runtime_error("gibbs: the shader wrote label " + std::to_string(wide[i]));
    labels[i] = uint8_t(wide[i]);
  }
  return pass.stats();
}

GibbsPosteriorPass::GibbsPosteriorPass(Context& ctx, int rows, int cols, const MrfOptions& options,
                                       int sweeps, float temperature)
    : rows_(rows),
      cols_(cols),
      sweeps_(sweeps),
      options_(posterior_options(options)),
      first_sweep_(uint32_t(options.schedule.temperatures().size())),
      inv_t_(posterior_inv_t(options, temperature)),
      chain_(ctx, std::max<size_t>(1, size_t(rows) * size_t(cols))),
      counts_(ctx, std::max<size_t>(1, size_t(rows) * size_t(cols) * 3)),
      kernel_(ctx, "gibbs_posterior", std::array<uint32_t, 3>{8, 8, 1}) {
  check_posterior_sweeps(sweeps);
  if (rows <= 0 || cols <= 0) throw std::invalid_argument("gibbs: empty grid");
}

void GibbsPosteriorPass::record(CommandList& list, const Buffer<float>& ef,
                                const Buffer<uint32_t>& labels) {
  const size_t cells = size_t(rows_) * size_t(cols_);
  if (ef.size() < cells * 4 || labels.size() < cells)
    throw std::invalid_argument("gibbs: buffers smaller than the grid");
  list.copy(labels, chain_);
  list.concurrent();
  list.fill(counts_, 0);
  GibbsPosteriorPush push{uint32_t(rows_),
                          uint32_t(cols_),
                          0,
                          0,
                          options_.seed,
                          options_.stream,
                          options_.eight() ? 1u : 0u,
                          options_.alpha,
                          inv_t_};
  // One invocation per cell of the colour: x = px + 2 xx, y from the colour's rows.
  const uint32_t half_cols = (uint32_t(cols_) + 1) / 2;
  for (int k = 0; k < sweeps_; ++k) {
    push.sweep = first_sweep_ + uint32_t(k);
    for (int c = 0; c < options_.colours(); ++c) {
      push.colour = uint32_t(c);
      const uint32_t colour_rows =
          options_.eight() ? (uint32_t(rows_) - uint32_t(c >> 1) + 1) / 2 : uint32_t(rows_);
      list.dispatch(kernel_, {&ef, &chain_, &counts_}, push, {half_cols, colour_rows});
    }
  }
}

std::vector<uint32_t> posterior_counts_vulkan(Context& ctx, const EnergyField& field,
                                              std::span<const uint8_t> labels,
                                              const MrfOptions& options, int sweeps,
                                              float temperature) {
  if (labels.size() != field.cells())
    throw std::invalid_argument("gibbs: label count differs from the grid");
  Buffer<float> ef(ctx, field.ef);
  std::vector<uint32_t> wide(labels.begin(), labels.end());
  Buffer<uint32_t> lab(ctx, wide);
  GibbsPosteriorPass pass(ctx, field.rows, field.cols, options, sweeps, temperature);
  CommandList list(ctx);
  list.begin();
  pass.record(list, ef, lab);
  list.end();
  list.run();
  return pass.counts().download();
}

}  // namespace vkt::mrf
