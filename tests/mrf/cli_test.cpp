// SPDX-License-Identifier: Apache-2.0
// The mrf commands end to end, as a user runs them: classify (outputs, summary line, JSON),
// eval, demo, bench table1 (tiny), the onboard example, and bad input of every kind.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include <nlohmann/json.hpp>

#include "host/io/image.h"
#include "host/io/npy.h"
#include "host/io/point_cloud.h"
#include "host/sim/scan_sim.h"
#include "tests/support/vk_test.h"

namespace vkt {
namespace {

namespace fs = std::filesystem;

// A small simulated scan on disk (40 m grid keeps the runs short).
std::string scan_dir() {
  static std::string dir;
  if (!dir.empty()) return dir;
  dir = test::temp_dir("mrf_cli_scan");
  sim::ScanSimOptions o;
  o.seed = 3;
  o.grid.size_m = 40.0f;
  sim::write_simulated_scan(dir, sim::simulate_scan(o));
  return dir;
}

// The default real model has remission terms: a scan with remission uses them, the same points
// without it (.npy N x 3) leave them out with one warning line, and --json says which.
TEST(MrfCli, SaysWhetherTheRemissionTermsWereUsed) {
  const std::string dir = scan_dir(), out = test::temp_dir("mrf_cli_remission");
  io::PointCloud c = io::read_point_cloud(dir + "/scan.bin");
  std::vector<float> xyz;
  for (const auto& p : c) xyz.insert(xyz.end(), {p.x, p.y, p.z});
  io::write_npy<float>(out + "/xyz.npy", xyz, {c.size(), 3});
  auto with = test::run_vkterrain(
      "classify " + dir + "/scan.bin --grid-size 40 --backend cpu --out " + out + "/a --json");
  ASSERT_EQ(with.exit_code, 0) << with.err;
  EXPECT_EQ(nlohmann::json::parse(with.out)["remission_terms"], "used");
  EXPECT_TRUE(nlohmann::json::parse(with.out)["remission"].get<bool>());
  EXPECT_EQ(with.err.find("warning"), std::string::npos) << with.err;
  auto without = test::run_vkterrain(
      "classify " + out + "/xyz.npy --grid-size 40 --backend cpu --out " + out + "/b --json");
  ASSERT_EQ(without.exit_code, 0) << without.err;
  EXPECT_EQ(nlohmann::json::parse(without.out)["remission_terms"], "left out");
  EXPECT_EQ(test::lines(without.err).size(), 1u) << without.err;
  EXPECT_NE(without.err.find("has no remission"), std::string::npos) << without.err;
  auto text = test::run_vkterrain("classify " + out +
                                  "/xyz.npy --grid-size 40 --backend cpu --out " + out + "/c");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("remission terms left out"), std::string::npos) << text.out;
  auto sim = test::run_vkterrain("classify " + out + "/xyz.npy --model sim --grid-size 40 " +
                                 "--backend cpu --out " + out + "/d --json");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  EXPECT_EQ(nlohmann::json::parse(sim.out)["remission_terms"], "left out");  // it has them too
}

TEST(MrfCli, ClassifyWritesEverythingAndOneSummaryLine) {
  std::string out = test::temp_dir("mrf_cli_classify");
  for (const char* backend : {"vulkan", "cpu"}) {
    auto r = test::run_vkterrain("classify " + scan_dir() +
                                 "/scan.bin --model sim --grid-size 40 --sweeps 30 --backend " +
                                 backend + " --out " + out);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    auto l = test::lines(r.out);
    ASSERT_EQ(l.size(), 1u) << r.out;
    EXPECT_NE(l[0].find("80 x 80 cells"), std::string::npos) << l[0];
    EXPECT_NE(l[0].find("30 sweeps"), std::string::npos) << l[0];
    std::vector<size_t> shape;
    auto labels = io::read_npy_as<uint8_t>(out + "/labels.npy", &shape);
    EXPECT_EQ(shape, (std::vector<size_t>{80, 80}));
    for (uint8_t v : labels) ASSERT_LE(v, 3);
    for (const char* f : {"labels.png", "map.pgm", "map.yaml"})
      EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  }
  std::ifstream yaml(out + "/map.yaml");
  std::string text((std::istreambuf_iterator<char>(yaml)), {});
  EXPECT_NE(text.find("image: map.pgm"), std::string::npos);
  EXPECT_NE(text.find("resolution: 0.5"), std::string::npos);
  EXPECT_NE(text.find("origin: [-20, -20, 0.0]"), std::string::npos) << text;
}

TEST(MrfCli, ClassifyJsonAndOptions) {
  std::string out = test::temp_dir("mrf_cli_json");
  auto r = test::run_vkterrain("classify " + scan_dir() +
                               "/scan.bin --grid-size 40 --neighbourhood 4 --schedule synchronous "
                               "--t0 2 --rate 0.9 --tmin 0.1 --stop-fraction 0.01 --seed 5 --alpha "
                               "1.2 --profile --json --out " +
                               out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["rows"], 80);
  EXPECT_LE(j["sweeps"].get<int>(), 29);  // 2 * 0.9^s >= 0.1: s <= 28
  EXPECT_TRUE(j.contains("passes"));
  EXPECT_TRUE(j.contains("backend") && j.contains("device") && j.contains("total_ms"));
  size_t total = 0;
  for (auto& [k, v] : j["cells"].items()) total += v.get<size_t>();
  EXPECT_EQ(total, 6400u);
}

// --sweep-kernel tiled (several sweeps per dispatch over tiles with halos) and --stop-every give
// the CPU reference's labels, bit for bit, with the early stop on; JSON names the kernel used.
TEST(MrfCli, TiledSweepsAndStopEveryGiveTheCpuLabels) {
  std::string base = test::temp_dir("mrf_cli_tiled");
  const std::string common = "classify " + scan_dir() +
                             "/scan.bin --model sim --grid-size 40 --sweeps 12 --stop-fraction "
                             "0.02 --stop-every 2 --json ";
  std::map<std::string, std::vector<uint8_t>> labels;
  for (const char* run : {"cpu", "chromatic", "tiled"}) {
    const std::string out = base + "/" + run;
    auto r = test::run_vkterrain(common +
                                 (std::string(run) == "cpu"
                                      ? "--backend cpu"
                                      : "--backend vulkan --sweep-kernel " + std::string(run)) +
                                 " --out " + out);
    ASSERT_EQ(r.exit_code, 0) << run << ": " << r.err;
    auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["sweep_kernel"], std::string(run) == "cpu"         ? "cpu"
                                 : std::string(run) == "chromatic" ? "gibbs_chromatic"
                                                                   : "gibbs_tiled")
        << run;
    labels[run] = io::read_npy_as<uint8_t>(out + "/labels.npy", nullptr);
  }
  EXPECT_EQ(labels["chromatic"], labels["cpu"]);
  EXPECT_EQ(labels["tiled"], labels["cpu"]);
  auto bad = test::run_vkterrain("classify " + scan_dir() + "/scan.bin --stop-every 0 --out " +
                                 base + "/bad");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  bad = test::run_vkterrain("classify " + scan_dir() + "/scan.bin --sweep-kernel fast --out " +
                            base + "/bad");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
}

