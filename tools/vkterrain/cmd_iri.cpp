// SPDX-License-Identifier: Apache-2.0
// vkterrain features iri: the International Roughness Index of road profiles (host/spectral/iri.h).
//   features iri --profile FILE(.txt|.csv|.npy) [--segment 100] [--json]   one profile, CPU
//   reference features iri --batch P.npy --dx DX --out I.npy [--segment 100]        N x L profiles,
//   Vulkan
#include <cstdio>
#include <cstring>

#include "host/io/npy.h"
#include "host/spectral/iri.h"
#include "tools/vkterrain/commands.h"

namespace vkt::cli {
namespace {

using namespace vkt::spectral;

struct IriArgs {
  std::string profile, batch, out;
  double segment = 100, dx = 0;
  CommonOptions common;
};

void print_profile_result(const IriResult& r, const UniformProfile& p) {
  std::printf("IRI %.4f m/km over %.2f m (%zu samples at %g m; %s)\n", r.iri_m_per_km,
              double(p.y.size() - 1) * p.dx, p.y.size(), p.dx, p.method.c_str());
  for (const IriSegment& s : r.segments)
    std::printf("  %10.2f - %10.2f m  %.4f m/km\n", s.start_m, s.end_m, s.iri_m_per_km);
}

void run_profile(const IriArgs& a) {
  Session session(a.common, false);
  std::vector<double> x, y;
  read_profile(a.profile, x, y);
  IriOptions o;
  o.segment_m = a.segment;
  UniformProfile p;
  IriResult r;
  try {
    Profiler::CpuScope scope(session.profiler(), "iri (cpu)");
    p = make_uniform_profile(x, y);
    r = iri_cpu(p, o);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(a.profile + ": " + e.what());
  }
  if (!a.common.json) print_profile_result(r, p);
  nlohmann::json segments = nlohmann::json::array();
  for (const IriSegment& s : r.segments)
    segments.push_back(
        {{"start_m", s.start_m}, {"end_m", s.end_m}, {"iri_m_per_km", s.iri_m_per_km}});
  session.finish({{"profile", a.profile},
                  {"iri_m_per_km", r.iri_m_per_km},
                  {"segments", segments},
                  {"segment_m", a.segment},
                  {"samples", p.y.size()},
                  {"dx", p.dx},
                  {"resampled", p.resampled},
                  {"method", p.method},
                  {"base_samples", r.base_samples},
                  {"lead_in_samples", r.lead_in_samples},
                  {"car", {{"k1", o.car.kt}, {"k2", o.car.ks}, {"c", o.car.cs}, {"mu", o.car.mu}}},
                  {"speed_kmh", o.speed_kmh}});
}

void run_batch(const IriArgs& a) {
  if (a.out.empty()) throw std::runtime_error("--batch needs --out");
  if (!(a.dx > 0)) throw std::runtime_error("--batch needs --dx (a positive spacing in metres)");
  Session session(a.common);
  io::NpyArray arr = io::read_npy(a.batch);
  if (arr.shape.size() != 2 || arr.dtype != "f4")
    throw std::runtime_error(a.batch + ": expected an N x L float32 array of heights");
  const size_t rows = arr.shape[0], length = arr.shape[1];
  std::vector<float> profiles(arr.count());
  std::memcpy(profiles.data(), arr.bytes.data(), profiles.size() * 4);
  for (size_t i = 0; i < profiles.size(); ++i)
    if (!std::isfinite(profiles[i]))
      throw std::runtime_error(a.batch + ": row " + std::to_string(i / length + 1) +
                               " is not finite (NaN or inf)");
  IriOptions o;
  o.segment_m = a.segment;
  std::vector<float> out;
  IriLayout layout;
  try {
    layout = iri_layout(length, a.dx, o);
    if (session.context()) {
      out = iri_batch_vulkan(*session.context(), profiles, length, a.dx, o, session.profiler());
    } else {
      Profiler::CpuScope scope(session.profiler(), "iri (cpu)");
      out = iri_batch_cpu(profiles, length, a.dx, o);
    }
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(a.batch + ": " + e.what());
  }
  io::write_npy<float>(a.out, out, {rows, layout.outputs()});
  if (!a.common.json)
    std::printf(
        "IRI of %zu profiles x %zu samples -> %s (column 0 whole profile, then %u segments)\n",
        rows, length, a.out.c_str(), layout.segments);
  session.finish({{"batch", a.batch},
                  {"output", a.out},
                  {"rows", rows},
                  {"length", length},
                  {"segments", layout.segments}});
}

}  // namespace

void register_iri_commands(CommandGroups& groups) {
  static IriArgs a;
  CLI::App* c = groups.features->add_subcommand(
      "iri",
      "International Roughness Index (ASTM E1926: golden quarter car at 80 km/h, 250 mm moving "
      "average, first 11 m set the initial slope), whole profile and per segment");
  // --profile names the road profile here (the interface), so the shared per-pass table
  // flag is --timing for this command.
  add_common_options(c, a.common);
  c->remove_option(c->get_option("--profile"));
  c->add_flag("--timing", a.common.profile, "per-pass timing table on stderr");
  auto* single = c->add_option("--profile", a.profile,
                               "x and elevation in metres: .txt/.csv two columns, or .npy N x 2");
  auto* batch = c->add_option("--batch", a.batch, "N x L float32 .npy heights (one profile a row)");
  single->excludes(batch);
  c->add_option("--segment", a.segment, "segment length in metres (e.g. 20 or 100)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c->add_option("--dx", a.dx, "--batch: sample spacing in metres");
  c->add_option("--out", a.out, "--batch: output .npy, N x (1 + segments) float32 m/km");
  c->callback([] {
    if (a.profile.empty() == a.batch.empty())
      throw CLI::ValidationError("features iri", "give --profile FILE or --batch P.npy");
    if (a.profile.empty()) {
      run_batch(a);
    } else {
      run_profile(a);
    }
  });
}

}  // namespace vkt::cli
