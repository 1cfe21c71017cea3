// SPDX-License-Identifier: Apache-2.0
// The classify options' one table (host/mrf/classify_options.h): its defaults are the library's,
// every option reaches the classifier, its ranges are what the grid and the schedule accept, a
// bad value names its option, and every command that classifies takes every option.
#include "host/mrf/classify_options.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "tests/support/vk_test.h"

namespace vkt::mrf {
namespace {

// Every field of the options a classify option can reach, as one comparable text.
std::string describe(const ClassifierOptions& o) {
  std::ostringstream s;
  const Schedule& k = o.mrf.schedule;
  s << o.grid.size_m << ' ' << o.grid.cell_m << ' ' << o.mrf.alpha << ' '
    << int(o.mrf.neighbourhood) << ' ' << int(o.mrf.update) << ' ' << k.t0 << ' ' << k.rate << ' '
    << k.tmin << ' ' << k.max_sweeps << ' ' << k.stop_fraction << ' ' << k.stop_every << ' '
    << o.mrf.seed << ' ' << int(o.gibbs_kernel) << ' ' << o.point_label.ground_window_cells << ' '
    << o.point_label.ground_band_m << ' ' << o.point_label.foot_band_m << ' '
    << o.point_label.overhead_m << ' ' << o.point_label.surface_window_cells << ' '
    << o.point_label.foot_tolerance_m << ' ' << o.cpu_threads;
  return s.str();
}

grid::ClassModel model_without_schedule() {
  grid::ClassModel m = grid::ClassModel::builtin();
  m.sweeps.set = false;
  return m;
}

TEST(ClassifyOptions, DefaultsAreTheLibrarysDefaults) {
  const ClassifierOptions o = classifier_options(ClassifyValues{}, model_without_schedule());
  EXPECT_EQ(describe(o), describe(ClassifierOptions{}));
  EXPECT_EQ(o.max_points, ClassifierOptions{}.max_points);
  EXPECT_EQ(ClassifyValues{}.model, "real");
}

// A value the option allows, other than its default, that the whole set still accepts.
std::string other_value(const ClassifyOption& o) {
  for (const auto& c : o.choices)
    if (c != o.default_text) return c;
  for (double x : {o.min + (std::min(o.max, 1e6) - o.min) / 4, o.min + 1, o.min}) {
    if (o.is_integer()) x = std::round(x);
    std::ostringstream t;
    t.precision(17);
    t << x;
    ClassifyValues v;
    if (t.str() == o.default_text || !o.error(x).empty()) continue;
    set_option(v, o, t.str());
    try {
      check(v);
      return t.str();
    } catch (const std::invalid_argument&) {}
  }
  ADD_FAILURE() << o.name << ": no other allowed value found";
  return o.default_text;
}

TEST(ClassifyOptions, EveryOptionReachesTheClassifier) {
  const grid::ClassModel model = model_without_schedule();
  const std::string defaults = describe(classifier_options(ClassifyValues{}, model));
  for (const auto& o : classify_options()) {
    if (o.name == "model") continue;  // the caller loads it (grid::class_model_named)
    ClassifyValues v;
    set_option(v, o, other_value(o));
    EXPECT_NE(describe(classifier_options(v, model)), defaults) << o.name << " is not applied";
  }
}

TEST(ClassifyOptions, RangeEndsAreWhatTheGridAndScheduleAccept) {
  const grid::ClassModel model = model_without_schedule();
  for (const auto& o : classify_options()) {
    if (o.is_text() || !o.choices.empty()) continue;
    std::vector<double> ends;
    if (!o.min_exclusive) ends.push_back(o.min);
    if (std::isfinite(o.max)) ends.push_back(o.max);
    for (double x : ends) {
      ClassifyValues v;
      if (o.name == "cell") v.grid_size = 200;  // a 200 m cell needs a 200 m grid
      EXPECT_EQ(o.error(x), "") << o.name << " " << x;
      set_option(v, o, x);
      EXPECT_NO_THROW(classifier_options(v, model)) << o.name << " " << x;
    }
    const double below = o.min_exclusive ? o.min : o.min - std::max(1.0, std::abs(o.min)) * 1e-3;
    EXPECT_NE(o.error(below), "") << o.name;
    if (std::isfinite(o.max)) {
      EXPECT_NE(o.error(o.max * (1 + 1e-3) + 1e-3), "") << o.name;
    }
    EXPECT_NE(o.error(std::nan("")), "") << o.name;
  }
}

void expect_refused(const std::string& name, const std::string& text, const std::string& why) {
  ClassifyValues v;
  try {
    set_option(v, *find_classify_option(name), text);
    ADD_FAILURE() << name << " = " << text << " was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(name + ": ", 0), 0u) << what;
    EXPECT_NE(what.find(why), std::string::npos) << what;
  }
}

TEST(ClassifyOptions, BadValuesNameTheirOption) {
  expect_refused("alpha", "nan", "must be >= 0, got nan");
  expect_refused("alpha", "fast", "must be a number, got 'fast'");
  expect_refused("rate", "1.5", "must be in (0, 1], got 1.5");
  expect_refused("t0", "0", "must be > 0");
  expect_refused("sweeps", "1.5", "must be an integer");
  expect_refused("grid_size", "1e6", "must be in [10, 200]");
  expect_refused("neighbourhood", "6", "must be one of: 8, 4, got 6");
  expect_refused("schedule", "random", "must be one of: chromatic, synchronous, got 'random'");
  expect_refused("sweep_kernel", "fast", "one of: chromatic, tiled, auto");
  expect_refused("stop_every", "0", "must be in [1, 100000]");
  expect_refused("seed", "-1", "must be in [0, 4294967295]");
  ClassifyValues v;
  set_option(v, *find_classify_option("grid_size"), "20");
  set_option(v, *find_classify_option("cell"), "50");  // round(20 / 50) = 0 cells
  EXPECT_THROW(
      {
        try {
          check(v);
        } catch (const std::invalid_argument& e) {
          EXPECT_EQ(std::string(e.what()).rfind("cell: ", 0), 0u) << e.what();
          throw;
        }
      },
      std::invalid_argument);
}

TEST(ClassifyOptions, TextAndNumbersStoreAsTheirCppTypes) {
  ClassifyValues v;
  set_option(v, *find_classify_option("alpha"), "0.1");
  EXPECT_EQ(v.alpha, 0.1f);
  set_option(v, *find_classify_option("alpha"), 0.1);
  EXPECT_EQ(v.alpha, float(0.1));
  set_option(v, *find_classify_option("sweeps"), "1e3");
  EXPECT_EQ(v.sweeps, 1000);
  set_option(v, *find_classify_option("seed"), "4294967295");
  EXPECT_EQ(v.seed, 4294967295u);
  set_option(v, *find_classify_option("sweep_kernel"), "tiled");
  EXPECT_EQ(classifier_options(v, model_without_schedule()).gibbs_kernel, GibbsKernel::Tiled);
}

TEST(ClassifyOptions, ScheduleOptionsReplaceTheModelsSchedule) {
  grid::ClassModel m = model_without_schedule();
  m.sweeps.set = true;
  m.sweeps.t0 = 1.5f;
  m.sweeps.rate = 0.8f;
  m.sweeps.tmin = 0.2f;
  m.sweeps.stop_fraction = 0.01;
  ClassifyValues v;
  EXPECT_EQ(classifier_options(v, m).mrf.schedule.t0, 1.5f);  // none given: the model's
  set_option(v, *find_classify_option("sweeps"), "50");       // not a schedule option
  EXPECT_TRUE(v.model_schedule);
  set_option(v, *find_classify_option("rate"), "0.9");
  EXPECT_FALSE(v.model_schedule);
  const Schedule s = classifier_options(v, m).mrf.schedule;
  EXPECT_EQ(s.t0, 3.0f);  // the given rate with the defaults of the rest
  EXPECT_EQ(s.rate, 0.9f);
  EXPECT_EQ(s.max_sweeps, 50);
}

TEST(ClassifyOptions, EveryClassifyingCommandTakesEveryOption) {
  for (const char* command : {"classify", "bench scans"}) {
    auto r = test::run_vkterrain(std::string(command) + " --help");
    ASSERT_EQ(r.exit_code, 0) << command << ": " << r.err;
    for (const auto& o : classify_options()) {
      EXPECT_NE(r.out.find(o.flag() + " "), std::string::npos) << command << " lacks " << o.flag();
      EXPECT_NE(r.out.find(o.help.substr(0, 20)), std::string::npos) << command << ": " << o.name;
    }
  }
}

}  // namespace
}  // namespace vkt::mrf
