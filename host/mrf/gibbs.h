// SPDX-License-Identifier: Apache-2.0
// Gibbs sweeps with simulated annealing over the terrain MRF (000 Sec. III-IV): the CPU
// reference (and the Basic, Feature and Multicore algorithms of 000 Table I) and the Vulkan
// pass, side by side. Same seed and schedule give identical labels on the CPU and lavapipe.
//
// Sweep s runs at temperature T_s = t0 * rate^s (computed in double, used as float 1/T_s),
// for s = 0, 1, ... while T_s >= tmin, at most max_sweeps sweeps. With stop_fraction > 0 the
// schedule also ends after the first sweep in which fewer than
// ceil(stop_fraction * rows * cols) cells changed (that sweep counts as run). With stop_every
// = m > 1 the test is made only after sweeps m, 2m, 3m, ... (the tiled GPU pass runs k sweeps
// per dispatch and can test only between dispatches: it needs m to be a multiple of k).
//
// Chromatic update (default): an 8-neighbourhood uses four colours, colour = (x mod 2) +
// 2 (y mod 2), updated one after the other; a 4-neighbourhood two, colour = (x + y) mod 2.
// Within a colour the cells are independent, so the parallel update equals a sequential
// sweep in colour order. Synchronous update (000 Sec. IV-B): every cell from the previous
// sweep's labels.
//
// Random numbers: Philox4x32-10, key = {seed, stream}. Chromatic: the cells of one colour in
// row y are x = px + 2 xx (px = the colour's first column in that row); cell xx uses word
// xx mod 4 of the draw with counter {y * B + xx / 4, sweep, colour, 0}, B = ceil(ceil(cols/2)/4).
// Synchronous: word x mod 4 of counter {y * ceil(cols / 4) + x / 4, sweep, 4, 0}.
// The draw of a cell: heat-bath over road, rough, obstacle (gibbs_math.h).
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "host/mrf/energy.h"
#include "runtime/vkt.h"

namespace vkt::mrf {

enum class Neighbourhood { Eight, Four };
enum class Update { Chromatic, Synchronous };
enum class CpuAlgorithm { Basic, Feature, Multicore };  // 000 Table I

const char* to_string(CpuAlgorithm a);

struct Schedule {
  float t0 = 3.0f;
  float rate = 0.96f;
  float tmin = 0.05f;
  int max_sweeps = 100;
  double stop_fraction = 0.0;  // 0: no early stop
  int stop_every = 1;          // the early stop is tested after every stop_every-th sweep only

