// classify's --sensor (issue 28 item 1) on the command line: what --json reports, bad values.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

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
  EXPECT_EQ(nlohmann::json::parse(r.out)["sensors"], (nlohmann::json{{"hdl64e-s2", 2}}));
}

TEST(SensorCli, AnUnknownSensorIsOneErrorLineAndExitTwo) {
  auto r = test::run_vkterrain("classify " + scan_dir() + "/scan.bin --sensor hdl-64 --out " +
                               test::temp_dir("sensors_cli_bad"));
  EXPECT_EQ(r.exit_code, 2);
  auto l = test::lines(r.err);
  ASSERT_EQ(l.size(), 1u) << r.err;
  EXPECT_EQ(l[0].rfind("vkterrain: error: --sensor", 0), 0u) << l[0];
}

}  // namespace
}  // namespace vkt
