// SPDX-License-Identifier: Apache-2.0
// The drive directory (write_drive / read_drive): the round trip and each kind of bad file, and
// `vkterrain fuse` on a short simulated drive with its bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "host/fusion/drive_log.h"
#include "host/fusion/fusion.h"
#include "host/fusion/pipeline.h"
#include "host/io/npy.h"
#include "host/sim/drive_sim.h"
#include "tests/support/vk_test.h"

namespace vkt::fusion {
namespace {

namespace fs = std::filesystem;

const DriveLog& short_drive() {
  static const DriveLog log = sim::simulate_drive({.seed = 7, .minutes = 0.25});
  return log;
}

class DriveDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::temp_dir("fusion_drive_dir");
    write_drive(short_drive(), dir_, false);
  }
  std::string file(const std::string& name) const { return (fs::path(dir_) / name).string(); }
  // The message read_drive throws, "" if it reads.
  std::string read_error() {
    try {
      read_drive(dir_);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }
  std::string dir_;
};

TEST_F(DriveDir, RoundTripKeepsEverything) {
  DriveLog back = read_drive(dir_);
  const DriveLog& a = short_drive();
  EXPECT_EQ(back.accel, a.accel);
  EXPECT_EQ(back.lrf_down, a.lrf_down);
  EXPECT_EQ(back.lrf_fwd, a.lrf_fwd);
  EXPECT_EQ(back.camera, a.camera);
  EXPECT_EQ(back.truth_terrain, a.truth_terrain);
  EXPECT_EQ(back.stretches.size(), a.stretches.size());
  EXPECT_DOUBLE_EQ(back.fwd_geo.tilt_deg, a.fwd_geo.tilt_deg);
}

TEST_F(DriveDir, MissingFileIsNamed) {
  fs::remove(file("lrf_fwd.npy"));
  {
    std::string e = read_error();
    EXPECT_NE(e.find("lrf_fwd.npy"), std::string::npos) << e;
    EXPECT_NE(e.find("missing"), std::string::npos) << e;
  }
}

TEST_F(DriveDir, MissingManifestIsNamed) {
  fs::remove(file("manifest.json"));
  EXPECT_NE(read_error().find("manifest.json: missing"), std::string::npos);
}

TEST_F(DriveDir, BrokenManifestIsNamed) {
  std::ofstream(file("manifest.json")) << "{\"format\": \"vkterrain-drive\", ";
  EXPECT_NE(read_error().find("not valid JSON"), std::string::npos);
}

TEST_F(DriveDir, WrongShapeIsNamed) {
  std::vector<float> wrong(10 * 540, 1.0f);
  io::write_npy<float>(file("lrf_down.npy"), wrong, {10, 540});
  std::string e = read_error();
  EXPECT_NE(e.find("lrf_down.npy: shape (10, 540), expected (N, 541)"), std::string::npos) << e;
}

TEST_F(DriveDir, MismatchedTimeStampsAreNamed) {
  std::vector<double> t{0.0, 0.1, 0.2};
  io::write_npy<double>(file("camera_t.npy"), t, {3});
  std::string e = read_error();
  EXPECT_NE(e.find("camera_t.npy: 3 time stamps for"), std::string::npos) << e;
}

TEST_F(DriveDir, NaNIsNamed) {
  std::vector<float> a = short_drive().accel;
  a[17] = NAN;
  io::write_npy<float>(file("accel.npy"), a, {a.size()});
  std::string e = read_error();
  EXPECT_NE(e.find("accel.npy: value 17 is not finite"), std::string::npos) << e;
}

TEST_F(DriveDir, WrongDtypeIsNamed) {
  std::vector<double> a(short_drive().accel.begin(), short_drive().accel.end());
  io::write_npy<double>(file("accel.npy"), a, {a.size()});
  std::string e = read_error();
  EXPECT_NE(e.find("accel.npy"), std::string::npos) << e;
}

TEST_F(DriveDir, TruncatedFileIsNamed) {
  auto bytes = io::read_file_bytes(file("lrf_down.npy"));
  bytes.resize(bytes.size() / 2);
  io::write_file_bytes(file("lrf_down.npy"), bytes);
  std::string e = read_error();
  EXPECT_NE(e.find("lrf_down.npy"), std::string::npos) << e;
}

TEST_F(DriveDir, NonIncreasingTimesAreNamed) {
  std::vector<double> t = short_drive().gps_t;
  t[5] = t[4];
  io::write_npy<double>(file("gps_t.npy"), t, {t.size()});
  std::string e = read_error();
  EXPECT_NE(e.find("gps_t.npy: time stamps not increasing at 5"), std::string::npos) << e;
}

TEST(FuseCli, RunsOnAShortDriveAndWritesTableJsonLabelsAndPicture) {
  std::string dir = test::temp_dir("fusion_fuse_drive"), out = test::temp_dir("fusion_fuse_out");
  auto r = test::run_vkterrain("simulate drive --seed 2 --minutes 0.6 --no-png --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_vkterrain("fuse --drive " + dir + " --train-fraction 0.3 --json --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // 0.6 minutes hold too few training patches of some terrain: one warning line, also in the JSON.
  EXPECT_EQ(r.err.rfind("vkterrain: warning: few training patches (", 0), 0u) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["warnings"].size(), 1u);
  std::vector<std::string> keys{"fused", "vote"};  // and every sensor of the table
  for (const SensorSpec& s : kSensors) keys.push_back(s.key);
  for (const std::string& s : keys) {
    ASSERT_TRUE(j["accuracy"].contains(s)) << s;
    double avg = j["accuracy"][s]["average"].get<double>();
    EXPECT_GE(avg, 0.0);
    EXPECT_LE(avg, 1.0);
  }
  EXPECT_GT(j["patches"].get<int>(), 20);
  EXPECT_TRUE(fs::exists(fs::path(out) / "strip.png"));
  EXPECT_TRUE(fs::exists(fs::path(out) / "table.md"));
  std::vector<size_t> shape;
  auto labels = io::read_npy_as<int32_t>((fs::path(out) / "labels.npy").string(), &shape);
  ASSERT_EQ(shape.size(), 2u);
  EXPECT_EQ(shape[0], size_t(kSensorCount) + 2);  // truth, the sensors, fused
  EXPECT_EQ(j["train_split"], "run");
  EXPECT_EQ(j["sensor_weights"], "reliability");  // the default: w_s of each sensor's CV score
  // The MRF's weights chosen by held-out accuracy on the training patches: the best candidate
  // of its kind (fusion, or a sensor alone: the guarded choice of a short drive), and never
  // below the best sensor alone.
  const std::string chosen = j["fusion_choice"].get<std::string>();
  ASSERT_TRUE(j["fusion_cv"].contains(chosen)) << chosen;
  EXPECT_EQ(j["fusion_rule"], "guarded");
  ASSERT_EQ(j["choice_rules"].size(), 4u);  // every rule's pick, the configured one's as used
  EXPECT_EQ(j["choice_rules"][3]["rule"], "guarded");
  EXPECT_EQ(j["choice_rules"][3]["choice"], chosen);
  EXPECT_DOUBLE_EQ(j["choice_rules"][3]["accuracy"].get<double>(),
                   j["accuracy"]["fused"]["average"].get<double>());
  EXPECT_TRUE(j["fusion_margin"].is_number());
  EXPECT_TRUE(j["fusion_margin_se"].is_number());
  EXPECT_TRUE(j["fusion_uncertain"].is_boolean());
  auto is_sensor = [](const std::string& n) { return sensor_index(n) >= 0; };
  for (const auto& [name, a] : j["fusion_cv"].items()) {
    if (is_sensor(name) || is_sensor(name) == is_sensor(chosen)) {
      EXPECT_LE(a.get<double>(), j["fusion_cv"][chosen].get<double>()) << name;
    }
  }
  for (const SensorSpec& spec : kSensors) {
    const char* s = spec.key;
    const auto& m = j["sensors"][s];
    EXPECT_NEAR(m["weight"].get<double>(), reliability_weight(m["cv_score"].get<double>()), 1e-12)
        << s;
    const bool alone = is_sensor(chosen);  // the choice is one sensor alone
    for (int l = 0; l < 4; ++l) {
      double w = m["label_weight"][l].get<double>();
      if (chosen == "mrf") {
        EXPECT_EQ(w, m["weight"].get<double>()) << s;
      } else if (chosen == "mrf-equal" || chosen == "mrf-confusion") {
        EXPECT_EQ(w, 1.0) << s;
      } else if (alone) {
        EXPECT_EQ(w, chosen == s ? kSoleSensorWeight : 0.0) << s;
      }
    }
    // The CV confusion at the chosen C, gamma gives the CV score (balanced accuracy).
    double recall = 0;
    int present = 0;
    for (int t = 0; t < 4; ++t) {
      double row = 0;
      for (int k = 0; k < 4; ++k) row += m["cv_confusion"][t][k].get<double>();
      if (row > 0) recall += m["cv_confusion"][t][t].get<double>() / row, ++present;
    }
    ASSERT_GT(present, 1) << s;
    EXPECT_NEAR(recall / present, m["cv_score"].get<double>(), 1e-9) << s;
  }
  {  // Another rule on the same drive gives what the comparison said it would.
    auto rn = test::run_vkterrain("fuse --drive " + dir +
                                  " --train-fraction 0.3 --fusion-rule nested --json --out " + out);
    ASSERT_EQ(rn.exit_code, 0) << rn.err;
    auto jn = nlohmann::json::parse(rn.out);
    EXPECT_EQ(jn["fusion_rule"], "nested");
    EXPECT_EQ(jn["fusion_choice"], j["choice_rules"][1]["choice"]);
    EXPECT_DOUBLE_EQ(jn["accuracy"]["fused"]["average"].get<double>(),
                     j["choice_rules"][1]["accuracy"].get<double>());
    EXPECT_EQ(
        test::run_vkterrain("fuse --drive " + dir + " --fusion-rule best --out " + out).exit_code,
        2);
  }
  {  // Per class (an option): the log-odds weight of the precision of the label given; without
     // the CV's choice (--fusion-choice mrf) the MRF takes the configured weights.
    auto rc = test::run_vkterrain("fuse --drive " + dir +
                                  " --sensor-weights class-precision --fusion-choice mrf --json "
                                  "--out " +
                                  out);
    ASSERT_EQ(rc.exit_code, 0) << rc.err;
    auto jc = nlohmann::json::parse(rc.out);
    EXPECT_EQ(jc["sensor_weights"], "class-precision");
    EXPECT_TRUE(jc["fusion_choice"].is_null());
    EXPECT_TRUE(jc["fusion_cv"].empty());
    const auto& m = jc["sensors"]["lrf2"];
    for (int l = 0; l < 4; ++l) {
      double right = m["cv_confusion"][l][l].get<double>(), col = 0;
      for (int t = 0; t < 4; ++t) col += m["cv_confusion"][t][l].get<double>();
      double expect = col > 0 ? reliability_weight(right / col) : m["weight"].get<double>();
      EXPECT_NEAR(m["label_weight"][l].get<double>(), expect, 1e-12) << l;
    }
  }
  for (const SensorSpec& spec : kSensors) {  // C and gamma from the grid search
    const char* s = spec.key;
    const auto& m = j["sensors"][s];
    ASSERT_TRUE(m["cv_score"].is_number()) << s;
    EXPECT_GE(m["cv_score"].get<double>(), 0.0);
    EXPECT_LE(m["cv_score"].get<double>(), 1.0);
    double log2_c = std::log2(m["C"].get<double>()), log2_g = std::log2(m["gamma"].get<double>());
    EXPECT_NEAR(log2_c, std::round(log2_c), 1e-9) << s;  // on libsvm's grid
    EXPECT_NEAR(log2_g, std::round(log2_g), 1e-9) << s;
  }
  auto confidence = io::read_npy_as<float>((fs::path(out) / "confidence.npy").string(), &shape);
  ASSERT_EQ(shape.size(), 2u);
  EXPECT_EQ(shape[0], size_t(kSensorCount));
  EXPECT_EQ(shape[1], size_t(j["patches"].get<int>()));
  for (float c : confidence) {
    EXPECT_GE(c, 0.0f);
    EXPECT_LE(c, 1.0f);
  }
  // Fixed C and gamma without the search; the terrain split of sessions 1-2.
  EXPECT_EQ(j["mrf_minimiser"], "icm");
  const std::string fixed =
      "fuse --drive " + dir +
      " --no-svm-search --sensor-weights probability --C 4 --train-split terrain --json --out " +
      out;
  r = test::run_vkterrain(fixed);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["train_split"], "terrain");
  EXPECT_EQ(j["sensors"]["camera"]["C"].get<double>(), 4.0);
  EXPECT_TRUE(j["sensors"]["camera"]["cv_score"].is_null());
  EXPECT_EQ(j["sensor_weights"], "probability");
  EXPECT_EQ(j["sensors"]["camera"]["weight"].get<double>(), 1.0);
  // The exact minimiser of the MRF's energy (a comparison): never a higher energy than ICM's.
  double icm_energy = j["mrf"]["final_energy"].get<double>();
  r = test::run_vkterrain(fixed + " --mrf exact");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["mrf_minimiser"], "exact");
  EXPECT_LE(j["mrf"]["final_energy"].get<double>(), icm_energy + 1e-9);
}

