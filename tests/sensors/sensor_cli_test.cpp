// SPDX-License-Identifier: Apache-2.0
// classify's --sensor (issue 28 item 1) on the command line: what --json reports, bad values.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "host/io/npy.h"
#include "host/io/point_cloud.h"
#include "host/sensors/sensor_table.h"
#include "host/sim/scan_sim.h"
#include "tests/support/vk_test.h"

namespace vkt {
namespace {

namespace fs = std::filesystem;

// One small simulated HDL-64E S2 scan, made once per process.
const std::string& scan_dir() {
  static const std::string dir = [] {
    std::string d = test::temp_dir("sensors_cli_scan");
    sim::ScanSimOptions o;
    o.seed = 4;
    o.grid.size_m = 40.0f;
    sim::write_simulated_scan(d, sim::simulate_scan(o));
    return d;
  }();
  return dir;
}

TEST(SensorCli, AutoTellsTheSimulatedHdl64e) {
  std::string out = test::temp_dir("sensors_cli_auto");
  auto r =
      test::run_vkterrain("classify " + scan_dir() +
                          "/scan.bin --grid-size 40 --sweeps 5 --backend cpu --json --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto s = nlohmann::json::parse(r.out)["sensor"];
  EXPECT_EQ(s["source"], "detected");
  EXPECT_EQ(s["name"], "hdl64e-s2") << s.dump();
  EXPECT_EQ(s["method"], "elevation histogram");
  EXPECT_TRUE(s["matched"].get<bool>());
  EXPECT_NEAR(s["elevation_min_deg"].get<double>(), -24.85, 0.3) << s.dump();
}

TEST(SensorCli, AGivenSensorIsReportedAsGiven) {
  std::string out = test::temp_dir("sensors_cli_given");
  auto r = test::run_vkterrain("classify " + scan_dir() +
                               "/scan.bin --grid-size 40 --sweeps 5 --backend cpu --sensor vlp16 "
                               "--json --out " +
                               out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto s = nlohmann::json::parse(r.out)["sensor"];
  EXPECT_EQ(s["source"], "given");
  EXPECT_EQ(s["name"], "vlp16");
}

TEST(SensorCli, ManyScansCountTheirSensors) {
  std::string in = test::temp_dir("sensors_cli_many"), out = test::temp_dir("sensors_cli_many_out");
  fs::copy_file(scan_dir() + "/scan.bin", in + "/a.bin");
  fs::copy_file(scan_dir() + "/scan.bin", in + "/b.bin");
  auto r = test::run_vkterrain("classify " + in +
                               " --grid-size 40 --sweeps 5 --backend cpu --json --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["sensors"], (nlohmann::json{{"hdl64e-s2", 2}}));
  ASSERT_EQ(j["ground_planes"].size(), 2u);
  EXPECT_EQ(j["ground_planes"][0]["scan"], "a");
}

TEST(SensorCli, AnUnknownSensorIsOneErrorLineAndExitTwo) {
  auto r = test::run_vkterrain("classify " + scan_dir() + "/scan.bin --sensor hdl-64 --out " +
                               test::temp_dir("sensors_cli_bad"));
  EXPECT_EQ(r.exit_code, 2);
  auto l = test::lines(r.err);
  ASSERT_EQ(l.size(), 1u) << r.err;
  EXPECT_EQ(l[0].rfind("vkterrain: error: --sensor", 0), 0u) << l[0];
}

// An Ouster OS1-64 scan as its driver organises it: 64 rows (beams) x `cols` columns of x, y, z,
// intensity, over flat ground 1.3 m down, with a wall 15 m away for the upward beams; every
// fifth shot of the upper half is a no-return (0, 0, 0). Returns the no-returns written.
size_t write_organised_os1(const std::string& path, size_t cols) {
  const sensors::SensorSpec& os1 = *sensors::find_sensor("os1-64");
  std::vector<float> v(64 * cols * 4, 0.0f);
  size_t empty = 0;
  for (size_t r = 0; r < 64; ++r) {
    float e = os1.elevations_deg[63 - r] * 0.017453293f;  // row 0 is the top beam
    for (size_t c = 0; c < cols; ++c) {
      float az = 6.2831853f * float(c) / float(cols);
      float range = e < -0.02f ? std::min(1.3f / std::sin(-e), 60.0f) : 15.0f / std::cos(e);
      if (r < 32 && c % 5 == 0) {
        ++empty;
        continue;
      }
      float* p = &v[(r * cols + c) * 4];
      p[0] = range * std::cos(e) * std::cos(az);
      p[1] = range * std::cos(e) * std::sin(az);
      p[2] = range * std::sin(e);
      p[3] = 50.0f;
    }
  }
  io::write_npy<float>(path, v, {64, cols, 4});
  return empty;
}

TEST(SensorCli, ClassifyDropsNoReturnsAndTellsTheOrganisedOuster) {
  std::string dir = test::temp_dir("sensors_cli_os1");
  size_t empty = write_organised_os1(dir + "/os1.npy", 512);
  auto r = test::run_vkterrain("classify " + dir +
                               "/os1.npy --grid-size 40 --sweeps 5 --backend cpu --json --out " +
                               dir + "/o");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["dropped"], empty);
  EXPECT_EQ(j["points"], 64 * 512 - empty);
  EXPECT_EQ(j["sensor"]["method"], "ring field");
  EXPECT_EQ(j["sensor"]["name"], "os1-64") << j["sensor"].dump();
  EXPECT_EQ(j["sensor"]["beams"], 64);
}

TEST(SensorCli, ConvertKeepsTheRingsInPcdAndSaysWhatABinLoses) {
  std::string dir = test::temp_dir("sensors_cli_convert");
  size_t empty = write_organised_os1(dir + "/os1.npy", 64);
  auto pcd = test::run_vkterrain("convert " + dir + "/os1.npy " + dir + "/os1.pcd --json");
  ASSERT_EQ(pcd.exit_code, 0) << pcd.err;
  EXPECT_EQ(nlohmann::json::parse(pcd.out)["dropped"], empty);
  io::Scan back = io::read_scan(dir + "/os1.pcd");
  EXPECT_EQ(back.points.size(), 64 * 64 - empty);
  ASSERT_EQ(back.ring.size(), back.points.size());
  EXPECT_EQ(back.ring.front(), 0);
  EXPECT_EQ(back.ring.back(), 63);
  auto bin = test::run_vkterrain("convert " + dir + "/os1.pcd " + dir + "/os1.bin");
  ASSERT_EQ(bin.exit_code, 0) << bin.err;
  EXPECT_NE(bin.err.find("fields ring are not kept"), std::string::npos) << bin.err;
  EXPECT_EQ(io::read_scan(dir + "/os1.bin").points.size(), back.points.size());
}

// Remission at read time (host/io/remission.h): the simulated scan with its remission as
// k / 255 in a KITTI .bin, as k in a Velodyne-style 0..255 PCD, and as an Ouster PCD whose
// intensity is photon counts and whose reflectivity is k: all three classify alike, and --json
// says what was done with each.
TEST(SensorCli, RemissionOfEverySensorScaleClassifiesAlike) {
  const std::string dir = test::temp_dir("sensors_cli_remission");
  io::Scan kitti;
  kitti.points = io::read_point_cloud(scan_dir() + "/scan.bin");
  io::Scan velodyne = kitti, ouster = kitti;
  for (size_t i = 0; i < kitti.points.size(); ++i) {
    float k = std::round(std::clamp(kitti.points[i].intensity, 0.0f, 1.0f) * 255.0f);
    kitti.points[i].intensity = k / 255.0f;
    velodyne.points[i].intensity = k;
    ouster.points[i].intensity = 700.0f + 3.0f * k;  // signal photons: not the remission
    ouster.reflectivity.push_back(k);
  }
  io::write_point_cloud(dir + "/kitti.bin", kitti.points);
  io::write_scan(dir + "/velodyne.pcd", velodyne);
  io::write_scan(dir + "/ouster.pcd", ouster);
  const std::string want[3][3] = {{"kitti.bin", "intensity", "0-1"},
                                  {"velodyne.pcd", "intensity", "0-255"},
                                  {"ouster.pcd", "reflectivity", "0-255"}};
  for (const auto& w : want) {
    auto r = test::run_vkterrain("classify " + dir + "/" + w[0] +
                                 " --grid-size 40 --sweeps 5 --backend cpu --json --out " + dir +
                                 "/" + w[0] + ".o");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["remission_scale"]["source"], w[1]) << w[0];
    EXPECT_EQ(j["remission_scale"]["input"], w[2]) << w[0];
    EXPECT_EQ(j["remission_terms"], "used") << w[0];
  }
  auto labels = [&](const std::string& f) {
    std::ifstream in(dir + "/" + f + ".o/labels.npy", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  ASSERT_FALSE(labels("kitti.bin").empty());
  EXPECT_EQ(labels("velodyne.pcd"), labels("kitti.bin"));
  EXPECT_EQ(labels("ouster.pcd"), labels("kitti.bin"));
  // Many scans count the scales.
  auto m = test::run_vkterrain("classify " + dir + "/kitti.bin " + dir + "/velodyne.pcd " + dir +
                               "/ouster.pcd --grid-size 40 --sweeps 5 --backend cpu --json --out " +
                               dir + "/many");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  auto jm = nlohmann::json::parse(m.out);
  EXPECT_EQ(jm["remission_scales"]["intensity 0-1"], 1) << jm["remission_scales"].dump();
  EXPECT_EQ(jm["remission_scales"]["intensity 0-255"], 1);
  EXPECT_EQ(jm["remission_scales"]["reflectivity 0-255"], 1);
}

TEST(SensorCli, BadScanLayoutsAreOneErrorLine) {
  std::string dir = test::temp_dir("sensors_cli_bad_layout");
  std::vector<float> tall(2048 * 2 * 3, 1.0f);
  io::write_npy<float>(dir + "/tall.npy", tall, {2048, 2, 3});
  io::write_point_cloud(dir + "/none.bin", io::PointCloud{{0, 0, 0, 0}, {0, 0, 0, 0}});
  for (const auto& [file, needle] : {std::pair<std::string, std::string>{"tall.npy", "transposed"},
                                     {"none.bin", "no returns"}}) {
    for (const char* cmd : {"classify ", "convert "}) {
      std::string args = std::string(cmd) + dir + "/" + file + " " +
                         (cmd[1] == 'l' ? "--backend cpu --out " + dir + "/o" : dir + "/o.pcd");
      auto r = test::run_vkterrain(args);
      EXPECT_EQ(r.exit_code, 1) << args;
      auto l = test::lines(r.err);
      ASSERT_EQ(l.size(), 1u) << args << "\n" << r.err;
      EXPECT_EQ(l[0].rfind("vkterrain: error: " + dir + "/" + file, 0), 0u) << l[0];
      EXPECT_NE(l[0].find(needle), std::string::npos) << l[0];
    }
  }
}

// classify's ground_plane (issue 28 item 2): estimated per scan, or given.
TEST(SensorCli, GroundPlaneEstimatedOrGiven) {
  std::string out = test::temp_dir("sensors_cli_plane");
  const std::string run =
      "classify " + scan_dir() + "/scan.bin --grid-size 40 --sweeps 5 --backend cpu --json ";
  auto r = test::run_vkterrain(run + "--out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto g = nlohmann::json::parse(r.out)["ground_plane"];
  EXPECT_EQ(g["height_source"], "estimated");
  EXPECT_TRUE(g["found"].get<bool>());
  EXPECT_NEAR(g["height_m"].get<double>(), 2.0, 0.3) << g.dump();  // rural: the local plane
  auto given = test::run_vkterrain(run + "--sensor-height 1.5 --sensor-tilt 1,-2 --out " + out);
  ASSERT_EQ(given.exit_code, 0) << given.err;
  g = nlohmann::json::parse(given.out)["ground_plane"];
  EXPECT_EQ(g["height_source"], "given");
  EXPECT_EQ(g["tilt_source"], "given");
  EXPECT_EQ(g["height_m"], 1.5);
  EXPECT_EQ(g["roll_deg"], 1.0);
  EXPECT_EQ(g["pitch_deg"], -2.0);
  for (const char* bad : {"--sensor-height nan", "--sensor-height 0", "--sensor-tilt 1",
                          "--sensor-tilt 1,2,3", "--sensor-tilt 1,nan", "--sensor-tilt 90,0"}) {
    auto b = test::run_vkterrain(run + bad + " --out " + out);
    EXPECT_EQ(b.exit_code, 2) << bad;
    auto l = test::lines(b.err);
    ASSERT_EQ(l.size(), 1u) << bad << "\n" << b.err;
    EXPECT_EQ(l[0].rfind("vkterrain: error: --sensor-", 0), 0u) << l[0];
  }
}

// train --ground-window W: the model carries W ("ground_window_m") and classify bins with it,
// so the features it scores are the ones it learned (before, classify used 1.5 m whatever the
// model was trained with). Bad values in a model file are one error line.
TEST(SensorCli, TheGroundWindowTravelsWithTheModel) {
  const std::string out = test::temp_dir("sensors_cli_window");
  auto t = test::run_vkterrain("train --scans " + scan_dir() +
                               " --grid-size 40 --backend cpu --recipe relative --ground-window "
                               "3 --out " +
                               out + "/w3.json");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  std::ifstream in(out + "/w3.json");
  nlohmann::json m = nlohmann::json::parse(in);
  EXPECT_EQ(m["ground_window_m"], 3.0);
  nlohmann::json plain = m;
  plain.erase("ground_window_m");
  std::ofstream(out + "/w_default.json") << plain.dump();
  auto run = [&](const std::string& model, const std::string& dir) {
    return test::run_vkterrain("classify " + scan_dir() + "/scan.bin --model " + model +
                               " --grid-size 40 --sweeps 5 --backend cpu --out " + dir);
  };
  ASSERT_EQ(run(out + "/w3.json", out + "/a").exit_code, 0);
  ASSERT_EQ(run(out + "/w_default.json", out + "/b").exit_code, 0);
  auto bytes = [](const std::string& f) {
    std::ifstream i(f, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(i), {});
  };
  EXPECT_NE(bytes(out + "/a/labels.npy"), bytes(out + "/b/labels.npy"));
  // The default window writes no key: every model trained before reads as it did.
  auto d = test::run_vkterrain("train --scans " + scan_dir() +
                               " --grid-size 40 --backend cpu --recipe relative --out " + out +
                               "/d.json");
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_EQ(bytes(out + "/d.json").find("ground_window_m"), std::string::npos);
  for (const char* bad : {"-1", "25", "\"wide\""}) {
    std::string text = bytes(out + "/w3.json");
    const size_t at = text.find("\"ground_window_m\": 3.0");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, 22, std::string("\"ground_window_m\": ") + bad);
    std::ofstream(out + "/bad.json") << text;
    auto b = run(out + "/bad.json", out + "/c");
    EXPECT_NE(b.exit_code, 0) << bad;
    auto l = test::lines(b.err);
    ASSERT_EQ(l.size(), 1u) << bad << "\n" << b.err;
    EXPECT_NE(l[0].find("ground_window_m"), std::string::npos) << l[0];
  }
}

// simulate scan --sensor --height (issue 28 item 5): the JSON names them, the scan has the
// sensor's shots, and classify tells the sensor back.
TEST(SensorCli, SimulateScanPerSensorAndHeight) {
  std::string dir = test::temp_dir("sensors_cli_sim");
  auto r = test::run_vkterrain(
      "simulate scan --scene forest --seed 2 --grid-size 40 --sensor "
      "vlp32c --height 0.9 --azimuth-steps 600 --json --out " +
      dir);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["sensor"], "vlp32c");
  EXPECT_NEAR(j["sensor_height_m"].get<double>(), 0.9, 1e-6);
  EXPECT_EQ(j["shots"], 600 * 32);
  auto c = test::run_vkterrain("classify " + dir +
                               "/scan.bin --grid-size 40 --sweeps 5 --backend cpu --json --out " +
                               dir + "/o");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(nlohmann::json::parse(c.out)["sensor"]["name"], "vlp32c");
  for (const char* bad : {"--sensor vlp99", "--height nan", "--max-range 500"}) {
    auto b = test::run_vkterrain(std::string("simulate scan ") + bad + " --out " + dir + "/b");
    EXPECT_NE(b.exit_code, 0) << bad;
    auto l = test::lines(b.err);
    ASSERT_EQ(l.size(), 1u) << bad << "\n" << b.err;
    EXPECT_EQ(l[0].rfind("vkterrain: error: ", 0), 0u) << l[0];
  }
}

}  // namespace
}  // namespace vkt

namespace vkt {
namespace {

// train and bench scans take --sensor, --sensor-height, --sensor-tilt (issue 28 item 3): a model
// trained with them is of the ground frame ("heights": "ground", the default; --heights sensor
// keeps the sensor frame), classify then levels each scan with it and says so; bad values are
// one error line and exit 2 on each command.
TEST(SensorCli, TrainAndBenchTakeTheSensorFlags) {
  const std::string out = test::temp_dir("sensors_cli_train");
  const std::string train = "train --scans " + scan_dir() +
                            " --grid-size 40 --recipe terrain --backend cpu --json --out ";
  auto t = test::run_vkterrain(train + out + "/m.json --sensor hdl64e-s2");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  auto tj = nlohmann::json::parse(t.out);
  EXPECT_EQ(tj["heights"], "ground");
  ASSERT_EQ(tj["scan_frames"].size(), 1u);
  EXPECT_EQ(tj["scan_frames"][0]["sensor"], "hdl64e-s2");
  EXPECT_NEAR(tj["scan_frames"][0]["height_m"].get<double>(), 2.0, 0.3);
  auto c = test::run_vkterrain("classify " + scan_dir() + "/scan.bin --model " + out +
                               "/m.json --grid-size 40 --sweeps 5 --backend cpu --json --out " +
                               out + "/c");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_TRUE(nlohmann::json::parse(c.out)["levelled"].get<bool>());
  auto s = test::run_vkterrain(train + out + "/s.json --heights sensor");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_FALSE(nlohmann::json::parse(s.out).contains("heights"));
  auto cs = test::run_vkterrain("classify " + scan_dir() + "/scan.bin --model " + out +
                                "/s.json --grid-size 40 --sweeps 5 --backend cpu --json --out " +
                                out + "/cs");
  ASSERT_EQ(cs.exit_code, 0) << cs.err;
  EXPECT_FALSE(nlohmann::json::parse(cs.out)["levelled"].get<bool>());
  auto b = test::run_vkterrain("bench scans " + scan_dir() +
                               "/scan.bin --grid-size 40 --sweeps 5 --repeat 2 --backend cpu "
                               "--json --sensor-height 1.9 --sensor-tilt 0.5,0.5");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  auto bj = nlohmann::json::parse(b.out);
  EXPECT_GE(bj["sensor_frame_ms"]["median"].get<double>(), 0.0);
  EXPECT_LT(bj["sensor_frame_share"]["median"].get<double>(), 1.0);
  const std::string bench = "bench scans " + scan_dir() + "/scan.bin --backend cpu --repeat 1 ";
  for (const std::string& cmd : {train + out + "/x.json ", bench}) {
    for (const char* bad : {"--sensor vlp99", "--sensor-height -1", "--sensor-tilt 1",
                            "--sensor-tilt 0,91", "--heights level"}) {
      if (cmd == bench && std::string(bad) == "--heights level") continue;
      auto r = test::run_vkterrain(cmd + bad);
      EXPECT_EQ(r.exit_code, 2) << cmd << bad;
      auto l = test::lines(r.err);
      ASSERT_EQ(l.size(), 1u) << cmd << bad << "\n" << r.err;
      EXPECT_EQ(l[0].rfind("vkterrain: error: --", 0), 0u) << l[0];
    }
  }
}

}  // namespace
}  // namespace vkt
