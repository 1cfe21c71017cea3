// SPDX-License-Identifier: Apache-2.0
// The International Roughness Index of a longitudinal road profile (ASTM E1926, after Sayers,
// "On the calculation of IRI from longitudinal road profile", TRR 1501, 1995):
//
//   shaders/iri.comp   one invocation per profile of a batch (the recursion below, in float)
//
//   * the golden quarter car (host/spectral's QuarterCar defaults: k1 = kt = 653, k2 = ks = 63.3,
//     c = cs = 6 per unit sprung mass, mu = 0.15) driven at 80 km/h;
//   * the profile smoothed by Sayers' 250 mm moving average, which for a slope input is the slope
//     over the base: s_i = (y[i + k] - y[i]) / (k dx), k = max(1, round(0.25 m / dx)),
//     i = 0 .. n - 1 - k (n - k slope samples);
//   * the state x = (zs, zs', zu, zu') of the slope-driven car (its "heights" are slopes) starts
//     at (s0, 0, s0, 0), s0 = (y[i11] - y[0]) / (i11 dx), i11 = round(11 m / dx): the first 11 m
//     set the initial slope;
//   * x_{i+1} = ST x_i + PR s_i with the exact discretisation of x' = A x + b u over dt = dx / v
//     for an input held constant over the step: [ST PR; 0 1] = expm([A b; 0 0] dt);
//   * IRI = mean over the slope samples of |zs - zu| (m/m), reported in m/km.
// Segments: consecutive runs of round(segment / dx) slope samples from the profile's start, each
// the mean over its own samples of the one continuous simulation; a partial last segment is
// dropped. A profile must cover at least 11 m plus one segment.
// Irregular spacing (steps differing by more than 1 % of the mean): resampled onto a uniform grid
// of the mean step, capped at 0.1 m (finer than ASTM E1926's 0.25 m: wide gaps lose less), by cubic
// Hermite interpolation with three-point second-order slopes (numpy.gradient's rule).
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "host/spectral/quarter_car.h"
#include "runtime/vkt.h"

namespace vkt::spectral {

struct IriOptions {
  QuarterCar car;          // the golden car
  double speed_kmh = 80;   // simulated speed
  double base_m = 0.25;    // moving-average base
  double lead_in_m = 11;   // initial slope length
  double segment_m = 100;  // segment length
};

// A profile on a uniform grid: y[j] at x0 + j dx.
struct UniformProfile {
  std::vector<double> y;
  double x0 = 0, dx = 0;
  bool resampled = false;
  std::string method;  // how the grid was obtained ("uniform input" or the resampling used)
};

// (x, y) samples -> uniform profile. Throws std::invalid_argument naming the fault: fewer than 3
// samples, a non-finite value (with its row), x not strictly increasing (with its row).
UniformProfile make_uniform_profile(std::span<const double> x, std::span<const double> y);

// Reads x and elevation (metres): .txt / .csv (two numbers a line, separated by spaces, tabs,
// commas or semicolons; a first line that is not numeric is a header; '#' starts a comment) or
// .npy (N x 2, float32 or float64). Throws std::runtime_error "<path>: <fault>".
void read_profile(const std::string& path, std::vector<double>& x, std::vector<double>& y);

// The discretised car: x_{i+1} = st x_i + pr u_i (row-major st).
struct IriFilter {
  double st[16], pr[4];
};
IriFilter iri_filter(const QuarterCar& car, double speed_kmh, double dx);

struct IriSegment {
  double start_m, end_m, iri_m_per_km;
};
struct IriResult {
  double iri_m_per_km = 0;
  std::vector<IriSegment> segments;
  uint32_t base_samples = 0, lead_in_samples = 0;  // k and i11
};

// Throws std::invalid_argument when the profile is shorter than lead-in + one segment.
IriResult iri_cpu(const UniformProfile& profile, const IriOptions& options = {});

// The slope samples' layout shared by the batch passes.
struct IriLayout {
  uint32_t length = 0, base = 0, lead_in = 0, segment_steps = 0, segments = 0;
  uint32_t outputs() const { return 1 + segments; }  // whole profile, then each segment
};
IriLayout iri_layout(size_t length, double dx, const IriOptions& options);  // throws if too short

// Batches: N profiles x length heights (float, metres, relative to a datum near the profiles so
// that float keeps sub-micrometre steps), spacing dx. Output N x layout.outputs() in m/km. The CPU
// reference works in double; the shader in float.
std::vector<float> iri_batch_cpu(std::span<const float> profiles, size_t length, double dx,
                                 const IriOptions& options = {});

// Push constants of shaders/iri.comp.
struct IriPush {
  float st[16], pr[4];
  float inv_base_m, inv_lead_in_m;
  uint32_t rows, samples, base, lead_in, segment_steps, segments;
};
static_assert(sizeof(IriPush) == 112);

std::vector<float> iri_batch_vulkan(Context& ctx, std::span<const float> profiles, size_t length,
                                    double dx, const IriOptions& options = {},
                                    Profiler* profiler = nullptr);

}  // namespace vkt::spectral
