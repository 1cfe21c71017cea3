// SPDX-License-Identifier: Apache-2.0
// Class models: training statistics, JSON round trip, the built-in model, malformed files.
#include "host/grid/class_model.h"
#include "host/grid/train_recipe.h"

#include <algorithm>
#include <cmath>

#include <fstream>

#include "tests/support/vk_test.h"

namespace vkt::grid {
namespace {

// Two scans of a 10 x 10 grid whose features are known: class t cells get height_std t + 0.1 k.
void make_training(std::vector<CellFeatures>& feats, std::vector<std::vector<uint8_t>>& truths) {
  for (int s = 0; s < 2; ++s) {
    CellFeatures f;
    f.rows = f.cols = 10;
    f.features = kCellFeatureCount;
    f.values.assign(100 * kCellFeatureCount, 0.0f);
    std::vector<uint8_t> t(100);
    for (int c = 0; c < 100; ++c) {
      t[size_t(c)] = uint8_t(c % 4);
      float* v = &f.values[size_t(c) * kCellFeatureCount];
      v[kCount] = c % 4 == 3 ? 0.0f : 5.0f;
      v[kHeightStd] = float(c % 4) + (s == 0 ? 0.1f : 0.3f);
      v[kMaxStep] = 2.0f;
    }
    feats.push_back(f);
    truths.push_back(t);
  }
}

TEST(ClassModel, TrainsPerClassMeanAndStddev) {
  std::vector<CellFeatures> f;
  std::vector<std::vector<uint8_t>> t;
  make_training(f, t);
  ClassModel m = train_class_model(f, t, {"height_std", "max_step"});
  EXPECT_EQ(m.feature_index, (std::vector<int>{kHeightStd, kMaxStep}));
  EXPECT_EQ(m.training_cells[0], 50u);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(m.mean[size_t(c)][0], float(c) + 0.2f, 1e-6);
    EXPECT_NEAR(m.stddev[size_t(c)][0], 0.1f, 1e-5);
    EXPECT_EQ(m.stddev[size_t(c)][1], kMinStddev);  // constant feature: floored
  }
  t[0].assign(100, kRoad);
  t[1].assign(100, kRoad);
  EXPECT_THROW(train_class_model(f, t, {"height_std"}), std::invalid_argument);  // no rough cells
  EXPECT_THROW(train_class_model(f, t, {"bogus"}), std::invalid_argument);
}

TEST(ClassModel, DrivablePriorFromTrainingShares) {
  std::vector<CellFeatures> f;
  std::vector<std::vector<uint8_t>> t;
  make_training(f, t);
  ClassModel m = train_class_model(f, t, {"height_std"});
  m.training_cells = {100, 300, 7};
  m.class_offset[kObstacle] = -1.5f;
  apply_drivable_prior(m);
  EXPECT_FLOAT_EQ(m.class_offset[kRoad], float(-std::log(0.25)));
  EXPECT_FLOAT_EQ(m.class_offset[kRough], float(-std::log(0.75)));
  EXPECT_EQ(m.class_offset[kObstacle], -1.5f);  // obstacles keep their cost-sensitive offset
  EXPECT_EQ(m.version, kClassModelVersion);
  m.training_cells[kRoad] = 0;
  EXPECT_THROW(apply_drivable_prior(m), std::invalid_argument);
  // The built-in model carries the prior of its own training cells.
  ClassModel b = ClassModel::builtin();
  const double road = double(b.training_cells[kRoad]), rough = double(b.training_cells[kRough]);
  EXPECT_NEAR(b.class_offset[kRoad], -std::log(road / (road + rough)), 1e-5);
  EXPECT_NEAR(b.class_offset[kRough], -std::log(rough / (road + rough)), 1e-5);
}

TEST(ClassModel, JsonRoundTripAndBuiltin) {
  std::vector<CellFeatures> f;
  std::vector<std::vector<uint8_t>> t;
  make_training(f, t);
  ClassModel m = train_class_model(f, t, default_model_features());
  std::string path = test::temp_dir("model_rt") + "/m.json";
  m.save(path);
  ClassModel back = ClassModel::load(path);
  EXPECT_EQ(back.features, m.features);
  EXPECT_EQ(back.feature_index, m.feature_index);
  EXPECT_EQ(back.mean, m.mean);
  EXPECT_EQ(back.stddev, m.stddev);
  EXPECT_EQ(back.training_cells, m.training_cells);
  ClassModel b = ClassModel::builtin();
  EXPECT_EQ(b.version, 2);
  EXPECT_FALSE(
      b.components.empty());  // count bands and the obstacle mixture (host/mrf: mrf_model_splits)
  ASSERT_FALSE(b.features.empty());
  // tools/train-builtin-models.sh: the real model the relative recipe's features, the sim model
  // those but height_above_sloped_ground (chosen on validation seeds: host/grid/README.md).
  std::vector<std::string> sim_features = relative_recipe().features;
  std::erase(sim_features, std::string("height_above_sloped_ground"));
  EXPECT_EQ(b.features, sim_features);
  EXPECT_EQ(ClassModel::builtin_real().features, relative_recipe().features);
  EXPECT_GT(b.training_scans, 0u);
  // Trained on simulated scans: obstacles are taller and rougher than rough ground, rough than
  // road.
  for (size_t k = 0; k < b.features.size(); ++k) {
    EXPECT_LT(b.mean[0][k], b.mean[1][k]) << b.features[k];
    EXPECT_LT(b.mean[1][k], b.mean[2][k]) << b.features[k];
  }
}

void expect_load_error(const std::string& dir, const std::string& name, const std::string& text,
                       const std::string& fragment) {
  std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  try {
    ClassModel::load(path);
    FAIL() << name;
  } catch (const std::runtime_error& e) {
    std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
    EXPECT_NE(msg.find(fragment), std::string::npos) << msg;
  }
}

TEST(ClassModel, MalformedFilesGiveOneClearError) {
  std::string dir = test::temp_dir("model_bad");
  const std::string head =
      R"({"format": "vkterrain-class-model", "version": 1, "features": ["height_std"], )";
  const std::string ok_stats =
      R"("mean": {"road": [0], "rough": [1], "obstacle": [2]}, "stddev": {"road": [1], "rough": [1], "obstacle": [1]}})";
  expect_load_error(dir, "missing.json", "", "not valid JSON");
  expect_load_error(dir, "garbage.json", "{nope", "not valid JSON");
  // A number beyond double's range (fuzz_class_model found it escaping as nlohmann's own type).
  expect_load_error(dir, "overflow.json", head + R"("mean": 1E99999})", "not valid JSON");
  expect_load_error(dir, "format.json", R"({"version": 1})", "not a class model");
  expect_load_error(dir, "version.json", R"({"format": "vkterrain-class-model", "version": 7})",
                    "version 7");
  expect_load_error(
      dir, "feature.json",
      R"({"format": "vkterrain-class-model", "version": 1, "features": ["colour"], )" + ok_stats,
      "unknown feature 'colour'");
  expect_load_error(
      dir, "length.json",
      head +
          R"("mean": {"road": [0, 1], "rough": [1], "obstacle": [2]}, "stddev": {"road": [1], "rough": [1], "obstacle": [1]}})",
      "one value per feature");
  expect_load_error(
      dir, "sigma.json",
      head +
          R"("mean": {"road": [0], "rough": [1], "obstacle": [2]}, "stddev": {"road": [0], "rough": [1], "obstacle": [1]}})",
      "must be positive");
  expect_load_error(
      dir, "class.json",
      head +
          R"("mean": {"road": [0], "rough": [1]}, "stddev": {"road": [1], "rough": [1], "obstacle": [1]}})",
      "malformed class model");
  expect_load_error(dir, "index.json", head + R"("feature_index": [4], )" + ok_stats,
                    "feature_index disagrees");
  EXPECT_THROW(ClassModel::load(dir + "/does-not-exist.json"), std::runtime_error);
}

// Four scans of 20 x 20 cells: point counts 1..40, class t cells get height_std t + 0.1 * (count >=
// 10)
// + a little spread, max_step 1 or 3 (the mixture split).
void make_banded_training(std::vector<CellFeatures>& feats,
                          std::vector<std::vector<uint8_t>>& truths) {
  for (int s = 0; s < 4; ++s) {
    CellFeatures f;
    f.rows = f.cols = 20;
    f.features = kCellFeatureCount;
    f.values.assign(400 * kCellFeatureCount, 0.0f);
    std::vector<uint8_t> t(400);
    for (int c = 0; c < 400; ++c) {
      t[size_t(c)] = uint8_t(c % 3);
      float* v = &f.values[size_t(c) * kCellFeatureCount];
      v[kCount] = float(1 + (c / 3 + s) % 40);
      v[kHeightStd] = float(c % 3) + (v[kCount] >= 10.0f ? 0.1f : 0.0f) + 0.01f * float(s);
      v[kMaxStep] = (c / 7) % 2 ? 3.0f : 1.0f;
    }
    feats.push_back(f);
    truths.push_back(t);
  }
}

TEST(ClassModel, CountBandsAndMixtureComponents) {
  std::vector<CellFeatures> f;
  std::vector<std::vector<uint8_t>> t;
  make_banded_training(f, t);
  std::vector<ComponentSplit> splits = {parse_component_split("obstacle:count:10"),
                                        parse_component_split("obstacle:max_step:2"),
                                        parse_component_split("road:count:10")};
  ClassModel m = train_class_model(f, t, {"height_std", "max_step"}, splits);
  EXPECT_EQ(m.version, 2);
  // road: 2 count bands; rough: one component; obstacle: 2 count bands x 2 mixture parts.
  std::array<int, 3> per_class{};
  for (const auto& k : m.components) ++per_class[size_t(k.cls)];
  EXPECT_EQ(per_class, (std::array<int, 3>{2, 1, 4}));
  double w_low = 0, w_high = 0;
  for (const auto& k : m.components) {
    if (k.cls == kRough) {
      EXPECT_FALSE(std::isfinite(k.count_from));
      EXPECT_EQ(k.weight, 1.0f);
      EXPECT_EQ(k.mean, m.mean[1]);
    }
    if (k.cls == kRoad) {
      EXPECT_EQ(k.weight, 1.0f);
      EXPECT_NEAR(k.mean[0], k.count_to == 10.0f ? 0.015f : 0.115f, 2e-3)
          << k.count_to;  // the band's own mean
    }
    if (k.cls == kObstacle) {
      (k.count_to == 10.0f ? w_low : w_high) += k.weight;
      EXPECT_NEAR(k.mean[1], k.splits.at(0).to == 2.0f ? 1.0f : 3.0f,
                  1e-6);  // the mixture part's max_step
      EXPECT_EQ(k.stddev[1], kMinStddev);
    }
  }
  EXPECT_NEAR(w_low, 1.0, 1e-6);  // weights sum to 1 within each count band
  EXPECT_NEAR(w_high, 1.0, 1e-6);
  apply_band_offsets(m, kObstacle, {-1.5f, 0.25f});
  for (const auto& k : m.components) {
    if (k.cls == kObstacle) {
      EXPECT_EQ(k.offset, k.count_to == 10.0f ? -1.5f : 0.25f);
    }
  }
  EXPECT_THROW(apply_band_offsets(m, kObstacle, {-1.0f}), std::invalid_argument);
  EXPECT_THROW(apply_band_offsets(m, kRough, {-1.0f, 0.0f}), std::invalid_argument);
  m.class_offset = {0.0f, 0.5f, -0.5f};
  std::string path = test::temp_dir("model_components") + "/m.json";
  m.save(path);
  ClassModel back = ClassModel::load(path);
  EXPECT_EQ(back.version, 2);
  EXPECT_EQ(back.class_offset, m.class_offset);
  ASSERT_EQ(back.components.size(), m.components.size());
  for (size_t i = 0; i < m.components.size(); ++i) {
    const auto &a = m.components[i], &b = back.components[i];
    EXPECT_EQ(b.cls, a.cls);
    EXPECT_EQ(b.count_from, a.count_from);
    EXPECT_EQ(b.count_to, a.count_to);
    ASSERT_EQ(b.splits.size(), a.splits.size());
    for (size_t j = 0; j < a.splits.size(); ++j) {
      EXPECT_EQ(b.splits[j].feature, a.splits[j].feature);
      EXPECT_EQ(b.splits[j].from, a.splits[j].from);
      EXPECT_EQ(b.splits[j].to, a.splits[j].to);
    }
    EXPECT_EQ(b.weight, a.weight);
    EXPECT_EQ(b.offset, a.offset);
    EXPECT_EQ(b.mean, a.mean);
    EXPECT_EQ(b.stddev, a.stddev);
  }
  // Splits: one clear error for each bad spec or combination.
  for (const char* bad : {"obstacle", "tree:count:4", "road:colour:1",
                          "road:count:", "road:count:4,2", "road:count:x"})
    EXPECT_THROW(parse_component_split(bad), std::invalid_argument) << bad;
  EXPECT_THROW(train_class_model(
                   f, t, {"height_std"},
                   {parse_component_split("road:count:4"), parse_component_split("road:count:8")}),
               std::invalid_argument);
}

TEST(ClassModel, VersionTwoFieldsAreChecked) {
  std::string dir = test::temp_dir("model_v2_bad");
  const std::string stats =
      R"("features": ["height_std"], "mean": {"road": [0], "rough": [1], "obstacle": [2]}, "stddev": {"road": [1], "rough": [1], "obstacle": [1]})";
  const std::string v2 = R"({"format": "vkterrain-class-model", "version": 2, )" + stats;
  auto component = [](const std::string& cls, const std::string& extra) {
    return R"({"class": ")" + cls + R"(", "weight": 1, "mean": [0], "stddev": [1])" + extra + "}";
  };
  const std::string all3 =
      component("road", "") + ", " + component("rough", "") + ", " + component("obstacle", "");
  // A version 1 file still loads (no offsets, no components); version 2 reads both.
  std::ofstream(dir + "/v1.json") << R"({"format": "vkterrain-class-model", "version": 1, )" +
                                         stats + "}";
  ClassModel v1 = ClassModel::load(dir + "/v1.json");
  EXPECT_EQ(v1.version, 1);
  EXPECT_TRUE(v1.components.empty());
  EXPECT_EQ(v1.class_offset, (std::array<float, 3>{}));
  std::ofstream(dir + "/v2.json") << v2 + R"(, "class_offset": {"obstacle": -2}, "components": [)" +
                                         all3 + "]}";
  ClassModel two = ClassModel::load(dir + "/v2.json");
  EXPECT_EQ(two.class_offset[2], -2.0f);
  EXPECT_EQ(two.components.size(), 3u);
  expect_load_error(dir, "v1off.json",
                    R"({"format": "vkterrain-class-model", "version": 1, )" + stats +
                        R"(, "class_offset": {"road": 1}})",
                    "needs version 2");
  expect_load_error(dir, "cls.json", v2 + R"(, "components": [)" + component("tree", "") + "]}",
                    "unknown component class 'tree'");
  expect_load_error(dir, "missing.json", v2 + R"(, "components": [)" + component("road", "") + "]}",
                    "none for class rough");
  expect_load_error(dir, "weight.json",
                    v2 + R"(, "components": [)" + component("road", "") + ", " +
                        component("rough", "") + ", " +
                        R"({"class": "obstacle", "weight": 0, "mean": [0], "stddev": [1]}]})",
                    "weight");
  expect_load_error(dir, "band.json",
                    v2 + R"(, "components": [)" + all3 + ", " +
                        component("road", R"(, "count": {"from": 5, "to": 2})") + "]}",
                    "count band");
  expect_load_error(dir, "len.json",
                    v2 + R"(, "components": [)" + all3 + ", " +
                        R"({"class": "road", "weight": 1, "mean": [0, 1], "stddev": [1, 1]}]})",
                    "one mean and stddev per feature");
  expect_load_error(dir, "offtype.json", v2 + R"(, "class_offset": [1, 2]})",
                    "malformed class model");
}

}  // namespace
}  // namespace vkt::grid
