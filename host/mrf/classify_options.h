// SPDX-License-Identifier: Apache-2.0
// Pipeline A's classify options, defined once: name, type, default, range and help of each live
// in classify_options() only. The CLI's `classify` and `bench scans` flags
// (tools/vkterrain/classify_flags.h), the keywords of Python's TerrainClassifier
// (python/src/classifier.cpp) and the Dask runner's flags (python/vkterrain/batch.py, through
// vkterrain.classify_options()) are made from that table; tests/python/test_options.py fails
// when one of them lacks an option another has.
//
//   mrf::ClassifyValues v;                              // every option at its default
//   mrf::set_option(v, *mrf::find_classify_option("alpha"), "1.2");   // checked
//   auto options = mrf::classifier_options(v, model);   // for TerrainClassifier
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "host/grid/class_model.h"
#include "host/mrf/terrain_classifier.h"

namespace vkt::mrf {

// The buffers a stream of scans starts with (one HDL-64E scan, about 120k points, fits); a
// bigger scan remakes them once, for the next power of two (the CLI's many-scan run, Python).
inline constexpr size_t kFirstMaxPoints = size_t(1) << 17;

// The options as a user sets them; classifier_options() turns them into ClassifierOptions.
struct ClassifyValues {
  std::string model;  // "real", "sim" or a model JSON (host/grid/model_names.h)
  float grid_size = 0, cell = 0, alpha = 0;
  int sweeps = 0;
  float t0 = 0, rate = 0, tmin = 0;
  double stop_fraction = 0;
  int neighbourhood = 0;
  std::string schedule, sweep_kernel;
  int stop_every = 0;
  uint32_t seed = 0;
  int cpu_threads = 0;  // ClassifierOptions::cpu_threads
  // The per-point labels' window and bands (point_labels.h; used with point labels only).
  int point_window = 0;
  float point_ground_band = 0, point_foot_band = 0, point_overhead = 0;
  int point_surface_window = 0;
  float point_foot_tolerance = 0;
  // No option of the annealing schedule (ClassifyOption::schedule) set: the model's own
  // schedule where it has one (use_model_sweeps), else the defaults.
  bool model_schedule = true;

  ClassifyValues();  // every option at its table default
};

// Where an option's value is kept; its alternative is the option's type.
using ClassifyField =
    std::variant<std::string ClassifyValues::*, float ClassifyValues::*, double ClassifyValues::*,
                 int ClassifyValues::*, uint32_t ClassifyValues::*>;

struct ClassifyOption {
  std::string name;  // Python's keyword; the CLI's flag is flag()
  ClassifyField field;
  std::string default_text;          // as typed on a command line: "0.5", "chromatic"
  double min = 0, max = 0;           // numbers: the allowed range, inclusive ...
  bool min_exclusive = false;        // ... but for a lower bound that must be exceeded
  std::vector<std::string> choices;  // when not empty, the only values allowed (as typed)
  std::string help;
  bool schedule = false;  // one of the annealing schedule's: set, it replaces the model's

  std::string flag() const;  // "--grid-size" for grid_size
  bool is_text() const { return std::holds_alternative<std::string ClassifyValues::*>(field); }
  bool is_integer() const;
  // "in [10, 200]", "> 0", "one of: chromatic, synchronous"; "" for free text.
  std::string allowed() const;
  // "" when the value is allowed, else why not ("must be in (0, 1], got 1.5"): a number for a
  // numeric option, the text as typed for any option.
  std::string error(double value) const;
  std::string error(std::string_view text) const;
};

// Every option, in the order the CLI's help lists them.
const std::vector<ClassifyOption>& classify_options();
// nullptr for a name the table does not hold.
const ClassifyOption* find_classify_option(std::string_view name);

// Sets the option from its text form (a command line's word) or, for a numeric option, from a
// number (a Python value: stored as a C++ cast of it), checked; a schedule option clears
// v.model_schedule. Throws std::invalid_argument("<name>: <why>").
void set_option(ClassifyValues& v, const ClassifyOption& o, std::string_view text);
void set_option(ClassifyValues& v, const ClassifyOption& o, double number);
// Every value against its option's range and choices, then the grid and schedule as a whole.
// Throws std::invalid_argument("<name>: <why>").
void check(const ClassifyValues& v);
// The classifier's options from the values (checked), with the model's schedule where
// v.model_schedule; max_points stays at its default (the caller sizes it for its scans).
ClassifierOptions classifier_options(const ClassifyValues& v, const grid::ClassModel& model);

}  // namespace vkt::mrf