  void check() const;  // throws std::invalid_argument with the offending value
  std::vector<float> temperatures() const;
  uint32_t stop_threshold(size_t cells) const;  // 0 when the early stop is off
  // Whether the early stop is tested after sweep s (0-based): (s + 1) mod stop_every == 0.
  bool stop_tested_after(int s) const { return (s + 1) % stop_every == 0; }
  // The first sweep of the stop group of sweep s: s - s mod stop_every. Sweep s runs unless
  // that sweep is > 0 and the sweep before it changed fewer cells than the threshold.
  int stop_group_start(int s) const { return s - s % stop_every; }
};

struct MrfOptions {
  float alpha = 0.8f;  // weight of the feature energy (000: 0.8)
  Neighbourhood neighbourhood = Neighbourhood::Eight;
  Update update = Update::Chromatic;
  Schedule schedule;
  uint32_t seed = 1;
  uint32_t stream = 0;
  bool eight() const { return neighbourhood == Neighbourhood::Eight; }
  int colours() const { return update == Update::Synchronous ? 1 : (eight() ? 4 : 2); }
};

struct SweepStats {
  int sweeps = 0;                 // sweeps run
  std::vector<uint32_t> changes;  // cells changed per sweep run (GPU: only with the early stop)
};

// Runs the schedule on `labels` (start: field.initial; cells labelled 3 are never sampled).
// Basic recomputes Ef from `features` and `model` at every visit (both needed); Feature reads
// the precomputed field; Multicore splits each colour's rows over `threads` std::threads
// (0: hardware concurrency). All three give identical labels.
SweepStats gibbs_cpu(const EnergyField& field, std::span<uint8_t> labels, const MrfOptions& options,
                     CpuAlgorithm algorithm = CpuAlgorithm::Feature, int threads = 0,
                     const FeatureGrid* features = nullptr, const EnergyModel* model = nullptr);
// Feature's sweeps with each colour's rows split over the parts of a pool the caller keeps
// (TerrainClassifier's CPU path: no thread started per scan); identical labels.
SweepStats gibbs_cpu(const EnergyField& field, std::span<uint8_t> labels, const MrfOptions& options,
                     WorkerPool& pool);

// Push constants of shaders/gibbs_{chromatic,naive,synchronous}.comp. stop_sweep: the first
// sweep of this sweep's stop group (Schedule::stop_group_start); the sweep is skipped when
// stop_sweep > 0 and counts[stop_sweep - 1] < stop_threshold.
struct GibbsPush {
  uint32_t rows, cols, colour, sweep;
  uint32_t seed, stream, eight, stop_threshold;
  float alpha, inv_t;
  uint32_t stop_sweep;
};
static_assert(sizeof(GibbsPush) == 44);

// Push constants of shaders/gibbs_tiled.comp: sweeps first_sweep .. first_sweep + sweeps - 1
// in one dispatch; `marker` (dispatch index + 1) goes to counts[marker_slot] (workgroup 0).
struct GibbsTiledPush {
  uint32_t rows, cols, first_sweep, sweeps;
  uint32_t seed, stream, marker, marker_slot;
  float alpha;
  uint32_t pad[3];
};
static_assert(sizeof(GibbsTiledPush) == 48);

// Push constants of shaders/gibbs_tiled_final.comp.
struct GibbsTiledFinalPush {
  uint32_t cells, marker_slot, pad[2];
};
static_assert(sizeof(GibbsTiledFinalPush) == 16);

// Push constants of shaders/gibbs_pack.comp and gibbs_unpack.comp.
struct GibbsPackPush {
  uint32_t rows, cols, pitch, pad;
};
static_assert(sizeof(GibbsPackPush) == 16);

// Push constants of shaders/gibbs_stop_args.comp.
struct GibbsStopArgsPush {
  uint32_t sweep, stop_threshold, dispatches, pad;
  uint32_t groups_x[4], groups_y[4];
};
static_assert(sizeof(GibbsStopArgsPush) == 48);

// Fast: gibbs_chromatic, one dispatch per colour per sweep. Naive: one invocation per cell (perf
// baseline). Tiled: gibbs_tiled, several sweeps per dispatch over tiles with halos (below);
// falls back to Fast where the device's shared memory is too small, and runs gibbs_synchronous
// for the synchronous update. Auto: Tiled on devices that take the GPU paths
// (DeviceInfo::paths, VKTERRAIN_PATHS=gpu), Fast on CPU devices.
enum class GibbsKernel { Fast, Naive, Tiled, Auto };
const char* to_string(GibbsKernel k);

// gibbs_tiled: a workgroup owns a tile x tile block of cells, loads it with a halo of
// H = colours * sweeps cells on each side into shared memory (the halo's width rounded up to 8
// columns), runs `sweeps` sweeps on the whole block (a workgroup barrier between colours) and
// writes back its tile only. A wrong value can travel one cell per colour, so after `sweeps`
// sweeps the tile is still exact: labels are identical to the CPU reference. With the early
// stop the sweeps per dispatch are lowered to the largest divisor of Schedule::stop_every
// (1 by default: one dispatch per sweep, colours fused).
struct GibbsTiling {
  int tile = 16;   // multiple of 8
  int sweeps = 2;  // sweeps per dispatch (k)
};
struct TiledShape {
  int tile = 0, sweeps = 0;    // T, k (after the early-stop rule)
  int halo_x = 0, halo_y = 0;  // H rounded up to 8, and H
  int width = 0, height = 0;   // the loaded block
  size_t shared_bytes = 0;
  bool fits = false;  // within maxComputeSharedMemorySize
};
TiledShape tiled_shape(const MrfOptions& options, GibbsTiling tiling, uint32_t shared_limit);

// The Vulkan pass. record() puts the whole schedule into `list` (one dispatch per colour per
// sweep, barriers between them, the change counters cleared first); the labels are updated in
// place. With the early stop, sweeps 1, 2, ... are indirect dispatches whose workgroup counts
// gibbs_stop_args writes from the previous sweep's changes (0 once stopped), so the stopped
// chromatic sweeps cost no shader work (a stopped synchronous sweep copies its input). Buffers and
// pipelines are created by the constructor only.
class GibbsPass {
 public:
  GibbsPass(Context& ctx, int rows, int cols, const MrfOptions& options,
            GibbsKernel kernel = GibbsKernel::Fast, GibbsTiling tiling = {});
  void record(CommandList& list, const Buffer<float>& ef, Buffer<uint32_t>& labels);
  SweepStats stats() const;  // after the list ran
  int planned_sweeps() const { return int(temperatures_.size()); }
  GibbsKernel kernel() const { return which_; }  // the one in use (Auto and fallbacks resolved)
  const TiledShape& tiled() const { return shape_; }

