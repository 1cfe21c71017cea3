// SPDX-License-Identifier: Apache-2.0
// Spectral commands (host/spectral/README.md):
//   vkterrain features psd           N x L profiles -> N x (L/2+1) PSD or |Y|, or N x bands
//   vkterrain features road-profile  accelerometer + speed -> 4 m road-profile segments
//   vkterrain features lateral       laser scans (ranges at beam angles) -> lateral profiles
//   vkterrain simulate road          ISO 8608 road (class A-H or a surface preset), seeded
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <numbers>
#include <sstream>

#include "host/io/npy.h"
#include "host/spectral/iso8608.h"
#include "host/spectral/lateral.h"
#include "host/spectral/road_profile.h"
#include "host/spectral/spectrum.h"
#include "tools/vkterrain/commands.h"

namespace vkt::cli {
namespace {

using namespace vkt::spectral;

// An f4 or f8 array of 1 or 2 dimensions as doubles; rows x cols (a 1-D array is one row).
struct Matrix {
  std::vector<double> values;
  size_t rows = 0, cols = 0;
};

Matrix read_matrix(const std::string& path, const std::string& what, bool allow_2d = true) {
  io::NpyArray a = io::read_npy(path);
  Matrix m;
  if (a.dtype != "f4" && a.dtype != "f8") {
    throw std::runtime_error(path + ": " + what + " must be float32 or float64, not " + a.dtype);
  }
  if (a.shape.size() == 1) {
    m.rows = 1, m.cols = a.shape[0];
  } else if (a.shape.size() == 2 && allow_2d) {
    m.rows = a.shape[0], m.cols = a.shape[1];
  } else {
    throw std::runtime_error(path + ": " + what + " must be " + (allow_2d ? "1-D or 2-D" : "1-D") +
                             ", not " + std::to_string(a.shape.size()) + "-D");
  }
  if (m.rows * m.cols == 0) throw std::runtime_error(path + ": " + what + " is empty");
  m.values.resize(a.count());
  for (size_t i = 0; i < m.values.size(); ++i) {
    if (a.dtype == "f4") {
      float f;
      std::memcpy(&f, a.bytes.data() + 4 * i, 4);
      m.values[i] = f;
    } else {
      std::memcpy(&m.values[i], a.bytes.data() + 8 * i, 8);
    }
  }
  return m;
}

void require_finite(const Matrix& m, const std::string& path, bool allow_nan = false) {
  for (size_t i = 0; i < m.values.size(); ++i) {
    if (std::isfinite(m.values[i]) || (allow_nan && std::isnan(m.values[i]))) continue;
    throw std::runtime_error(path + ": value at row " + std::to_string(i / m.cols) + ", column " +
                             std::to_string(i % m.cols) + " is not finite");
  }
}

void require_positive(double v, const std::string& flag) {
  if (!(v > 0) || !std::isfinite(v)) throw std::runtime_error(flag + " must be a positive number");
}

// Library argument errors carry no file name: prefix the file they concern.
template <class F>
auto naming(const std::string& path, F&& f) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

// ---- features psd ------------------------------------------------------------------------

struct PsdArgs {
  CommonOptions common;
  std::string input, out, bins, detrend = "linear", window = "none", scaling = "density";
  double dx = 0;
};

void run_psd(const PsdArgs& a) {
  require_positive(a.dx, "--dx");
  SpectrumOptions o;
  o.dx = a.dx;
  std::optional<BinGrid> grid;
  try {
    o.detrend = parse_detrend(a.detrend);
    o.window = parse_window(a.window);
    o.scaling = parse_scaling(a.scaling);
    if (!a.bins.empty()) grid = BinGrid::parse(a.bins);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  Matrix m = read_matrix(a.input, "profiles");
  require_finite(m, a.input);
  if (m.cols < 2)
    throw std::runtime_error(a.input + ": profiles need at least 2 samples, not " +
                             std::to_string(m.cols));
  std::vector<float> x(m.values.begin(), m.values.end());

  Session session(a.common);
  Context* ctx = session.context();
  if (ctx && !vulkan_length_supported(m.cols)) {
    std::string why = a.input + ": length " + std::to_string(m.cols) +
                      " is not a power of two in [8, 8192], the Vulkan FFT's lengths";
    if (a.common.backend == "vulkan") throw std::runtime_error(why + " (use --backend cpu)");
    warn(why + "; running on the CPU");
    ctx = nullptr;
  }
  size_t columns = grid ? grid->count() : spectrum_bins(m.cols);
  std::vector<float> out(m.rows * columns);
  if (ctx) {
    SpectrumPlan::Config cfg{m.rows, m.cols, o};
    if (grid) cfg.bins = true, cfg.grid = *grid;
    SpectrumPlan plan(*ctx, cfg);
    plan.run(x, out, session.profiler());
  } else {
    Profiler::CpuScope s(session.profiler(), "psd (cpu)");
    auto ref = spectrum_cpu(x, m.cols, o);
    if (grid) ref = bin_spectrum_cpu(ref, m.cols, o.dx, *grid);
    std::copy(ref.begin(), ref.end(), out.begin());
  }
  io::write_npy<float>(a.out, out, {m.rows, columns});
  double df = 1.0 / (double(m.cols) * a.dx);
  if (!a.common.json) {
    std::printf("%zu profiles of %zu samples -> %s (%zu x %zu, %s, df %.6g cycles/m)\n", m.rows,
                m.cols, a.out.c_str(), m.rows, columns, a.scaling.c_str(), df);
  }
  nlohmann::json j = {
      {"input", a.input},   {"output", a.out},     {"profiles", m.rows}, {"length", m.cols},
      {"columns", columns}, {"dx", a.dx},          {"df", df},           {"detrend", a.detrend},
      {"window", a.window}, {"scaling", a.scaling}};
  if (grid) j["bins"] = a.bins;
  session.finish(j);
}

// ---- features road-profile ---------------------------------------------------------------

struct RoadArgs {
  CommonOptions common;
  std::string accel, speed, out, car;
  double rate = 0, speed_rate = 10, segment = 4, speed_cutoff = 1, highpass = 0.5;
  size_t samples = 1024;
};

QuarterCar parse_car(const std::string& text) {
  QuarterCar car;
  if (text.empty()) return car;
  std::stringstream ss(text);
  std::string item;
  std::vector<double> v;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw std::runtime_error("--car: '" + item +
                               "' is not a number (expected ks,kt,cs,mu per unit sprung mass)");
    }
  }
  if (v.size() != 4) throw std::runtime_error("--car: expected four numbers ks,kt,cs,mu");
  car = {v[0], v[1], v[2], v[3]};
  try {
    car.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("--car: ") + e.what());
  }
  return car;
}

