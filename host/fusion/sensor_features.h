// SPDX-License-Identifier: Apache-2.0
// The single-sensor feature stage of seed 001 (Sec. 2) on a simulated or logged drive, with
// every feature pass on the GPU (host/spectral's PSD, host/texture's GLCM) or on the CPU
// reference when no Vulkan context is given.
//
// Synchronisation: the vehicle's displacement x(t) comes from the GPS speed (low-pass
// filtered, nearest-neighbour interpolated to the accelerometer's clock, |v| integrated:
// 001 Sec. 2.1.2); a sample taken at time t by a sensor whose footprint is `footprint_m`
// ahead of the reference point covers road position x(t) + footprint_m and belongs to road
// patch floor((x(t) + footprint_m) / 4 m). Patches j = 0 .. floor(x_end / 4) - 1.
//
//   accelerometer: the road profile y(t) from the quarter car's inverse, resampled uniformly
//                  in x over each patch (profile_samples points, linear interpolation), one
//                  PSD per patch on 0:150:0.5 cycles/m (300 features). One row per patch.
//   camera:        each frame quantised to glcm_levels grey levels, symmetric GLCMs at
//                  distance 1 and 0, 45, 90, 135 degrees, the twenty features of 001 per
//                  angle (80 features). One row per frame; frames vote per patch.
//   lrf_down/fwd:  each scan to a lateral profile (001 Eq. 2-3: z = H - r cos(theta),
//                  l = r sin(theta); the forward scanner's ranges through its tilt alpha:
//                  z = H - r cos(phi) sin(alpha), l = r sin(phi)), points with |l| <= roi/2,
//                  linearly resampled onto lateral_samples points across the ROI, one PSD per
//                  scan on 0:35:0.1 cycles/m (350 features). Aggregation per 4 m patch: the
//                  mean of the PSDs of the patch's scans (a Welch-style average: the scan
//                  count varies with speed, 35-145 per patch in 001, so a mean keeps the
//                  feature's scale independent of speed). One row per patch.
// Ground truth per patch: the terrain under the reference point when x(t) crosses the
// patch's middle (truth_terrain.npy).
// Which sensors there are, and the function of each that computes them: sensors.h.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "host/fusion/drive_log.h"
#include "host/fusion/sensors.h"
#include "host/spectral/spectrum.h"
#include "host/texture/glcm.h"
#include "runtime/vkt.h"

namespace vkt::fusion {

struct FeatureConfig {
  spectral::BinGrid accel_grid{0, 150, 0.5};
  // The quarter-car inverse divides by H(f), which falls above the wheel hop (~10 Hz): above a
  // few tens of Hz the "road" it returns is amplified sensor, engine and wind noise, whose
  // spatial spectrum depends on speed only. The inverse is band-limited to accel_f_hi_hz
  // (zero-phase Butterworth low-pass, 4th order run forward and backward); 0 = none.
  double accel_f_hi_hz = 50;
  // The patch PSD's bins whose lower edge is at or above accel_n_hi cycles/m set to 0 (the dB
  // floor) before the dB scale: the 50 Hz limit in time is f_hi / v in space (2.6 cycles/m at
  // 70 km/h, 9 at 20 km/h), so above ~2.5 cycles/m the bins hold the filter's roll-off, whose
  // place encodes the speed, not the road. 0 = none.
  double accel_n_hi = 0;
  // The accelerometer's and scanners' patch PSDs in dB (10 log10, floor -140 dB) before the
  // [0, 1] normalisation: the PSDs span decades between asphalt and gravel; on the linear scale
  // the SVMs gave asphalt and concrete mostly one label, which one depending on the training
  // patches (in dB the fused mean on seeds 11-13 rose from 83.9 % to 90.2 %: the history of
  // perf/results/fusion_accuracy.md in git). false: linear PSDs.
  bool psd_db = true;
  size_t profile_samples = 1024;  // per 4 m patch (3.9 mm spacing, Nyquist 128 cycles/m)
  spectral::BinGrid lrf_grid{0, 35, 0.1};
  size_t lateral_samples = 64;  // across the ROI
  int glcm_levels = 16;
};

struct DriveFeatures {
  size_t patches = 0;
  std::vector<int32_t> truth;  // per patch, -1 unknown
  SensorFeatures sensor[kSensorCount];
  double feature_ms[kSensorCount] = {};  // wall time of each sensor's feature stage
};

// Displacement x(t) at the accelerometer's time stamps (the odometry every sensor shares).
std::vector<double> odometry(const DriveLog& log);

// Lateral profiles of `scans` (rows of `beams` ranges) in the ROI, resampled: rows x samples.
// Rows with fewer than 8 points in the ROI are dropped; `kept` receives the kept scan indices.
std::vector<float> lateral_profiles(const std::vector<float>& ranges, const LrfGeometry& g,
                                    size_t samples, std::vector<size_t>& kept);

// The camera's GLCM options (001 Sec. 2.2): distance 1 at 0, 45, 90, 135 degrees, symmetric,
// one matrix per angle.
texture::GlcmOptions camera_glcm_options();

// In place, every row of grid.count() bins: bins whose lower edge is >= n_hi set to 0 (n_hi <= 0:
// none).
void band_limit_psd(std::vector<float>& psd, const spectral::BinGrid& grid, double n_hi);
// In place: v -> 10 log10(max(v, 1e-14)) (the patch feature rows of a PSD).
void psd_to_db(std::vector<float>& psd);
// Per row of `bins` PSD values: values below 1e-6 of the row's largest are set to 0. They are
// below float32's resolution of the spectrum (the DC bin after the linear detrend is ~1e-39 in
// the double CPU reference and ~1e-18 on the device), and [0,1] normalisation would blow that
// rounding noise up to a feature. Both backends apply it.
void flush_psd_rounding(std::vector<float>& psd, size_t bins);
// Rows of `length` samples at spacing dx -> linear detrend, one-sided density PSD averaged onto
// `grid`, rounding flushed. ctx null: the CPU reference (timed as `region`); else a one-shot
// Vulkan pass. Empty profiles give an empty result.
std::vector<float> binned_psd(Context* ctx, const std::vector<float>& profiles, size_t length,
                              double dx, const spectral::BinGrid& grid, Profiler* profiler,
                              const char* region);

// The patch a sample taken at time t by a sensor whose footprint lies footprint_m ahead of the
// reference point belongs to (-1: none of the drive's patches).
int32_t patch_at(const DriveInput& drive, double t, double footprint_m);

// The mean of the rows of `rows` x `bins` values per patch (row_patch[r] < 0: left out), in patch
// order, one row per patch that has rows; out.dims = bins.
SensorFeatures patch_mean_rows(const std::vector<float>& rows, size_t bins,
                               const std::vector<int32_t>& row_patch, size_t patches);

// The per-patch path's binned_psd of rows of `length` samples at spacing dx: one device plan per
// row count, built on first use (ctx null: binned_psd's CPU reference).
class PsdPlans {
 public:
  PsdPlans(Context* ctx, size_t length, double dx, const spectral::BinGrid& grid);
  ~PsdPlans();
  std::vector<float> run(const std::vector<float>& profiles, size_t rows);

 private:
  Context* ctx_;
  size_t length_;
  double dx_;
  spectral::BinGrid grid_;
  std::map<size_t, std::unique_ptr<spectral::SpectrumPlan>> plans_;
};

// Every sensor's features (kSensors' drive_features), each timed. ctx null: CPU reference for
// every pass.
DriveFeatures extract_features(const DriveLog& log, const FeatureConfig& config, Context* ctx,
                               Profiler* profiler = nullptr);

}  // namespace vkt::fusion
