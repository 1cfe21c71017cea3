// SPDX-License-Identifier: Apache-2.0
// The drive simulator: determinism per seed, sensor rates and shapes, speeds per terrain as
// 001 Sec. 4.2, terrain signatures in the data, `vkterrain simulate drive` and its bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "host/io/npy.h"
#include "host/sim/drive_road.h"
#include "host/sim/drive_sim.h"
#include "tests/support/vk_test.h"

namespace vkt::sim {
namespace {

using fusion::DriveLog;
using fusion::kAsphalt;
using fusion::kConcrete;
using fusion::kGrass;
using fusion::kGravel;
using fusion::kPatchLength;
using fusion::read_drive;
using fusion::Stretch;
using fusion::terrain_at;
using fusion::terrain_name;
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
  // The balanced route (DriveSimConfig::balanced_route): every 4 stretches from the start hold
  // each terrain once, never one terrain twice in a row.
  const drive::Road road = drive::plan_road(7, 3000.0, NuisanceConfig{});
  ASSERT_GE(road.stretches.size(), 20u);
  for (size_t a = 0; a + 4 <= road.stretches.size(); a += 4) {
    int block = 0;
    for (size_t k = a; k < a + 4; ++k) block |= 1 << road.stretches[k].terrain;
    EXPECT_EQ(block, 15) << "stretches " << a << "-" << a + 3;
  }
  for (size_t k = 1; k < road.stretches.size(); ++k)
    EXPECT_NE(road.stretches[k].terrain, road.stretches[k - 1].terrain) << k;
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
  // Sunlight on the downward scanner's spots: more range noise than the clean 1 mm.
  ASSERT_EQ(clean.lrf_down.size(), noisy.lrf_down.size());
  double sun = 0, m = 0;
  for (size_t i = 0; i < clean.lrf_down.size(); ++i) {
    if (clean.lrf_down[i] <= 0 || clean.lrf_down[i] > 3.0f) continue;  // road beams only
    double d = double(noisy.lrf_down[i]) - double(clean.lrf_down[i]);
    sun += d * d;
    m += 1;
  }
  EXPECT_GT(std::sqrt(sun / m), 0.001);
}

TEST(DriveSim, NuisanceLevelsAreSetByNameWithClearErrors) {
  NuisanceConfig n;
  set_nuisance(n, "down_sun_noise_m=0.002");
  EXPECT_EQ(n.down_sun_noise_m, 0.002);
  set_nuisance(n, "enabled=0");
  EXPECT_FALSE(n.enabled);
  const nlohmann::json fields = to_json(NuisanceConfig{});
  for (const auto& f : fields.items())  // every field can be set
    EXPECT_NO_THROW(set_nuisance(n, f.key() + "=1")) << f.key();
  EXPECT_THROW(set_nuisance(n, "roof=1"), std::invalid_argument);
  EXPECT_THROW(set_nuisance(n, "roof_resonance"), std::invalid_argument);
  EXPECT_THROW(set_nuisance(n, "roof_resonance=-1"), std::invalid_argument);
  EXPECT_THROW(set_nuisance(n, "roof_resonance=x"), std::invalid_argument);
  EXPECT_THROW(set_nuisance(n, "enabled=2"), std::invalid_argument);
}

TEST(DriveSim, BadMinutesAreRejected) {
  DriveSimConfig c;
  c.minutes = 0;
  EXPECT_THROW(simulate_drive(c), std::invalid_argument);
  c.minutes = NAN;
  EXPECT_THROW(simulate_drive(c), std::invalid_argument);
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
  r = test::run_vkterrain("simulate drive --minutes 0.05 --nuisance roof=1 --out " + dir);
  EXPECT_NE(r.exit_code, 0);
  ASSERT_EQ(test::lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("roof: unknown (known: "), std::string::npos) << r.err;
}

}  // namespace
}  // namespace vkt::sim
