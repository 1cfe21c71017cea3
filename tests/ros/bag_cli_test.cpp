// SPDX-License-Identifier: Apache-2.0
// The CLI's bag input and output (ros/bag/bag_io.h): `convert DIR OUT.bag`, then `classify
// BAG --topic T` gives the labels `classify DIR` gives, and every bad input is one error line
// and a non-zero exit (a truncated bag, a file that is no bag, no or a wrong --topic, --topic
// without a bag, a bad --rate). Where vkterrain was built without ROS 1, a bag is refused in one
// line naming setup.sh --ros. Simulated scans: no ../shared needed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ros/bag/bag_io.h"
#include "tests/support/vk_test.h"

namespace vkt::ros {
namespace {
namespace fs = std::filesystem;
using test::run_vkterrain;

std::string read_all(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

// A folder of three simulated scans, 000000.bin .. 000002.bin.
std::string scan_folder(const std::string& dir) {
  const fs::path scans = fs::path(dir) / "scans";
  fs::create_directories(scans);
  for (int k = 0; k < 3; ++k) {
    const std::string sim = dir + "/sim" + std::to_string(k);
    auto r = run_vkterrain("simulate scan --seed " + std::to_string(k + 1) + " --out " + sim);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    fs::copy_file(sim + "/scan.bin", scans / ("00000" + std::to_string(k) + ".bin"));
  }
  return scans.string();
}

// One line "vkterrain: error: ..." holding `what`, and the exit code.
void expect_error(const test::CommandResult& r, int code, const std::string& what) {
  EXPECT_EQ(r.exit_code, code) << r.err;
  EXPECT_EQ(test::lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("vkterrain: error: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
}

TEST(BagCli, WithoutRosABagIsRefusedInOneLine) {
  if (bag_support()) GTEST_SKIP() << "built with ROS 1: the bag cases below run instead";
  const std::string dir = test::temp_dir("bag_none");
  const std::string scans = scan_folder(dir);
  expect_error(run_vkterrain("convert " + scans + " " + dir + "/s.bag"), 1, "setup.sh --ros");
  std::ofstream(dir + "/x.bag") << "not a bag";
  expect_error(run_vkterrain("classify " + dir + "/x.bag --topic /c --out " + dir + "/o"), 2,
               "setup.sh --ros");
}

TEST(BagCli, ConvertThenClassifyEqualsTheFolder) {
  if (!bag_support()) GTEST_SKIP() << "built without ROS 1 (bash tools/setup.sh --ros)";
  const std::string dir = test::temp_dir("bag_roundtrip");
  const std::string scans = scan_folder(dir), bag = dir + "/scans.bag";
  auto r = run_vkterrain("convert " + scans + " " + bag + " --topic /lidar --rate 5 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["scans"], 3);
  EXPECT_EQ(j["topic"], "/lidar");
  r = run_vkterrain("classify " + bag + " --topic /lidar --out " + dir + "/from-bag --backend cpu");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_vkterrain("classify " + scans + " --out " + dir + "/from-dir --backend cpu");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* stem : {"000000", "000001", "000002"}) {
    const std::string a = read_all(fs::path(dir) / "from-bag" / stem / "labels.npy");
    ASSERT_FALSE(a.empty()) << stem;
    EXPECT_EQ(a, read_all(fs::path(dir) / "from-dir" / stem / "labels.npy")) << stem;
  }
}

TEST(BagCli, BadBagsAndFlagsAreOneErrorLine) {
  if (!bag_support()) GTEST_SKIP() << "built without ROS 1 (bash tools/setup.sh --ros)";
  const std::string dir = test::temp_dir("bag_bad");
  const std::string scans = scan_folder(dir), bag = dir + "/scans.bag",
                    out = " --out " + dir + "/o";
  ASSERT_EQ(run_vkterrain("convert " + scans + " " + bag).exit_code, 0);
  expect_error(run_vkterrain("classify " + bag + out), 2,
               "a bag needs --topic (its PointCloud2 topics: /velodyne_points)");
  expect_error(run_vkterrain("classify " + bag + " --topic /nothing" + out), 2,
               "no messages on topic /nothing");
  expect_error(run_vkterrain("classify " + scans + " --topic /velodyne_points" + out), 2,
               "--topic is for a ROS bag input");
  expect_error(run_vkterrain("convert " + scans + " " + dir + "/r.bag --rate 0"), 2, "--rate");
  // A file that is no bag, and a bag cut short (its index is at the end: unreadable).
  std::ofstream(dir + "/text.bag") << "#ROSBAG V2.0\nnot really";
  auto r = run_vkterrain("classify " + dir + "/text.bag --topic /velodyne_points" + out);
  expect_error(r, 2, dir + "/text.bag");
  const std::string whole = read_all(bag);
  std::ofstream(dir + "/cut.bag", std::ios::binary) << whole.substr(0, whole.size() / 2);
  r = run_vkterrain("classify " + dir + "/cut.bag --topic /velodyne_points" + out);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_LT(r.exit_code, 128) << "a crash: " << r.err;
  EXPECT_NE(r.err.find(dir + "/cut.bag"), std::string::npos) << r.err;
  expect_error(run_vkterrain("convert " + scans + " " + dir + "/no/such/dir/x.bag"), 1, "x.bag");
}

// A sequence folder's poses go into the bag as /tf, and `classify BAG --temporal` reads them
// through tf2: on a simulated drive the labels equal `classify SEQ --temporal`'s but for at
// most 0.1 % of the cells (a quaternion carries only the rotation part of poses.txt's 10-digit
// matrices: ros/README.md; 0 of 3 x 40,000 here, 1 of 10 x 40,000 in the graph test). A bag
// without /tf, a frame the bag lacks, --poses with a bag, --odom-frame without --temporal and a
// pose file of the wrong length are one error line each.
TEST(BagCli, TemporalPosesFromTheBagsTfAndTheirErrors) {
  if (!bag_support()) GTEST_SKIP() << "built without ROS 1 (bash tools/setup.sh --ros)";
  const std::string dir = test::temp_dir("bag_temporal");
  const std::string drive = dir + "/drive", bag = dir + "/drive.bag",
                    topic = " --topic /velodyne_points";
  ASSERT_EQ(run_vkterrain("simulate scans --frames 3 --out " + drive).exit_code, 0);
  auto r = run_vkterrain("convert " + drive + " " + bag + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["tf"], true);
  r = run_vkterrain("classify " + bag + topic + " --temporal --backend cpu --out " + dir + "/b");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_vkterrain("classify " + drive + " --temporal --backend cpu --out " + dir + "/s");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  size_t differ = 0, cells = 0;
  for (const char* stem : {"000000", "000001", "000002"}) {
    const std::string a = read_all(fs::path(dir) / "b" / stem / "labels.npy");
    const std::string b = read_all(fs::path(dir) / "s" / stem / "labels.npy");
    ASSERT_FALSE(a.empty()) << stem;
    ASSERT_EQ(a.size(), b.size()) << stem;  // the same header: the same grid
    for (size_t i = 0; i < a.size(); ++i) differ += a[i] != b[i];
    cells += a.size();
  }
  EXPECT_LE(differ, cells / 1000) << differ << " of " << cells << " cells differ";
  const std::string out = " --out " + dir + "/o";
  const std::string plain = scan_folder(dir), plain_bag = dir + "/plain.bag";
  r = run_vkterrain("convert " + plain + " " + plain_bag + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["tf"], false);
  expect_error(run_vkterrain("classify " + plain_bag + topic + " --temporal" + out), 1,
               "message 0: no pose odom -> velodyne at 1000000000.000000 (0 /tf messages");
  expect_error(run_vkterrain("classify " + bag + topic + " --temporal --odom-frame map" + out), 1,
               "no pose map -> velodyne");
  expect_error(run_vkterrain("classify " + bag + topic + " --temporal --poses x.txt" + out), 1,
               "--poses: a bag's poses come from its /tf");
  expect_error(run_vkterrain("classify " + bag + topic + " --odom-frame map" + out), 2,
               "--odom-frame is for --temporal with a bag");
  std::ofstream(dir + "/two.txt") << "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n";
  expect_error(run_vkterrain("convert " + drive + " " + dir + "/x.bag --poses " + dir + "/two.txt"),
               1, "2 poses for 3 scans");
}

}  // namespace
}  // namespace vkt::ros