void run_road_profile(const RoadArgs& a) {
  require_positive(a.rate, "--rate");
  require_positive(a.speed_rate, "--speed-rate");
  require_positive(a.segment, "--segment");
  if (a.samples < 8 || a.samples > (1u << 20))
    throw std::runtime_error("--samples must lie in [8, 1048576]");
  RoadProfileOptions o;
  o.car = parse_car(a.car);
  o.segment_m = a.segment;
  o.samples_per_segment = a.samples;
  o.speed_cutoff_hz = a.speed_cutoff;
  o.highpass_hz = a.highpass;
  Session session(a.common, false);
  Matrix acc = read_matrix(a.accel, "acceleration", false);
  require_finite(acc, a.accel);
  Matrix v = read_matrix(a.speed, "speed", false);
  require_finite(v, a.speed);
  if (v.cols < 2) throw std::runtime_error(a.speed + ": speed needs at least 2 samples");
  if (acc.cols < 2) throw std::runtime_error(a.accel + ": acceleration needs at least 2 samples");
  RoadSegments seg;
  {
    Profiler::CpuScope s(session.profiler(), "road profile (cpu)");
    seg = naming(a.accel, [&] {
      return road_profile_segments(acc.values, a.rate, v.values, a.speed_rate, o);
    });
  }
  io::write_npy<float>(a.out, seg.heights, {seg.count, seg.samples});
  if (!a.common.json) {
    std::printf("%.1f m driven -> %zu segments of %g m x %zu samples (dx %.6g m) -> %s\n",
                seg.distance, seg.count, a.segment, seg.samples, seg.dx, a.out.c_str());
  }
  session.finish({{"output", a.out},
                  {"segments", seg.count},
                  {"samples", seg.samples},
                  {"dx", seg.dx},
                  {"distance_m", seg.distance},
                  {"segment_m", a.segment}});
}

