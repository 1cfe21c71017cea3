// SPDX-License-Identifier: Apache-2.0
// `classify --temporal`, `--poses`, `--map-out`, `bench scans --temporal` and `simulate scans`
// as a user runs them: outputs, the sequence folder and pose file agreeing, and one clear error
// line with a non-zero exit for every bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "host/io/npy.h"
#include "tests/support/vk_test.h"

namespace vkt {
namespace {

namespace fs = std::filesystem;

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// One simulated drive for the whole binary (3 frames, 512 shots a beam: small and quick).
const std::string& drive() {
  static const std::string dir = [] {
    std::string d = test::temp_dir("cli_drive");
    auto r = test::run_vkterrain(
        "simulate scans --scene rural --frames 3 --azimuth-steps 512 "
        "--out " +
        d);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return d;
  }();
  return dir;
}

void expect_one_error(const test::CommandResult& r, int code, const std::string& part) {
  EXPECT_EQ(r.exit_code, code) << r.err;
  ASSERT_EQ(test::lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
}

TEST(TemporalCli, SequenceFolderAndPoseFileGiveTheSameLabels) {
  const std::string out = test::temp_dir("cli_temporal");
  auto a = test::run_vkterrain("classify " + drive() +
                               " --temporal --sweeps 10 --backend cpu "
                               "--map-out " +
                               out + "/map --out " + out + "/a --json");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const auto j = nlohmann::json::parse(a.out);
  EXPECT_TRUE(j.at("temporal").get<bool>());
  EXPECT_GT(j.at("fused_points").get<size_t>(), 0u);
  auto b = test::run_vkterrain("classify " + drive() +
                               "/velodyne --temporal --sweeps 10 "
                               "--backend vulkan --poses " +
                               drive() + "/sensor_poses.txt --out " + out + "/b");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  for (const char* f : {"000000", "000001", "000002"}) {
    const std::string la = read_all(out + "/a/" + f + "/labels.npy");
    EXPECT_FALSE(la.empty());
    EXPECT_EQ(la, read_all(out + "/b/" + f + "/labels.npy")) << f;
  }
  for (const char* f : {"labels.npy", "labels.png", "map.pgm", "map.yaml"})
    EXPECT_TRUE(fs::exists(out + "/map/" + f)) << f;
}

// --fused-out writes what the classifier was given: each scan's points, then the fused ones.
TEST(TemporalCli, FusedOutHoldsTheScanAndTheFusedPoints) {
  const std::string out = test::temp_dir("cli_fused_out");
  auto r = test::run_vkterrain("classify " + drive() +
                               " --temporal --temporal-fill-in sensor --sweeps 5 --backend cpu "
                               "--layers --map-out " +
                               out + "/map --fused-out " + out + "/f --out " + out + "/o --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  size_t written = 0;
  for (const char* f : {"000000", "000001", "000002"})
    written += fs::file_size(out + "/f/" + f + "/scan.bin") / 16;  // x y z intensity, float
  EXPECT_GT(j.at("fused_points").get<size_t>(), 0u);
  EXPECT_EQ(written, j.at("points").get<size_t>() + j.at("fused_points").get<size_t>());
  EXPECT_EQ(fs::file_size(out + "/f/000000/scan.bin") / 16,
            fs::file_size(drive() + "/velodyne/000000.bin") / 16);  // nothing before frame 0
  // --layers with --map-out: the layers of the drive map, of its labels' shape
  const io::NpyArray labels = io::read_npy(out + "/map/labels.npy");
  for (const char* f : {"ground_height.npy", "max_height.npy", "point_count.npy"}) {
    const io::NpyArray layer = io::read_npy(out + "/map/" + f);
    EXPECT_EQ(layer.shape, labels.shape) << f;
    EXPECT_EQ(layer.bytes.size(), 4 * labels.bytes.size()) << f;  // float32, int32
  }
}

// --carry-labels changes only cells without returns of the frame itself, and the CPU and Vulkan
// paths give the same labels with it.
TEST(TemporalCli, CarryLabelsChangesOnlyCellsWithoutOwnReturns) {
  const std::string out = test::temp_dir("cli_carry");
  const std::string common = " --temporal --sweeps 5 --layers --out " + out;
  auto plain = test::run_vkterrain("classify " + drive() + common + "/plain --backend cpu");
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  auto cpu =
      test::run_vkterrain("classify " + drive() + common + "/cpu --backend cpu --carry-labels");
  ASSERT_EQ(cpu.exit_code, 0) << cpu.err;
  auto gpu =
      test::run_vkterrain("classify " + drive() + common + "/gpu --backend vulkan --carry-labels");
  ASSERT_EQ(gpu.exit_code, 0) << gpu.err;
  size_t changed = 0;
  for (const char* f : {"000000", "000001", "000002"}) {
    const io::NpyArray a = io::read_npy(out + "/plain/" + f + "/labels.npy");
    const io::NpyArray b = io::read_npy(out + "/cpu/" + f + "/labels.npy");
    const io::NpyArray count = io::read_npy(out + "/plain/" + f + "/point_count.npy");
    ASSERT_EQ(a.bytes.size(), b.bytes.size());
    ASSERT_EQ(count.bytes.size(), 4 * a.bytes.size());  // int32 own returns per cell
    const auto* own = reinterpret_cast<const int32_t*>(count.bytes.data());
    for (size_t c = 0; c < a.bytes.size(); ++c) {
      if (a.bytes[c] == b.bytes[c]) continue;
      ++changed;
      EXPECT_EQ(own[c], 0) << f << " cell " << c;
    }
    EXPECT_EQ(read_all(out + "/cpu/" + f + "/labels.npy"),
              read_all(out + "/gpu/" + f + "/labels.npy"))
        << f;
  }
  EXPECT_GT(changed, 0u);  // the simulated drive has cells seen well once and then not at all
}

// --own-model: the CPU and Vulkan paths give the same labels with two class models, and the
// second model changes some cells (those with the scan's own returns).
TEST(TemporalCli, OwnModelSameLabelsOnBothPaths) {
  const std::string d = test::temp_dir("cli_own_model");
  const std::string common = " --temporal --model real --out " + d;
  auto one = test::run_vkterrain("classify " + drive() + common + "/one --backend cpu");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const std::string own = " --own-model sim --own-min 2";
  auto cpu = test::run_vkterrain("classify " + drive() + common + "/cpu --backend cpu" + own);
  ASSERT_EQ(cpu.exit_code, 0) << cpu.err;
  auto gpu = test::run_vkterrain("classify " + drive() + common + "/gpu --backend vulkan" + own);
  ASSERT_EQ(gpu.exit_code, 0) << gpu.err;
  bool changed = false;
  for (const auto& e : fs::directory_iterator(d + "/cpu")) {
    const std::string stem = e.path().filename().string();
    const std::string labels = read_all(e.path().string() + "/labels.npy");
    ASSERT_FALSE(labels.empty()) << stem;
    EXPECT_EQ(labels, read_all(d + "/gpu/" + stem + "/labels.npy")) << stem;
    changed = changed || labels != read_all(d + "/one/" + stem + "/labels.npy");
  }
  EXPECT_TRUE(changed);
}

TEST(TemporalCli, BenchScansTemporal) {
  auto r = test::run_vkterrain("bench scans " + drive() +
                               " --temporal --repeat 1 --sweeps 5 --backend cpu --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"fusion_ms\""), std::string::npos) << r.out;
}

TEST(TemporalCli, BadInput) {
  const std::string d = test::temp_dir("cli_temporal_bad");
  expect_one_error(test::run_vkterrain("classify " + drive() + " --poses x.txt --out " + d), 2,
                   "--poses, --map-out and --fused-out need --temporal");
  expect_one_error(test::run_vkterrain("bench scans " + drive() + " --poses x.txt"), 2,
                   "--poses needs --temporal");
  std::ofstream(d + "/two.txt") << "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 0\n";
  expect_one_error(test::run_vkterrain("classify " + drive() + " --temporal --poses " + d +
                                       "/two.txt --out " + d + "/o"),
                   1, d + "/two.txt: 2 poses for 3 scans");
  std::ofstream(d + "/bent.txt") << "1 0 0 0 0 1 0 0 0 0 1 0\n2 0 0 0 0 1 0 0 0 0 1 0\n"
                                 << "1 0 0 0 0 1 0 0 0 0 1 0\n";
  expect_one_error(test::run_vkterrain("classify " + drive() + " --temporal --poses " + d +
                                       "/bent.txt --out " + d + "/o"),
                   1, d + "/bent.txt: line 2: not rigid");
  // A sequence folder without its Tr: line.
  const std::string seq = d + "/seq";
  fs::create_directories(seq);
  fs::copy(drive() + "/velodyne", seq + "/velodyne");
  fs::copy_file(drive() + "/poses.txt", seq + "/poses.txt");
  std::ofstream(seq + "/calib.txt") << "P0: 1 0 0 0 0 1 0 0 0 0 1 0\n";
  expect_one_error(test::run_vkterrain("classify " + seq + " --temporal --out " + d + "/o"), 1,
                   seq + "/calib.txt: no Tr: line");
  fs::create_directories(d + "/bare");
  fs::copy(drive() + "/velodyne", d + "/bare");
  expect_one_error(test::run_vkterrain("classify " + d + "/bare --temporal --out " + d + "/o"), 1,
                   "no poses for it");
  expect_one_error(test::run_vkterrain("classify " + drive() +
                                       " --temporal --temporal-max-age 0 --out " + d + "/o"),
                   2, "--temporal-max-age");
  expect_one_error(
      test::run_vkterrain("classify " + drive() + " --fused-out " + d + "/f --out " + d + "/o"), 2,
      "--fused-out need --temporal");
  expect_one_error(test::run_vkterrain("classify " + drive() +
                                       " --temporal --temporal-fill-in diagonal --out " + d + "/o"),
                   2, "--temporal-fill-in");
  expect_one_error(test::run_vkterrain("classify " + drive() + " --carry-labels --out " + d + "/o"),
                   2, "--carry-labels needs --temporal");
  expect_one_error(test::run_vkterrain("bench scans " + drive() + " --carry-labels"), 2,
                   "--carry-labels needs --temporal");
  expect_one_error(
      test::run_vkterrain("classify " + drive() +
                          " --temporal --carry-labels --carry-strong 0 --out " + d + "/o"),
      2, "--carry-strong");
  expect_one_error(
      test::run_vkterrain("classify " + drive() +
                          " --temporal --carry-labels --carry-max-age x --out " + d + "/o"),
      2, "--carry-max-age");
  expect_one_error(
      test::run_vkterrain("classify " + drive() +
                          " --temporal --carry-labels --carry-rule most --out " + d + "/o"),
      2, "--carry-rule");
  expect_one_error(test::run_vkterrain("classify " + drive() +
                                       " --temporal --temporal-range 0 --out " + d + "/o"),
                   2, "--temporal-range");
  expect_one_error(
      test::run_vkterrain("classify " + drive() + " --own-model sim --out " + d + "/o"), 2,
      "--own-model: needs --temporal");
  expect_one_error(test::run_vkterrain("bench scans " + drive() + " --own-model sim"), 2,
                   "--own-model: needs --temporal");
  expect_one_error(
      test::run_vkterrain("classify " + drive() + " --temporal --own-features --out " + d + "/o"),
      2, "--own-features: needs --own-model");
  expect_one_error(test::run_vkterrain("classify " + drive() + " --temporal --own-model " + d +
                                       "/none.json --out " + d + "/o"),
                   2, "none.json");
  expect_one_error(test::run_vkterrain("classify " + drive() +
                                       " --temporal --own-model sim --own-min 0 --out " + d + "/o"),
                   2, "--own-min");
  expect_one_error(test::run_vkterrain("simulate scans --frames 0 --out " + d + "/s"), 2,
                   "--frames");
  expect_one_error(test::run_vkterrain("simulate scans --speed -1 --out " + d + "/s"), 2,
                   "--speed");
}

}  // namespace
}  // namespace vkt
