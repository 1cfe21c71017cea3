// Class models: training statistics, JSON round trip, the built-in model, malformed files.
#include "host/grid/class_model.h"

#include <algorithm>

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
  EXPECT_EQ(b.version, 1);
  ASSERT_FALSE(b.features.empty());
  for (const auto& name : b.features) {  // the built-in model uses (some of) the default features
    auto d = default_model_features();
    d.push_back("height_above_ground");  // and the neighbourhood feature (host/mrf: mrf_model_features)
    EXPECT_NE(std::find(d.begin(), d.end(), name), d.end()) << name;
  }
  EXPECT_GT(b.training_scans, 0u);
  // Trained on simulated scans: obstacles are taller and rougher than rough ground, rough than road.
  for (size_t k = 0; k < b.features.size(); ++k) {
    EXPECT_LT(b.mean[0][k], b.mean[1][k]) << b.features[k];
    EXPECT_LT(b.mean[1][k], b.mean[2][k]) << b.features[k];
  }
}

void expect_load_error(const std::string& dir, const std::string& name, const std::string& text, const std::string& fragment) {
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
  const std::string head = R"({"format": "vkterrain-class-model", "version": 1, "features": ["height_std"], )";
  const std::string ok_stats = R"("mean": {"road": [0], "rough": [1], "obstacle": [2]}, "stddev": {"road": [1], "rough": [1], "obstacle": [1]}})";
  expect_load_error(dir, "missing.json", "", "not valid JSON");
  expect_load_error(dir, "garbage.json", "{nope", "not valid JSON");
  expect_load_error(dir, "format.json", R"({"version": 1})", "not a class model");
  expect_load_error(dir, "version.json", R"({"format": "vkterrain-class-model", "version": 7})", "version 7");
  expect_load_error(dir, "feature.json", R"({"format": "vkterrain-class-model", "version": 1, "features": ["colour"], )" + ok_stats,
                    "unknown feature 'colour'");
  expect_load_error(dir, "length.json", head + R"("mean": {"road": [0, 1], "rough": [1], "obstacle": [2]}, "stddev": {"road": [1], "rough": [1], "obstacle": [1]}})",
                    "one value per feature");
  expect_load_error(dir, "sigma.json", head + R"("mean": {"road": [0], "rough": [1], "obstacle": [2]}, "stddev": {"road": [0], "rough": [1], "obstacle": [1]}})",
                    "must be positive");
  expect_load_error(dir, "class.json", head + R"("mean": {"road": [0], "rough": [1]}, "stddev": {"road": [1], "rough": [1], "obstacle": [1]}})",
                    "malformed class model");
  expect_load_error(dir, "index.json", head + R"("feature_index": [4], )" + ok_stats, "feature_index disagrees");
  EXPECT_THROW(ClassModel::load(dir + "/does-not-exist.json"), std::runtime_error);
}

}  // namespace
}  // namespace vkt::grid