// ---- features lateral --------------------------------------------------------------------

struct LateralArgs {
  CommonOptions common;
  std::string ranges, angles, out;
  double height = 2.2, roi = 1.3, tilt_deg = 0;
  size_t samples = 64;
};

void run_lateral(const LateralArgs& a) {
  ScanGeometry g{a.height, a.roi, a.tilt_deg * std::numbers::pi / 180, a.samples};
  try {
    g.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(e.what());
  }
  Session session(a.common, false);
  Matrix r = read_matrix(a.ranges, "ranges");
  require_finite(r, a.ranges, true);  // NaN: no return
  Matrix th = read_matrix(a.angles, "beam angles", false);
  require_finite(th, a.angles);
  if (th.cols != r.cols) {
    throw std::runtime_error(a.angles + ": " + std::to_string(th.cols) +
                             " beam angles for scans of " + std::to_string(r.cols) + " ranges");
  }
  std::vector<float> z;
  {
    Profiler::CpuScope s(session.profiler(), "lateral profiles (cpu)");
    z = naming(a.ranges, [&] { return lateral_profiles(r.values, r.cols, th.values, g); });
  }
  io::write_npy<float>(a.out, z, {r.rows, g.samples});
  if (!a.common.json) {
    std::printf("%zu scans -> %zu x %zu lateral profiles (dx %.6g m) -> %s\n", r.rows, r.rows,
                g.samples, g.dx(), a.out.c_str());
  }
  session.finish({{"output", a.out}, {"scans", r.rows}, {"samples", g.samples}, {"dx", g.dx()}});
}

// ---- simulate road -----------------------------------------------------------------------

struct SimRoadArgs {
  CommonOptions common;
  std::string surface = "C", out;
  double length = 100, dx = 0.01, n_max = 0;
  uint64_t seed = 1;
};

void run_sim_road(const SimRoadArgs& a) {
  RoadSpec spec;
  try {
    spec = road_preset(a.surface);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("--surface: ") + e.what());
  }
  require_positive(a.dx, "--dx");
  require_positive(a.length, "--length");
  if (a.n_max < 0 || !std::isfinite(a.n_max))
    throw std::runtime_error("--max-frequency must be >= 0");
  spec.n_max = a.n_max;
  Session session(a.common, false);
  std::vector<double> road;
  {
    Profiler::CpuScope s(session.profiler(), "road synthesis (cpu)");
    try {
      road = synthesize_road(spec, a.length, a.dx, a.seed);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(e.what());
    }
  }
  io::write_npy<double>(a.out, road, {road.size()});
  if (!a.common.json) {
    std::printf("road '%s' (Gd(0.1) %.3g m^3), %zu samples at %g m, seed %llu -> %s\n",
                a.surface.c_str(), spec.gd_n0, road.size(), a.dx,
                static_cast<unsigned long long>(a.seed), a.out.c_str());
  }
  session.finish({{"output", a.out},
                  {"surface", a.surface},
                  {"gd_n0", spec.gd_n0},
                  {"samples", road.size()},
                  {"dx", a.dx},
                  {"seed", a.seed}});
}

}  // namespace