// Many scans through one classifier: DIR/<stem>/ equal to one run per scan; a bad scan among
// them is named, skipped and makes the exit 1; no temporary is left behind.
TEST(MrfCli, ClassifyManyScansEqualsOneByOneAndSkipsABadOne) {
  std::string in = test::temp_dir("mrf_cli_many_in"), out = test::temp_dir("mrf_cli_many");
  fs::copy_file(scan_dir() + "/scan.bin", in + "/a.bin");
  fs::copy_file(scan_dir() + "/scan.bin", in + "/c.bin");
  { std::ofstream(in + "/b.bin", std::ios::binary) << "trunc"; }
  auto r = test::run_vkterrain(
      "classify " + in + " --grid-size 40 --sweeps 20 --backend cpu --out " + out + " --json");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  auto err = test::lines(r.err);
  ASSERT_EQ(err.size(), 2u) << r.err;
  EXPECT_NE(err[0].find("b.bin"), std::string::npos) << err[0];
  EXPECT_NE(err[1].find("1 of 3 scans failed"), std::string::npos) << err[1];
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["classified"], 2);
  EXPECT_FALSE(fs::exists(out + "/b"));
  std::string one = test::temp_dir("mrf_cli_many_one");
  ASSERT_EQ(test::run_vkterrain("classify " + in +
                                "/a.bin --grid-size 40 --sweeps 20 --backend "
                                "cpu --out " +
                                one)
                .exit_code,
            0);
  auto expect = io::read_npy_as<uint8_t>(one + "/labels.npy", nullptr);
  for (const char* stem : {"a", "c"}) {
    EXPECT_EQ(io::read_npy_as<uint8_t>(out + "/" + stem + "/labels.npy", nullptr), expect) << stem;
    for (const auto& e : fs::directory_iterator(out + "/" + stem))
      EXPECT_NE(e.path().filename().string().rfind(".tmp-", 0), 0u) << e.path();
  }
}

