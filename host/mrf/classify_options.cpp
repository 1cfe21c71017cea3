// SPDX-License-Identifier: Apache-2.0
#include "host/mrf/classify_options.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "host/grid/model_names.h"

namespace vkt::mrf {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

using V = ClassifyValues;

// The table: one row per option. Ranges are those GridSpec::validate and Schedule::check
// accept, so that a value the table allows never fails deeper down (tested).
std::vector<ClassifyOption> make_table() {
  std::vector<ClassifyOption> t;
  auto add = [&t](ClassifyOption o) { t.push_back(std::move(o)); };
  add({"model",
       &V::model,
       grid::default_model_name(),
       0,
       0,
       false,
       {},
       "\"real\" (built in, learned from real labelled HDL-64E scans), \"sim\" (built in, learned "
       "from simulated scans) or a class model JSON"});
  add({"grid_size", &V::grid_size, "100", 10, 200, false, {}, "grid side in metres"});
  add({"cell", &V::cell, "0.5", 0.1, 200, false, {}, "cell side in metres"});
  add({"alpha", &V::alpha, "0.8", 0, kInf, false, {}, "weight of the feature energy (000 Eq. 1)"});
  add({"sweeps", &V::sweeps, "100", 0, 100000, false, {}, "maximum number of sweeps"});
  add({"t0", &V::t0, "3", 0, kInf, true, {}, "start temperature", true});
  add({"rate", &V::rate, "0.96", 0, 1, true, {}, "geometric cooling rate per sweep", true});
  add({"tmin", &V::tmin, "0.05", 0, kInf, false, {}, "end temperature (0: run all sweeps)", true});
  add({"stop_fraction",
       &V::stop_fraction,
       "0",
       0,
       1,
       false,
       {},
       "stop once fewer than this fraction of cells change in a sweep (0: off)",
       true});
  add({"neighbourhood", &V::neighbourhood, "8", 0, 0, false, {"8", "4"}, "8 or 4 neighbours"});
  add({"schedule",
       &V::schedule,
       "chromatic",
       0,
       0,
       false,
       {"chromatic", "synchronous"},
       "chromatic (colours in turn) or synchronous (one snapshot per sweep)"});
  add({"sweep_kernel",
       &V::sweep_kernel,
       "chromatic",
       0,
       0,
       false,
       {"chromatic", "tiled", "auto"},
       "Vulkan sweeps: chromatic (one dispatch per colour, default), tiled (several sweeps per "
       "dispatch over tiles with halos, for launch-bound GPUs; same labels) or auto (tiled on GPU "
       "paths, chromatic on CPU devices)"});
  add({"stop_every",
       &V::stop_every,
       "1",
       1,
       100000,
       false,
       {},
       "test the early stop after every M-th sweep only (tiled runs up to M sweeps a dispatch; "
       "the CPU reference follows the same rule)"});
  add({"seed", &V::seed, "1", 0, 4294967295.0, false, {}, "random seed (Philox key)"});
  add({"cpu_threads",
       &V::cpu_threads,
       "0",
       0,
       16,
       false,
       {},
       "the CPU path's threads (0: one a hardware thread; 1: the calling thread alone); the "
       "labels do not depend on it"});
  // The per-point labels (point_labels.h), used where point labels are asked for.
  add({"point_window",
       &V::point_window,
       "1",
       0,
       24,
       false,
       {},
       "point labels: half-width r in cells of the ground-level window ((2r+1)^2 cells)"});
  add({"point_ground_band",
       &V::point_ground_band,
       "0.25",
       0,
       1000,
       false,
       {},
       "point labels: a point of a road/rough cell is ground up to this above the local ground "
       "(m)"});
  add({"point_foot_band",
       &V::point_foot_band,
       "0.1",
       0,
       1000,
       false,
       {},
       "point labels: a point of an obstacle/unknown cell is ground up to this above its ground "
       "level (m)"});
  add({"point_overhead",
       &V::point_overhead,
       "2",
       0,
       1000,
       false,
       {},
       "point labels: overhead above this height over the local ground (m; tested before the "
       "bands)"});
  add({"point_surface_window",
       &V::point_surface_window,
       "2",
       0,
       kMaxSurfaceWindowCells,
       false,
       {},
       "point labels: half-width R in cells of the window whose road/rough cells' mean lowest "
       "return is the ground surface of an obstacle/unknown cell"});
  add({"point_foot_tolerance",
       &V::point_foot_tolerance,
       "0.2",
       0,
       1000,
       false,
       {},
       "point labels: an obstacle/unknown cell whose lowest return is at most this above the "
       "surface measures its foot band from that return (m)"});
  return t;
}

// Shortest text of a number, whole numbers in full: "10", "0.1", "100000", "4294967295".
std::string number_text(double x) {
  char buf[32];
  auto r = std::abs(x) < 1e15 && std::nearbyint(x) == x
               ? std::to_chars(buf, buf + sizeof buf, static_cast<long long>(x))
               : std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

bool parse_number(std::string_view s, double& x) {
  auto r = std::from_chars(s.data(), s.data() + s.size(), x);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Why the value in v breaks its option's range or choices ("" when it does not).
std::string error_of(const V& v, const ClassifyOption& o) {
  return std::visit(
      [&](auto m) {
        if constexpr (std::is_same_v<decltype(m), std::string V::*>)
          return o.error(std::string_view(v.*m));
        else
          return o.error(double(v.*m));
      },
      o.field);
}

// Stores a number (checked against the option) in its field, as a C++ cast would.
void store(V& v, const ClassifyOption& o, double x) {
  std::visit(
      [&](auto m) {
        using T = std::remove_reference_t<decltype(v.*m)>;
        if constexpr (!std::is_same_v<T, std::string>) v.*m = T(x);
      },
      o.field);
}

// Stores a text (checked against the option) in its field: floating point parsed in its own
// type (rounded once), integers through the double that error() accepted ("1e3" is 1000).
void store(V& v, const ClassifyOption& o, std::string_view text) {
  std::visit(
      [&](auto m) {
        using T = std::remove_reference_t<decltype(v.*m)>;
        if constexpr (std::is_same_v<T, std::string>) {
          v.*m = std::string(text);
        } else if constexpr (std::is_floating_point_v<T>) {
          std::from_chars(text.data(), text.data() + text.size(), v.*m);
        } else {
          double x = 0;
          parse_number(text, x);
          v.*m = T(x);
        }
      },
      o.field);
}

// The options the values stand for, unchecked.
ClassifierOptions apply(const V& v) {
  ClassifierOptions o;
  o.grid.size_m = v.grid_size;
  o.grid.cell_m = v.cell;
  o.mrf.alpha = v.alpha;
  o.mrf.neighbourhood = v.neighbourhood == 4 ? Neighbourhood::Four : Neighbourhood::Eight;
  o.mrf.update = v.schedule == "synchronous" ? Update::Synchronous : Update::Chromatic;
  o.mrf.schedule.t0 = v.t0;
  o.mrf.schedule.rate = v.rate;
  o.mrf.schedule.tmin = v.tmin;
  o.mrf.schedule.max_sweeps = v.sweeps;
  o.mrf.schedule.stop_fraction = v.stop_fraction;
  o.mrf.schedule.stop_every = v.stop_every;
  o.mrf.seed = v.seed;
  o.cpu_threads = v.cpu_threads;
  o.point_label = {v.point_window,   v.point_ground_band,    v.point_foot_band,
                   v.point_overhead, v.point_surface_window, v.point_foot_tolerance};
  o.gibbs_kernel = v.sweep_kernel == "tiled"  ? GibbsKernel::Tiled
                   : v.sweep_kernel == "auto" ? GibbsKernel::Auto
                                              : GibbsKernel::Fast;
  return o;
}

[[noreturn]] void bad(const std::string& name, const std::string& why) {
  throw std::invalid_argument(name + ": " + why);
}

}  // namespace

std::string ClassifyOption::flag() const {
  std::string f = "--" + name;
  std::replace(f.begin(), f.end(), '_', '-');
  return f;
}

bool ClassifyOption::is_integer() const {
  return std::holds_alternative<int ClassifyValues::*>(field) ||
         std::holds_alternative<uint32_t ClassifyValues::*>(field);
}

std::string ClassifyOption::allowed() const {
  if (!choices.empty()) {
    std::string s = "one of: ";
    for (size_t k = 0; k < choices.size(); ++k) s += (k ? ", " : "") + choices[k];
    return s;
  }
  if (is_text()) return "";
  const std::string lo = number_text(min);
  if (max == kInf) return (min_exclusive ? "> " : ">= ") + lo;
  return "in " + std::string(min_exclusive ? "(" : "[") + lo + ", " + number_text(max) + "]";
}

std::string ClassifyOption::error(double x) const {
  if (is_text()) return "must be text, got a number";
  const std::string got = ", got " + number_text(x);
  if (is_integer() && std::nearbyint(x) != x) return "must be an integer" + got;
  if (!choices.empty()) {
    for (const auto& c : choices)
      if (c == number_text(x)) return "";
    return "must be " + allowed() + got;
  }
  const bool above = min_exclusive ? x > min : x >= min;
  if (!std::isfinite(x) || !above || x > max) return "must be " + allowed() + got;
  return "";
}

std::string ClassifyOption::error(std::string_view text) const {
  if (is_text()) {
    if (choices.empty() || std::find(choices.begin(), choices.end(), text) != choices.end())
      return "";
    return "must be " + allowed() + ", got '" + std::string(text) + "'";
  }
  double x = 0;
  if (!parse_number(text, x))
    return std::string(is_integer() ? "must be an integer" : "must be a number") + ", got '" +
           std::string(text) + "'";
  return error(x);
}

ClassifyValues::ClassifyValues() {
  for (const auto& o : classify_options()) store(*this, o, o.default_text);
}

const std::vector<ClassifyOption>& classify_options() {
  static const std::vector<ClassifyOption> table = make_table();
  return table;
}

const ClassifyOption* find_classify_option(std::string_view name) {
  for (const auto& o : classify_options())
    if (o.name == name) return &o;
  return nullptr;
}

void set_option(ClassifyValues& v, const ClassifyOption& o, std::string_view text) {
  if (std::string why = o.error(text); !why.empty()) bad(o.name, why);
  store(v, o, text);
  if (o.schedule) v.model_schedule = false;
}

void set_option(ClassifyValues& v, const ClassifyOption& o, double number) {
  if (std::string why = o.error(number); !why.empty()) bad(o.name, why);
  store(v, o, number);
  if (o.schedule) v.model_schedule = false;
}

void check(const ClassifyValues& v) {
  for (const auto& o : classify_options())
    if (std::string why = error_of(v, o); !why.empty()) bad(o.name, why);
  const ClassifierOptions o = apply(v);
  try {
    o.grid.validate();
  } catch (const std::invalid_argument& e) {
    bad("cell", e.what());  // within the ranges only "cell size larger than the grid" is left
  }
  o.mrf.schedule.check();  // the ranges are its own: a backstop ("schedule: ...")
}

ClassifierOptions classifier_options(const ClassifyValues& v, const grid::ClassModel& model) {
  check(v);
  ClassifierOptions o = apply(v);
  if (v.model_schedule) use_model_sweeps(o, model);
  return o;
}

}  // namespace vkt::mrf