TEST(FuseCli, MissingOrMismatchedDriveGetsOneLine) {
  std::string out = test::temp_dir("fusion_fuse_bad");
  auto r = test::run_vkterrain("fuse --drive /nonexistent/drive --out " + out);
  EXPECT_EQ(r.exit_code, 1);
  ASSERT_EQ(test::lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("/nonexistent/drive"), std::string::npos);
  std::string dir = test::temp_dir("fusion_fuse_mismatch");
  write_drive(short_drive(), dir, false);
  std::vector<float> wrong(30 * 200, 1.0f);
  io::write_npy<float>((fs::path(dir) / "lrf_fwd.npy").string(), wrong, {30, 200});
  r = test::run_vkterrain("fuse --drive " + dir + " --out " + out);
  EXPECT_EQ(r.exit_code, 1);
  ASSERT_EQ(test::lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("lrf_fwd.npy: shape (30, 200)"), std::string::npos) << r.err;
  r = test::run_vkterrain("fuse --drive " + dir + " --train-fraction 2 --out " + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(test::lines(r.err).size(), 1u) << r.err;
  for (const char* bad :
       {" --train-split stretch", " --platt rows", " --mrf viterbi", " --sensor-weights cv",
        " --no-svm-search --sensor-weights reliability"}) {
    r = test::run_vkterrain("fuse --drive " + dir + bad + " --out " + out);
    EXPECT_NE(r.exit_code, 0) << bad;
    EXPECT_EQ(test::lines(r.err).size(), 1u) << r.err;
  }
  // A wrong name is answered with the names only, not with the enum's numbers.
  r = test::run_vkterrain("fuse --drive " + dir + " --sensor-weights cv --out " + out);
  EXPECT_NE(
      r.err.find("'cv' is not one of: class-precision, class-recall, probability, reliability"),
      std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("->"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace vkt::fusion
