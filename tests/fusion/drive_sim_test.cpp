// The drive simulator: determinism per seed, sensor rates and shapes, speeds per terrain as
// 001 Sec. 4.2, terrain signatures in the data, the directory round trip and its bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "host/fusion/drive_sim.h"
#include "host/fusion/fusion.h"
#include "host/io/npy.h"
#include "tests/support/vk_test.h"

namespace vkt::fusion {
namespace {

namespace fs = std::filesystem;

// The CLI tests run bin/vkterrain from VKT_BIN_DIR, which ctest sets; run by hand from another
// working directory, the binary next to this test executable (both are built into bin/) is used.
const bool kBinDirSet = [] {
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) ::setenv("VKT_BIN_DIR", exe.parent_path().c_str(), 0);
  return true;
}();

DriveLog simulate(uint64_t seed, double minutes) {
  DriveSimConfig c;
  c.seed = seed;
  c.minutes = minutes;
  return simulate_drive(c);
}

const DriveLog& short_drive() {
  static const DriveLog log = simulate(7, 0.25);
  return log;
}

TEST(DriveSim, SameSeedGivesTheSameDriveAndAnotherSeedAnother) {
  DriveLog b = simulate(7, 0.25);
  const DriveLog& a = short_drive();
  EXPECT_EQ(a.accel, b.accel);
  EXPECT_EQ(a.gps_speed, b.gps_speed);
  EXPECT_EQ(a.lrf_down, b.lrf_down);
  EXPECT_EQ(a.lrf_fwd, b.lrf_fwd);
  EXPECT_EQ(a.camera, b.camera);
  EXPECT_EQ(a.truth_s, b.truth_s);
  EXPECT_EQ(a.manifest().dump(), b.manifest().dump());
  DriveLog d = simulate(8, 0.25);
  EXPECT_NE(a.accel, d.accel);
  EXPECT_NE(a.camera, d.camera);
}

TEST(DriveSim, SensorRatesAndShapesAreThoseOf001) {
  const DriveLog& log = short_drive();
  double T = log.duration_s;
  EXPECT_EQ(log.accel.size(), size_t(T * 1000));
  EXPECT_NEAR(double(log.gps_t.size()), T * 10, 1.0);
  EXPECT_NEAR(double(log.lrf_down_t.size()), T * 50, 1.0);
  EXPECT_NEAR(double(log.lrf_fwd_t.size()), T * 75, 1.0);
  EXPECT_NEAR(double(log.camera_t.size()), T * 30, 1.0);
  EXPECT_EQ(log.lrf_down.size(), log.lrf_down_t.size() * 541);
  EXPECT_EQ(log.lrf_fwd.size(), log.lrf_fwd_t.size() * 201);
  EXPECT_EQ(log.camera.size(), log.camera_t.size() * 64 * 64);
  EXPECT_EQ(log.down_geo.beams, 541);
  EXPECT_DOUBLE_EQ(log.down_geo.first_deg + 540 * log.down_geo.step_deg, 135.0);
  EXPECT_EQ(log.fwd_geo.beams, 201);
  EXPECT_DOUBLE_EQ(log.fwd_geo.first_deg + 200 * log.fwd_geo.step_deg, 50.0);
  // The downward scanner's straight-down beam (index 270) sees the road about 2.2 m below.
  for (size_t k = 0; k < log.lrf_down_t.size(); k += 25) {
    EXPECT_NEAR(log.lrf_down[k * 541 + 270], 2.2, 0.05);
    EXPECT_EQ(log.lrf_down[k * 541 + 0], 0.0f);  // beam at -135 deg: no return
  }
  for (float a : log.accel) ASSERT_TRUE(std::isfinite(a));
}

// One minute, all four terrains (shared: simulating costs seconds on the CI's two cores).
const DriveLog& minute_drive() {
  static const DriveLog log = simulate(11, 1.0);
  return log;
}

TEST(DriveSim, SpeedsStayWithinEachTerrainsRangeWithStartsAndStops) {
  const DriveLog& log = minute_drive();
  const double kmh_max[4] = {70, 40, 30, 22};
  bool stopped_after_start = false;
  for (size_t i = 1; i < log.truth_t.size(); ++i) {
    double v = (log.truth_s[i] - log.truth_s[i - 1]) / (log.truth_t[i] - log.truth_t[i - 1]) * 3.6;
    int t = log.truth_terrain[i];
    ASSERT_GE(t, 0);
    // Braking into a slower stretch begins before it: allow the previous stretch's speed there.
    double s = log.truth_s[i];
    int before = terrain_at(log.stretches, s + 60.0);
    double limit = std::max(kmh_max[t], before >= 0 ? kmh_max[before] : 0.0);
    int behind = terrain_at(log.stretches, std::max(0.0, s - 1.0));
    if (behind >= 0) limit = std::max(limit, kmh_max[behind]);
    EXPECT_LE(v, limit + 1.0) << "at " << log.truth_t[i] << " s on " << terrain_name(t);
    if (log.truth_t[i] > 5 && v < 0.01) stopped_after_start = true;
  }
  bool planned_stop = false;
  for (const Stretch& st : log.stretches)
    if (st.stop_at_m >= 0 && st.stop_at_m < log.truth_s.back()) planned_stop = true;
  EXPECT_EQ(planned_stop, stopped_after_start);
}

// Detrended RMS of the downward scanner's region of interest, per terrain.
TEST(DriveSim, RougherTerrainsGiveRougherLateralProfiles) {
  const DriveLog& log = minute_drive();
  double sum[4] = {}, n[4] = {};
  for (size_t k = 0; k < log.lrf_down_t.size(); ++k) {
    size_t i = std::min(log.truth_t.size() - 1, size_t(log.lrf_down_t[k] * 100));
    int t = terrain_at(log.stretches, log.truth_s[i] + log.down_geo.footprint_m);
    if (t < 0) continue;
    std::vector<double> z;
    for (int j = 270 - 16; j <= 270 + 16; ++j) {
      double th = (-135 + 0.5 * j) * 3.14159265358979 / 180;
      z.push_back(2.2 - log.lrf_down[k * 541 + j] * std::cos(th));
    }
    double mean = 0;
    for (double v : z) mean += v;
    mean /= double(z.size());
    double var = 0;
    for (double v : z) var += (v - mean) * (v - mean);
    sum[t] += std::sqrt(var / double(z.size()));
    n[t] += 1;
  }
  for (int t = 0; t < 4; ++t) ASSERT_GT(n[t], 0) << terrain_name(t);
  double rms[4];
  for (int t = 0; t < 4; ++t) rms[t] = sum[t] / n[t];
  EXPECT_LT(rms[kConcrete], rms[kGrass]);
  EXPECT_LT(rms[kAsphalt], rms[kGrass]);
  EXPECT_LT(rms[kAsphalt], rms[kGravel]);
}

TEST(DriveSim, TheFirstFourStretchesCoverAllTerrainsInPatchMultiples) {
  const DriveLog& log = short_drive();
  ASSERT_GE(log.stretches.size(), 4u);
  int seen = 0;
  for (int k = 0; k < 4; ++k) seen |= 1 << log.stretches[k].terrain;
  EXPECT_EQ(seen, 15);
  for (const Stretch& s : log.stretches) {
    EXPECT_DOUBLE_EQ(std::fmod(s.start_m, kPatchLength), 0.0);
    EXPECT_DOUBLE_EQ(std::fmod(s.end_m, kPatchLength), 0.0);
  }
}

// The nuisances change what the sensors record, not how the vehicle drives; the manifest says
// which were used.
TEST(DriveSim, NuisancesChangeTheSensorsNotTheDrive) {
  DriveSimConfig c;
  c.seed = 7;
  c.minutes = 0.25;
  c.nuisance.enabled = false;
  DriveLog clean = simulate_drive(c);
  const DriveLog& noisy = short_drive();
  EXPECT_EQ(clean.truth_s, noisy.truth_s);
  EXPECT_EQ(clean.gps_speed, noisy.gps_speed);
  EXPECT_EQ(clean.truth_terrain, noisy.truth_terrain);
  EXPECT_FALSE(clean.manifest()["nuisances"]["enabled"].get<bool>());
  EXPECT_TRUE(noisy.manifest()["nuisances"]["enabled"].get<bool>());
  EXPECT_EQ(noisy.manifest()["nuisances"]["roof_resonance"].get<double>(),
            NuisanceConfig{}.roof_resonance);
  // Engine and wind: the moving vehicle's accelerometer reads more.
  double extra = 0, n = 0;
  for (size_t i = 0; i < clean.accel.size(); ++i) {
    double d = double(noisy.accel[i]) - double(clean.accel[i]);
    extra += d * d;
    n += 1;
  }
  EXPECT_GT(std::sqrt(extra / n), 0.02);
  ASSERT_EQ(clean.camera.size(), noisy.camera.size());
  EXPECT_NE(clean.camera, noisy.camera);
  EXPECT_NE(clean.lrf_fwd, noisy.lrf_fwd);
}

TEST(DriveSim, BadMinutesAreRejected) {
  DriveSimConfig c;
  c.minutes = 0;
  EXPECT_THROW(simulate_drive(c), std::invalid_argument);
  c.minutes = NAN;
  EXPECT_THROW(simulate_drive(c), std::invalid_argument);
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

TEST(DriveCli, SimulateDriveWritesADirectoryThatReadsBack) {
  std::string dir = test::temp_dir("fusion_cli_sim");
  auto r = test::run_vkterrain("simulate drive --seed 4 --minutes 0.1 --json --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["seed"], 4);
  EXPECT_GT(j["camera_frames"].get<int>(), 150);
  EXPECT_TRUE(fs::exists(fs::path(dir) / "camera" / "000000.png"));
  DriveLog log = read_drive(dir);
  EXPECT_EQ(log.seed, 4u);
}

TEST(DriveCli, NoNuisancesIsRecordedInTheManifest) {
  std::string dir = test::temp_dir("fusion_cli_clean");
  auto r = test::run_vkterrain(
      "simulate drive --seed 4 --minutes 0.05 --no-png --no-nuisances --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  DriveLog log = read_drive(dir);
  EXPECT_FALSE(log.nuisances["enabled"].get<bool>());
}

TEST(DriveCli, BadArgumentsGetOneLine) {
  std::string dir = test::temp_dir("fusion_cli_bad");
  auto r = test::run_vkterrain("simulate drive --minutes -3 --out " + dir);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(test::lines(r.err).size(), 1u) << r.err;
  r = test::run_vkterrain("simulate drive --bogus --out " + dir);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(test::lines(r.err).size(), 1u) << r.err;
}

}  // namespace
}  // namespace vkt::fusion

namespace vkt::fusion {
namespace {

TEST(FuseCli, RunsOnAShortDriveAndWritesTableJsonLabelsAndPicture) {
  std::string dir = test::temp_dir("fusion_fuse_drive"), out = test::temp_dir("fusion_fuse_out");
  auto r = test::run_vkterrain("simulate drive --seed 2 --minutes 0.6 --no-png --out " + dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run_vkterrain("fuse --drive " + dir + " --train-fraction 0.3 --json --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  for (const char* s : {"accelerometer", "camera", "lrf1", "lrf2", "fused"}) {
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
  EXPECT_EQ(shape[0], 6u);
  EXPECT_EQ(j["train_split"], "run");
  EXPECT_EQ(j["sensor_weights"], "reliability");  // the default: w_s of each sensor's CV score
  for (const char* s : {"accelerometer", "camera", "lrf1", "lrf2"}) {
    const auto& m = j["sensors"][s];
    EXPECT_NEAR(m["weight"].get<double>(), reliability_weight(m["cv_score"].get<double>()), 1e-12)
        << s;
    for (int l = 0; l < 4; ++l)
      EXPECT_EQ(m["label_weight"][l].get<double>(), m["weight"].get<double>()) << s;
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
  {  // Per class (an option): the log-odds weight of the precision of the label given.
    auto rc = test::run_vkterrain("fuse --drive " + dir +
                                  " --sensor-weights class-precision --json --out " + out);
    ASSERT_EQ(rc.exit_code, 0) << rc.err;
    auto jc = nlohmann::json::parse(rc.out);
    EXPECT_EQ(jc["sensor_weights"], "class-precision");
    const auto& m = jc["sensors"]["lrf2"];
    for (int l = 0; l < 4; ++l) {
      double right = m["cv_confusion"][l][l].get<double>(), col = 0;
      for (int t = 0; t < 4; ++t) col += m["cv_confusion"][t][l].get<double>();
      double expect = col > 0 ? reliability_weight(right / col) : m["weight"].get<double>();
      EXPECT_NEAR(m["label_weight"][l].get<double>(), expect, 1e-12) << l;
    }
  }
  for (const char* s :
       {"accelerometer", "camera", "lrf1", "lrf2"}) {  // C and gamma from the grid search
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
  EXPECT_EQ(shape[0], 4u);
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
