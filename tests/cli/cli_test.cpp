// SPDX-License-Identifier: Apache-2.0
// The CLI as a user meets it: devices, selfcheck, the JSON contract, --help, bad flags and a
// machine without a Vulkan driver.
#include <nlohmann/json.hpp>

#include <fstream>
#include <vector>
#include <iterator>
#include <random>

#include "tests/support/vk_test.h"

namespace vkt {
namespace {

const char* kNoIcd = "VK_ICD_FILENAMES=/nonexistent/icd.json";

TEST(Cli, DevicesListsLavapipeAndMarksIt) {
  auto r = test::run_vkterrain("devices");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("llvmpipe"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("* 0"), std::string::npos) << r.out;
  auto j = test::run_vkterrain("devices --json");
  auto parsed = nlohmann::json::parse(j.out);
  ASSERT_GE(parsed["devices"].size(), 1u);
  EXPECT_TRUE(parsed["devices"][0].contains("subgroup_size"));
}

TEST(Cli, SelfcheckJsonHoldsTheContract) {
  auto r = test::run_vkterrain("selfcheck --elements 1000 --json --profile");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["backend"], "vulkan");
  EXPECT_TRUE(j["device"].get<std::string>().find("llvmpipe") != std::string::npos);
  EXPECT_GT(j["total_ms"].get<double>(), 0.0);
  ASSERT_TRUE(j["passes"].is_array());
  ASSERT_GE(j["passes"].size(), 1u);
  for (auto& p : j["passes"]) {
    for (const char* key : {"name", "calls", "total_ms", "mean_ms", "max_ms"})
      EXPECT_TRUE(p.contains(key)) << key;
  }
  EXPECT_NE(r.err.find("pass"), std::string::npos) << "--profile prints the table on stderr";
  EXPECT_TRUE(j["ok"].get<bool>());
}

TEST(Cli, TraceFileIsAChromeTrace) {
  std::string path = test::temp_dir("trace") + "/trace.json";
  auto r = test::run_vkterrain("selfcheck --elements 1000 --trace " + path);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(path);
  auto j = nlohmann::json::parse(in);
  EXPECT_GE(j["traceEvents"].size(), 1u);
}

TEST(Cli, CpuBackendWorks) {
  auto r = test::run_vkterrain("selfcheck --backend cpu --elements 77 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["backend"], "cpu");
}

TEST(Cli, NoDriverFallsBackToCpuWithOneWarning) {
  auto r = test::run_vkterrain("selfcheck --elements 100 --json", kNoIcd);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["backend"], "cpu");
  auto err = test::lines(r.err);
  ASSERT_EQ(err.size(), 1u) << r.err;
  EXPECT_NE(err[0].find("warning"), std::string::npos);
  EXPECT_NE(err[0].find("mesa-vulkan-drivers"), std::string::npos) << "names the package";
}

TEST(Cli, NoDriverWithVulkanBackendIsOneErrorLine) {
  for (const char* cmd : {"selfcheck --backend vulkan", "devices"}) {
    auto r = test::run_vkterrain(cmd, kNoIcd);
    EXPECT_NE(r.exit_code, 0) << cmd;
    auto err = test::lines(r.err);
    ASSERT_EQ(err.size(), 1u) << cmd << ": " << r.err;
    EXPECT_NE(err[0].find("vkterrain: error:"), std::string::npos);
    EXPECT_NE(err[0].find("ICD"), std::string::npos);
  }
}

// A device without shaderInt64/shaderFloat64 (VKTERRAIN_NO_INT64=1 leaves them off on lavapipe)
// runs pipeline A on Vulkan through the grid's int32-pair passes: no warning, and the same
// feature and label bytes as the CPU backend.
TEST(Cli, DeviceWithoutInt64RunsPipelineAOnVulkan) {
  std::string dir = test::temp_dir("cli_no_int64");
  {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> xy(-9.0f, 9.0f), z(-2.0f, 0.5f);
    std::vector<float> pts;
    for (int i = 0; i < 6000; ++i) pts.insert(pts.end(), {xy(rng), xy(rng), z(rng), 0.5f});
    std::ofstream out(dir + "/scan.bin", std::ios::binary);
    out.write(reinterpret_cast<const char*>(pts.data()), std::streamsize(pts.size() * 4));
  }
  auto bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  for (std::string backend : {"cpu", "vulkan"}) {
    std::string env = backend == "vulkan" ? "VKTERRAIN_NO_INT64=1" : "";
    auto f =
        test::run_vkterrain("features cells " + dir + "/scan.bin --grid-size 20 --json --out " +
                                dir + "/f_" + backend + ".npy --backend " + backend,
                            env);
    ASSERT_EQ(f.exit_code, 0) << f.err;
    EXPECT_EQ(f.err, "") << "no warning";
    EXPECT_EQ(nlohmann::json::parse(f.out)["backend"], backend);
    auto c =
        test::run_vkterrain("classify " + dir + "/scan.bin --grid-size 20 --sweeps 30 --json " +
                                "--out " + dir + "/c_" + backend + " --backend " + backend,
                            env);
    ASSERT_EQ(c.exit_code, 0) << c.err;
    EXPECT_EQ(c.err, "") << "no warning";
    EXPECT_EQ(nlohmann::json::parse(c.out)["backend"], backend);
  }
  EXPECT_EQ(bytes(dir + "/f_cpu.npy"), bytes(dir + "/f_vulkan.npy"));
  std::string labels = bytes(dir + "/c_cpu/labels.npy");
  EXPECT_GT(labels.size(), 400u);
  EXPECT_EQ(labels, bytes(dir + "/c_vulkan/labels.npy"));
}

TEST(Cli, DeviceIndexOutOfRangeIsOneErrorLine) {
  auto r = test::run_vkterrain("selfcheck --backend vulkan --device 99");
  EXPECT_NE(r.exit_code, 0);
  ASSERT_EQ(test::lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("device 99"), std::string::npos);
  auto e = test::run_vkterrain("selfcheck --backend vulkan", "VKTERRAIN_DEVICE=abc");
  EXPECT_NE(e.exit_code, 0);
  EXPECT_EQ(test::lines(e.err).size(), 1u) << e.err;
}

TEST(Cli, UnknownFlagIsOneErrorLine) {
  auto r = test::run_vkterrain("selfcheck --no-such-flag");
  EXPECT_EQ(r.exit_code, 2);
  auto err = test::lines(r.err);
  ASSERT_EQ(err.size(), 1u) << r.err;
  EXPECT_NE(err[0].find("--no-such-flag"), std::string::npos);
  auto u = test::run_vkterrain("no-such-command");
  EXPECT_EQ(u.exit_code, 2);
  EXPECT_EQ(test::lines(u.err).size(), 1u) << u.err;
}

TEST(Cli, EverySubcommandHasHelp) {
  auto top = test::run_vkterrain("--help");
  ASSERT_EQ(top.exit_code, 0);
  // Every subcommand named in the top-level help, and those of the groups, answer --help.
  std::vector<std::string> commands;
  bool in_list = false;
  for (const auto& line : test::lines(top.out)) {
    if (line.rfind("Subcommands:", 0) == 0) {
      in_list = true;
      continue;
    }
    if (in_list && line.size() > 2 && line[0] == ' ') {
      std::string name = line.substr(line.find_first_not_of(' '));
      commands.push_back(name.substr(0, name.find(' ')));
    }
  }
  ASSERT_GE(commands.size(), 2u) << top.out;
  for (const auto& c : commands) {
    auto r = test::run_vkterrain(c + " --help");
    EXPECT_EQ(r.exit_code, 0) << c;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << c;
  }
}

}  // namespace
}  // namespace vkt

namespace vkt {
namespace {

TEST(Cli, NoLoaderFallsBackOrFailsInOneLine) {
  const char* env = "VKTERRAIN_VULKAN_LOADER=/nonexistent/libvulkan.so.1";
  auto fallback = test::run_vkterrain("selfcheck --elements 10 --json", env);
  ASSERT_EQ(fallback.exit_code, 0) << fallback.err;
  auto err = test::lines(fallback.err);
  ASSERT_EQ(err.size(), 1u) << fallback.err;
  EXPECT_NE(err[0].find("libvulkan1"), std::string::npos) << "names the package";
  auto strict = test::run_vkterrain("devices", env);
  EXPECT_EQ(strict.exit_code, 1);
  EXPECT_EQ(test::lines(strict.err).size(), 1u) << strict.err;
}

}  // namespace
}  // namespace vkt