// --backend auto on a CPU-type device (lavapipe, as ctest runs): a short run stays on the CPU,
// a long one (here: VKTERRAIN_AUTO_MEASURE_MS=0) times both paths on the first scan and says so
// in --json; one scan takes the CPU unmeasured; a forced backend has no `auto`. The labels are
// the CPU reference's whichever path ran.
TEST(MrfCli, AutoMeasuresBothPathsOnTheFirstScan) {
  auto devices = nlohmann::json::parse(test::run_vkterrain("devices --json").out);
  bool cpu_device = false;
  for (const auto& d : devices["devices"])
    if (d["chosen"].get<bool>()) cpu_device = d["type"] == "cpu";
  if (!cpu_device) GTEST_SKIP() << "not a CPU-type Vulkan device: auto takes Vulkan";
  std::string in = test::temp_dir("mrf_cli_auto_in"), base = test::temp_dir("mrf_cli_auto");
  fs::copy_file(scan_dir() + "/scan.bin", in + "/a.bin");
  fs::copy_file(scan_dir() + "/scan.bin", in + "/b.bin");
  const std::string flags = " --model sim --grid-size 40 --sweeps 20 --json --out ";
  ASSERT_EQ(test::run_vkterrain("classify " + in + "/a.bin --backend cpu" + flags + base + "/cpu")
                .exit_code,
            0);
  const auto expect = io::read_npy_as<uint8_t>(base + "/cpu/labels.npy", nullptr);

  // Two small scans are too short a run to repay Vulkan's set-up: the CPU, unmeasured ...
  auto shorter = test::run_vkterrain("classify " + in + flags + base + "/short");
  ASSERT_EQ(shorter.exit_code, 0) << shorter.err;
  auto j = nlohmann::json::parse(shorter.out);
  EXPECT_EQ(j["auto"]["choice"], "cpu") << j["auto"];
  EXPECT_FALSE(j["auto"]["measured"].get<bool>());
  EXPECT_GT(j["auto"]["cpu_ms"], 0.0);
  EXPECT_NE(j["auto"]["reason"].get<std::string>().find("too short"), std::string::npos);
  EXPECT_EQ(io::read_npy_as<uint8_t>(base + "/short/b/labels.npy", nullptr), expect);
  // ... unless measuring is made worth it at any length.
  auto many =
      test::run_vkterrain("classify " + in + flags + base + "/many", "VKTERRAIN_AUTO_MEASURE_MS=0");
  ASSERT_EQ(many.exit_code, 0) << many.err;
  j = nlohmann::json::parse(many.out);
  const auto& a = j["auto"];
  EXPECT_TRUE(a["measured"].get<bool>()) << a;
  EXPECT_TRUE(a["choice"] == "cpu" || a["choice"] == "vulkan") << a;
  EXPECT_EQ(j["backend"], a["choice"]);
  for (const char* k : {"cpu_ms", "vulkan_ms", "vulkan_setup_ms"}) EXPECT_GT(a[k], 0.0) << k;
  EXPECT_NE(a["reason"].get<std::string>().find("first scan"), std::string::npos) << a;
  for (const char* stem : {"a", "b"})
    EXPECT_EQ(io::read_npy_as<uint8_t>(base + "/many/" + stem + "/labels.npy", nullptr), expect);

  auto one = test::run_vkterrain("classify " + in + "/a.bin" + flags + base + "/one");
  ASSERT_EQ(one.exit_code, 0) << one.err;
  j = nlohmann::json::parse(one.out);
  EXPECT_EQ(j["auto"]["choice"], "cpu") << j["auto"];
  EXPECT_FALSE(j["auto"]["measured"].get<bool>());
  EXPECT_EQ(j["backend"], "cpu");
  EXPECT_EQ(io::read_npy_as<uint8_t>(base + "/one/labels.npy", nullptr), expect);

  auto forced = test::run_vkterrain("classify " + in + " --backend vulkan" + flags + base + "/vk");
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  j = nlohmann::json::parse(forced.out);
  EXPECT_EQ(j["backend"], "vulkan");
  EXPECT_FALSE(j.contains("auto")) << j["auto"];
  EXPECT_EQ(io::read_npy_as<uint8_t>(base + "/vk/a/labels.npy", nullptr), expect);
}