 private:
  struct SweepDispatch {  // one of a sweep's dispatches (one per colour; 1 when synchronous)
    Kernel* kernel;
    Extent elements, groups;  // invocations, and the workgroups covering them
  };
  std::vector<SweepDispatch> sweep_dispatches();
  // Early stop with the chromatic update: sweeps after the stop are indirect dispatches of 0
  // workgroups. (A stopped synchronous sweep must still copy its input to its output.)
  bool skips_stopped_sweeps() const {
    return stop_threshold_ > 0 && options_.update == Update::Chromatic;
  }
  void record_tiled(CommandList& list, const Buffer<float>& ef, Buffer<uint32_t>& labels);

  int rows_, cols_;
  MrfOptions options_;
  GibbsKernel which_;
  TiledShape shape_;  // gibbs_tiled's (fits = false when another kernel runs)
  std::vector<float> temperatures_;
  uint32_t stop_threshold_;
  Buffer<uint32_t> counts_;
  Buffer<uint32_t> scratch_;    // the second label buffer (synchronous, tiled)
  Buffer<uint32_t> packed_;     // the fast chromatic kernel's byte labels (4 per word)
  Buffer<uint32_t> stop_args_;  // with the early stop: x, y, z of each dispatch, 4 per sweep
  std::unique_ptr<Kernel> stop_args_kernel_;
  Kernel kernel_;
  std::vector<std::unique_ptr<Kernel>> colour_kernels_;  // fast 8-neighbourhood: one per colour
  std::unique_ptr<Kernel> pack_, unpack_;
  std::unique_ptr<Buffer<float>> inv_t_;  // gibbs_tiled: 1 / T_s of every sweep
  std::unique_ptr<Kernel> tiled_, tiled_final_;
};

// ---- The posterior counts (optional; nothing runs without them) ----------------------------
// After the schedule, K more chromatic sweeps at the schedule's last planned temperature
// T_final (temperatures().back(); also with the early stop) on a COPY of the final labels,
// counting per cell how often road, rough and obstacle were drawn: counts[3 i + l] over the K
// sweeps (cells labelled 3 are never sampled: their counts stay 0). The labels the schedule
// returned are not changed. The chain always uses the chromatic update of the options'
// neighbourhood (the synchronous update's two-colour oscillation would make the counts say
// nothing about the cell); its sweep numbers for Philox are N .. N + K - 1, N the schedule's
// planned sweeps, so no draw repeats one of the schedule's. K in [1, 10000]. temperature > 0
// runs the chain at that temperature instead of T_final (T = 1: the MRF's own distribution);
// 0: T_final.
std::vector<uint32_t> posterior_counts_cpu(const EnergyField& field,
                                           std::span<const uint8_t> labels,
                                           const MrfOptions& options, int sweeps,
                                           float temperature = 0.0f);

// The fraction of the K sweeps each label was drawn into `out` (rows x cols x 3, float32, the
// size of counts); NaN for the cells labelled 3 (unknown) in `labels`.
void posterior_from_counts(std::span<const uint32_t> counts, std::span<const uint8_t> labels,
                           int sweeps, std::span<float> out);

// Push constants of shaders/gibbs_posterior.comp.
struct GibbsPosteriorPush {
  uint32_t rows, cols, colour, sweep;
  uint32_t seed, stream, eight;
  float alpha, inv_t;
};
static_assert(sizeof(GibbsPosteriorPush) == 36);

// The Vulkan twin of posterior_counts_cpu: record() after GibbsPass::record on the same list
// copies `labels` into its own chain, clears the counts and runs the K sweeps (one dispatch
// of gibbs_posterior per colour per sweep, one invocation per cell of the colour).
class GibbsPosteriorPass {
 public:
  GibbsPosteriorPass(Context& ctx, int rows, int cols, const MrfOptions& options, int sweeps,
                     float temperature = 0.0f);
  void record(CommandList& list, const Buffer<float>& ef, const Buffer<uint32_t>& labels);
  const Buffer<uint32_t>& counts() const { return counts_; }  // 3 per cell, after the list ran
  int sweeps() const { return sweeps_; }

 private:
  int rows_, cols_, sweeps_;
  MrfOptions options_;
  uint32_t first_sweep_;  // N
  float inv_t_;
  Buffer<uint32_t> chain_, counts_;
  Kernel kernel_;
};

// Convenience: uploads field.ef and `labels`, runs the posterior pass once, downloads the
// counts (as posterior_counts_cpu).
std::vector<uint32_t> posterior_counts_vulkan(Context& ctx, const EnergyField& field,
                                              std::span<const uint8_t> labels,
                                              const MrfOptions& options, int sweeps,
                                              float temperature = 0.0f);

// Convenience: uploads field.ef and `labels`, runs the pass once, downloads the labels.
SweepStats gibbs_vulkan(Context& ctx, const EnergyField& field, std::span<uint8_t> labels,
                        const MrfOptions& options, Profiler* profiler = nullptr,
                        GibbsKernel kernel = GibbsKernel::Fast, GibbsTiling tiling = {});

}  // namespace vkt::mrf
