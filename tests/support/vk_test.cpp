// SPDX-License-Identifier: Apache-2.0
#include "tests/support/vk_test.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <sstream>

namespace vkt::test {

Context* shared_context() {
  static std::unique_ptr<Context> ctx;
  static bool tried = false;
  if (!tried) {
    tried = true;
    try {
      ctx = std::make_unique<Context>();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "test: no Vulkan context: %s\n", e.what());
    }
  }
  return ctx.get();
}

std::vector<float> random_floats(size_t n, uint32_t seed, float lo, float hi) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(lo, hi);
  std::vector<float> v(n);
  for (auto& x : v) x = d(rng);
  return v;
}

std::vector<uint32_t> random_uints(size_t n, uint32_t seed, uint32_t hi) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<uint32_t> d(0, hi);
  std::vector<uint32_t> v(n);
  for (auto& x : v) x = d(rng);
  return v;
}

template <class R>
static double rel_error(std::span<const float> got, std::span<const R> ref) {
  if (got.size() != ref.size()) return std::numeric_limits<double>::infinity();
  double num = 0, den = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    if (std::isnan(got[i]) || std::isnan(double(ref[i])))
      return std::numeric_limits<double>::infinity();
    double d = double(got[i]) - double(ref[i]);
    num += d * d;
    den += double(ref[i]) * double(ref[i]);
  }
  if (den == 0) return std::sqrt(num);
  return std::sqrt(num / den);
}
double normwise_relative_error(std::span<const float> got, std::span<const double> ref) {
  return rel_error(got, ref);
}
double normwise_relative_error(std::span<const float> got, std::span<const float> ref) {
  return rel_error(got, ref);
}

void VulkanTest::SetUp() {
  ctx_ = shared_context();
  if (!ctx_) {
    if (const char* allow = std::getenv("VKTERRAIN_TEST_ALLOW_NO_VULKAN"); allow && *allow == '1') {
      GTEST_SKIP() << "no Vulkan device (VKTERRAIN_TEST_ALLOW_NO_VULKAN=1)";
    }
    FAIL() << "no Vulkan device: install mesa-vulkan-drivers (lavapipe)";
  }
  messages_at_start_ = Context::validation_message_count();
}

void VulkanTest::TearDown() {
  if (ctx_) {
    EXPECT_EQ(Context::validation_message_count(), messages_at_start_)
        << "the validation layer reported problems (see stderr)";
  }
}

std::string bin_dir() {
  if (const char* d = std::getenv("VKT_BIN_DIR")) return d;
  // Run by hand (ctest sets VKT_BIN_DIR): the binaries are built next to this test executable.
  std::error_code ec;
  std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? "bin" : exe.parent_path().string();
}

std::string temp_root() {
  return (std::filesystem::temp_directory_path() / ("vkterrain-test-" + std::to_string(::getpid())))
      .string();
}

std::string temp_dir(const std::string& name) {
  auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string test = info ? std::string(info->test_suite_name()) + "." + info->name() : "test";
  auto dir = std::filesystem::path(temp_root()) / (test + "-" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

static std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

CommandResult run_vkterrain(const std::string& args, const std::string& env) {
  static int counter = 0;
  std::string base =
      std::filesystem::temp_directory_path() /
      ("vkterrain-cmd-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::string cmd = env + " " + bin_dir() + "/vkterrain " + args + " >" + base + ".out 2>" + base +
                    ".err </dev/null";
  int status = std::system(cmd.c_str());
  CommandResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = slurp(base + ".out");
  r.err = slurp(base + ".err");
  std::filesystem::remove(base + ".out");
  std::filesystem::remove(base + ".err");
  return r;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  for (std::string line; std::getline(s, line);) out.push_back(line);
  return out;
}

}  // namespace vkt::test