// A small tmpfs mounted on `dir` for one test (root only; unmounted when it goes).
class SmallDisk {
 public:
  SmallDisk(const std::string& dir, size_t bytes) : dir_(dir) {
    if (geteuid() != 0) return;
    const std::string cmd =
        "mount -t tmpfs -o size=" + std::to_string(bytes) + " vkt-full " + dir + " 2>/dev/null";
    mounted_ = std::system(cmd.c_str()) == 0;
  }
  ~SmallDisk() {
    if (mounted_) std::system(("umount " + dir_).c_str());
  }
  bool mounted() const { return mounted_; }

 private:
  std::string dir_;
  bool mounted_ = false;
};

size_t pages_of(const std::string& dir) {  // what the files of `dir` take on a tmpfs
  size_t bytes = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) bytes += (e.file_size() + 4095) / 4096 * 4096;
  return bytes;
}

// Issue 30 item 4: an output directory that runs out of space gives one error line naming the
// file, leaves nothing half-written (no partial file, no temporary) and exits 1; a many-scan run
// stops there, the scans before it complete.
TEST(MrfCli, AFullDiskGivesOneLineAndNoHalfWrittenOutput) {
  std::string in = test::temp_dir("mrf_cli_full_in"), ref = test::temp_dir("mrf_cli_full_ref");
  for (const char* stem : {"a", "b", "c"})
    fs::copy_file(scan_dir() + "/scan.bin", in + "/" + stem + ".bin");
  const std::string flags = " --model sim --grid-size 40 --sweeps 5 --backend cpu --out ";
  ASSERT_EQ(test::run_vkterrain("classify " + in + "/a.bin" + flags + ref).exit_code, 0);
  const size_t one_scan = pages_of(ref);

  std::string out = test::temp_dir("mrf_cli_full");
  SmallDisk disk(out, one_scan + 4096);  // one scan's outputs and a page: the second runs out
  if (!disk.mounted())
    GTEST_SKIP() << "cannot mount a small tmpfs here (needs root and mount -t tmpfs)";
  auto r = test::run_vkterrain("classify " + in + flags + out);
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  auto err = test::lines(r.err);
  ASSERT_EQ(err.size(), 1u) << r.err;
  EXPECT_EQ(err[0].rfind("vkterrain: error: " + out + "/b/", 0), 0u) << err[0];
  EXPECT_NE(err[0].find("No space left on device"), std::string::npos) << err[0];
  EXPECT_EQ(err[0].find(".tmp-"), std::string::npos) << err[0];
  for (const char* f : {"labels.npy", "labels.png", "map.pgm", "map.yaml"})
    EXPECT_EQ(fs::file_size(out + "/a/" + f), fs::file_size(ref + "/" + f)) << f;
  EXPECT_EQ(io::read_npy_as<uint8_t>(out + "/a/labels.npy", nullptr),
            io::read_npy_as<uint8_t>(ref + "/labels.npy", nullptr));
  EXPECT_FALSE(fs::exists(out + "/c"));
  if (fs::exists(out + "/b")) {
    EXPECT_TRUE(fs::is_empty(out + "/b")) << "half-written b/";
  }

  // One scan into a disk too small for it: the same line, nothing left.
  std::string single = test::temp_dir("mrf_cli_full_single");
  SmallDisk tiny(single, 4096);
  ASSERT_TRUE(tiny.mounted());
  r = test::run_vkterrain("classify " + in + "/a.bin" + flags + single);
  EXPECT_EQ(r.exit_code, 1);
  err = test::lines(r.err);
  ASSERT_EQ(err.size(), 1u) << r.err;
  EXPECT_EQ(err[0].rfind("vkterrain: error: " + single + "/", 0), 0u) << err[0];
  EXPECT_TRUE(fs::is_empty(single)) << "half-written output";
}