void register_spectral_commands(CommandGroups& groups) {
  static PsdArgs psd;
  CLI::App* c = groups.features->add_subcommand(
      "psd",
      "detrend, window, real FFT and one-sided PSD (or |Y|) of N x L profiles, optionally "
      "averaged onto a frequency grid");
  c->add_option("--input", psd.input, "N x L profiles (.npy, float32 or float64; 1-D: one profile)")
      ->required();
  c->add_option("--dx", psd.dx, "sample spacing in metres (fs = 1/dx)")->required();
  c->add_option("--detrend", psd.detrend, "linear (least-squares line), mean or none")
      ->check(CLI::IsMember({"linear", "mean", "constant", "none"}))
      ->capture_default_str();
  c->add_option("--window", psd.window, "hann (periodic) or none")
      ->check(CLI::IsMember({"hann", "none"}))
      ->capture_default_str();
  c->add_option("--scaling", psd.scaling,
                "density (m^2 per cycle/m, as scipy.signal.periodogram) or magnitude (|Y|)")
      ->check(CLI::IsMember({"density", "magnitude"}))
      ->capture_default_str();
  c->add_option("--bins", psd.bins,
                "average onto bands start:stop:step in cycles/m (001: 0:150:0.5, 0:35:0.1)");
  c->add_option("--out", psd.out, "output .npy, float32, N x (L/2+1) or N x bands")->required();
  add_common_options(c, psd.common);
  c->callback([] { run_psd(psd); });

  static RoadArgs road;
  c = groups.features->add_subcommand(
      "road-profile",
      "accelerometer + speed -> road profile y(x) by the inverse quarter car, cut into segments");
  c->add_option("--accel", road.accel, "body acceleration, m/s^2 (.npy, 1-D)")->required();
  c->add_option("--rate", road.rate, "accelerometer rate, Hz")->required();
  c->add_option("--speed", road.speed, "vehicle speed, m/s (.npy, 1-D)")->required();
  c->add_option("--speed-rate", road.speed_rate, "speed rate, Hz")->capture_default_str();
  c->add_option("--segment", road.segment, "segment length, m")->capture_default_str();
  c->add_option("--samples", road.samples, "samples per segment")->capture_default_str();
  c->add_option("--speed-cutoff", road.speed_cutoff, "speed low-pass cut-off, Hz")
      ->capture_default_str();
  c->add_option("--highpass", road.highpass,
                "inverse quarter car: frequencies below this (Hz) are dropped")
      ->capture_default_str();
  c->add_option(
      "--car", road.car,
      "quarter car ks,kt,cs,mu per unit sprung mass (default: golden car 63.3,653,6,0.15)");
  c->add_option("--out", road.out, "output .npy, float32, segments x samples (heights, m)")
      ->required();
  add_common_options(c, road.common, false);
  c->callback([] { run_road_profile(road); });

  static LateralArgs lat;
  c = groups.features->add_subcommand(
      "lateral", "laser scans (ranges at beam angles) -> uniform lateral profiles");
  c->add_option("--ranges", lat.ranges, "scans x beams ranges, m (.npy; <= 0 or NaN: no return)")
      ->required();
  c->add_option("--angles", lat.angles, "beam angles from the downward axis, radians (.npy, 1-D)")
      ->required();
  c->add_option("--height", lat.height, "scanner height above the road H, m")
      ->capture_default_str();
  c->add_option("--roi", lat.roi, "region of interest width, m")->capture_default_str();
  c->add_option("--tilt-deg", lat.tilt_deg, "forward tilt of the scan plane, degrees")
      ->capture_default_str();
  c->add_option("--samples", lat.samples, "samples per profile (dx = roi / samples)")
      ->capture_default_str();
  c->add_option("--out", lat.out, "output .npy, float32, scans x samples (heights, m)")->required();
  add_common_options(c, lat.common, false);
  c->callback([] { run_lateral(lat); });

  static SimRoadArgs sim;
  c = groups.simulate->add_subcommand(
      "road", "ISO 8608 road profile (class A-H or asphalt|concrete|grass|gravel)");
  c->add_option("--surface", sim.surface, "A-H or asphalt, concrete, grass, gravel")
      ->capture_default_str();
  c->add_option("--length", sim.length, "metres")->capture_default_str();
  c->add_option("--dx", sim.dx, "sample spacing, m")->capture_default_str();
  c->add_option("--max-frequency", sim.n_max, "band limit, cycles/m (0: none)")
      ->capture_default_str();
  c->add_option("--seed", sim.seed, "random seed")->capture_default_str();
  c->add_option("--out", sim.out, "output .npy, float64 heights, m")->required();
  add_common_options(c, sim.common, false);
  c->callback([] { run_sim_road(sim); });
}

}  // namespace vkt::cli