TEST(MrfCli, EvalPrintsTableAndJson) {
  std::string out = test::temp_dir("mrf_cli_eval");
  ASSERT_EQ(test::run_vkterrain("classify " + scan_dir() + "/scan.bin --grid-size 40 --out " + out)
                .exit_code,
            0);
  auto r = test::run_vkterrain("eval --truth " + scan_dir() + "/truth.npy --labels " + out +
                               "/labels.npy --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  for (const char* k : {"confusion", "recall", "precision", "drivable_recall", "obstacle_recall"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  EXPECT_EQ(j["confusion"].size(), 4u);
  r = test::run_vkterrain("eval --truth " + scan_dir() + "/truth.npy --labels " + out +
                          "/labels.npy");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("| truth \\ label |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("obstacle recall"), std::string::npos);
}

TEST(MrfCli, DemoRunsOutOfTheBox) {
  std::string out = test::temp_dir("mrf_cli_demo");
  auto r = test::run_vkterrain("demo --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("drivable recall"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("pictures:"), std::string::npos);
  // The accuracy a person reads counts the observed cells only, and says so.
  EXPECT_NE(r.out.find("observed cells"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cells have no points"), std::string::npos) << r.out;
  for (const char* f : {"compare.png", "labels.png", "truth.png", "map.pgm", "map.yaml",
                        "labels.npy", "truth.npy", "scan.bin"}) {
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  }
  // 200 x 200 cells at 4 pixels each; compare.png holds two grids side by side.
  io::GrayImage labels = io::read_gray_image(out + "/labels.png");
  io::GrayImage both = io::read_gray_image(out + "/compare.png");
  EXPECT_GT(labels.width, 800);
  EXPECT_GT(labels.height, 800);
  EXPECT_GT(both.width, 1600);
  EXPECT_EQ(both.height, labels.height);
}

TEST(MrfCli, Table1TinyRunHasEveryRowAndThePlot) {
  std::string out = test::temp_dir("mrf_cli_table1");
  auto r = test::run_vkterrain("bench table1 --frames 1 --grids 20 --svg " + out + "/t.svg --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["rows"].size(), 4u * 2u * 2u);  // algorithms x scopes x schedules
  for (auto& row : j["rows"]) {
    for (const char* k : {"algorithm", "scope", "grid_m", "sweeps", "frames", "mean_ms", "std_ms",
                          "min_ms", "max_ms"}) {
      ASSERT_TRUE(row.contains(k)) << k;
    }
    EXPECT_GT(row["mean_ms"].get<double>(), 0.0);
  }
  std::ifstream svg(out + "/t.svg");
  std::string text((std::istreambuf_iterator<char>(svg)), {});
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("67 ms"), std::string::npos);
}

// One scene, one seed, a 20 m grid: the quality table, the breakdown and the JSON keys.
TEST(MrfCli, QualityTinyRunReportsBothLabellings) {
  auto r = test::run_vkterrain("bench quality --scenes urban --seeds 4 --grid-size 20 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["scenes"].size(), 1u);
  auto& q = j["scenes"][0];
  EXPECT_EQ(q["scene"], "urban");
  for (const char* k :
       {"mrf", "per_cell_ml", "isolated_obstacles", "isolated_obstacles_kept", "obstacle_by_source",
        "obstacle_by_count", "obstacle_by_height", "drivable_by_count"}) {
    EXPECT_TRUE(q.contains(k)) << k;
  }
  EXPECT_GT(q["mrf"]["drivable_recall"].get<double>(), 0.5);
  r = test::run_vkterrain(
      "bench quality --scenes rural --seeds 4 --grid-size 20 --breakdown --backend cpu");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("| rural |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("truth obstacles by source"), std::string::npos) << r.out;
}

TEST(MrfCli, OnboardExampleRuns) {
  auto bin = test::bin_dir() + "/example_onboard";
  ASSERT_TRUE(fs::exists(bin)) << bin;
  for (const char* args : {"1", "--cpu 1"}) {
    std::string cmd = bin + " " + args + " > " + test::temp_dir("mrf_example") + "/out.txt 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  }
}

TEST(MrfCli, BadInputGetsOneClearLine) {
  std::string dir = test::temp_dir("mrf_cli_bad");
  {  // a truncated KITTI file (not a multiple of 16 bytes)
    std::ofstream f(dir + "/trunc.bin", std::ios::binary);
    f << "0123456789";
  }
  {                                             // a NaN point
    float p[8] = {NAN, 2, 0, 0, NAN, 1, 0, 0};  // every point a no-return
    std::ofstream f(dir + "/nan.bin", std::ios::binary);
    f.write(reinterpret_cast<const char*>(p), sizeof p);
  }
  { std::ofstream f(dir + "/empty.bin", std::ios::binary); }
  {
    std::vector<uint8_t> wrong(10, 0);
    io::write_npy<uint8_t>(dir + "/wrong.npy", wrong, {2, 5});
    std::vector<float> floats(4, 0.0f);
    io::write_npy<float>(dir + "/float.npy", floats, {2, 2});
    std::vector<uint8_t> bad(4, 7);
    io::write_npy<uint8_t>(dir + "/bad.npy", bad, {2, 2});
  }
  {
    std::ofstream f(dir + "/model.json");
    f << "{\"format\": \"vkterrain-class-model\", \"version\": 1";
  }
  const std::string scan = scan_dir() + "/scan.bin", truth = scan_dir() + "/truth.npy";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"classify " + dir + "/trunc.bin --out " + dir + "/o", "trunc.bin"},
      {"classify " + dir + "/nan.bin --out " + dir + "/o", "nan.bin"},
      {"classify " + dir + "/empty.bin --out " + dir + "/o", "empty.bin"},
      {"classify " + dir + "/missing.bin --out " + dir + "/o", "missing.bin"},
      {"classify " + scan + " --model " + dir + "/model.json --out " + dir + "/o", "model.json"},
      {"classify " + scan + " --rate 1.5 --out " + dir + "/o", "rate"},
      {"classify " + scan + " --cell 0 --out " + dir + "/o", "cell"},
      {"classify " + scan + " --alpha nan --out " + dir + "/o", "alpha"},
      {"classify " + scan + " --neighbourhood 6 --out " + dir + "/o", "neighbourhood"},
      {"classify " + scan + " --bogus --out " + dir + "/o", "bogus"},
      {"classify " + scan, "--out"},
      {"eval --truth " + truth + " --labels " + dir + "/wrong.npy", "wrong.npy"},
      {"eval --truth " + truth + " --labels " + dir + "/float.npy", "float.npy"},
      {"eval --truth " + dir + "/bad.npy --labels " + dir + "/bad.npy", "bad.npy"},
      {"eval --truth " + truth, "--labels"},
      {"bench table1 --frames 0", "frames"},
      {"bench quality --seeds 1 1001", "share seed 1001"},
      {"bench quality --noise 2", "noise"},
      {"bench quality --alpha -1", "alpha"},
      {"bench quality --model " + dir + "/missing.json", "missing.json"},
      {"bench quality --scenes moon", "moon"},
  };
  for (const auto& [args, needle] : cases) {
    auto r = test::run_vkterrain(args);
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_LT(r.exit_code, 128) << "crashed: " << args;
    auto l = test::lines(r.err);
    ASSERT_EQ(l.size(), 1u) << args << "\n" << r.err;
    EXPECT_EQ(l[0].rfind("vkterrain: error: ", 0), 0u) << l[0];
    EXPECT_NE(l[0].find(needle), std::string::npos) << args << " -> " << l[0];
  }
}

// Issue 16's figure on the two labelled SemanticKITTI dev scans (../shared; skipped without it),
// scored by issue 16's truth rule (v1; by v2 the built-in features fall short, issue 25):
// `train` with no options but `--heights sensor` on one scan (v1 cuts the truth in the sensor
// frame, z <= 0.27 m, so the model's point filter must be cut there too: levelled to the ground
// plane, obstacle recall was 0.85-0.86), `classify` (the CPU reference) and `eval` on the
// other, and the reverse: obstacle and drivable cell recall both >= 0.90. Trained on both,
// `train` chooses the level recipe by leave-one-scan-out and reports both trials.
TEST(MrfCli, RealDevScansCrossValidatedMeetTheRecallTargets) {
  const char* src = std::getenv("VKT_SOURCE_DIR");
  const std::string dev = std::string(src ? src : ".") + "/../shared/data/real/semantickitti_dev";
  if (!fs::exists(dev + "/labels/000002.npy"))
    GTEST_SKIP() << dev << " is absent (real scans live in ../shared, outside the repository)";
  const std::string dir = test::temp_dir("mrf_cli_real");
  const std::vector<std::string> scans = {"000001", "000002"};
  for (const auto& s : scans) {
    fs::create_directories(dir + "/" + s);
    fs::copy_file(dev + "/velodyne/" + s + ".npy", dir + "/" + s + "/scan.npy",
                  fs::copy_options::overwrite_existing);
    auto t = test::run_vkterrain("truth --points " + dev + "/velodyne/" + s +
                                 ".npy --point-labels " + dev + "/labels/" + s +
                                 ".npy --rule v1 --out " + dir + "/" + s + "/truth.npy");
    ASSERT_EQ(t.exit_code, 0) << t.err;
  }
  for (size_t k = 0; k < 2; ++k) {
    const std::string& train = scans[1 - k];
    const std::string& test_scan = scans[k];
    auto m = test::run_vkterrain("train --scans " + dir + "/" + train +
                                 " --heights sensor --backend cpu --out " + dir + "/m.json --json");
    ASSERT_EQ(m.exit_code, 0) << m.err;
    EXPECT_EQ(nlohmann::json::parse(m.out)["recipe"], "level") << m.out;
    auto c = test::run_vkterrain("classify " + dev + "/velodyne/" + test_scan + ".npy --model " +
                                 dir + "/m.json --backend cpu --out " + dir + "/o");
    ASSERT_EQ(c.exit_code, 0) << c.err;
    auto e = test::run_vkterrain("eval --labels " + dir + "/o/labels.npy --points " + dev +
                                 "/velodyne/" + test_scan + ".npy --point-labels " + dev +
                                 "/labels/" + test_scan + ".npy --rule v1 --json");
    ASSERT_EQ(e.exit_code, 0) << e.err;
    auto j = nlohmann::json::parse(e.out);
    EXPECT_GE(j["obstacle_recall"].get<double>(), 0.90) << "trained on " << train << ": " << e.out;
    EXPECT_GE(j["drivable_recall"].get<double>(), 0.90) << "trained on " << train << ": " << e.out;
    EXPECT_GE(j["ground_precision"].get<double>(), 0.95) << e.out;
  }
  auto both = test::run_vkterrain("train --scans " + dir + "/000001 " + dir +
                                  "/000002 --heights sensor --backend cpu --out " + dir +
                                  "/m2.json --json");
  ASSERT_EQ(both.exit_code, 0) << both.err;
  auto j = nlohmann::json::parse(both.out);
  EXPECT_EQ(j["recipe"], "level");
  ASSERT_EQ(j["recipe_trials"].size(), 3u);
  EXPECT_EQ(j["recipe_trials"][0]["scored"], "leave-one-scan-out");
  // The dev scans are x, y, z only: the relative recipe's remission features cannot be trained.
  EXPECT_EQ(j["recipe_trials"][2]["recipe"], "relative");
  EXPECT_TRUE(j["recipe_trials"][2].contains("skipped")) << both.out;
  auto bad = test::run_vkterrain("train --scans " + dir + "/000001 --recipe hills --out " + dir +
                                 "/m3.json");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_EQ(test::lines(bad.err).size(), 1u) << bad.err;
}

}  // namespace
}  // namespace vkt
