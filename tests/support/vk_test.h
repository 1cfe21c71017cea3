// SPDX-License-Identifier: Apache-2.0
// Test support shared by every test binary: the shared lavapipe context, random inputs,
// error norms, and running the CLI as a user would.
#pragma once
#include <gtest/gtest.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "runtime/vkt.h"

namespace vkt::test {

// One context per test binary (validation on through VKTERRAIN_VALIDATION=1 from ctest).
// Null when Vulkan is unavailable; the VulkanTest fixture turns that into a failure
// (or a skip with VKTERRAIN_TEST_ALLOW_NO_VULKAN=1).
Context* shared_context();

std::vector<float> random_floats(size_t n, uint32_t seed, float lo = -1.0f, float hi = 1.0f);
std::vector<uint32_t> random_uints(size_t n, uint32_t seed, uint32_t hi = 0xffffffffu);

// ||got - ref|| / ||ref|| (2-norms, in double); infinity if any value is NaN or sizes differ.
double normwise_relative_error(std::span<const float> got, std::span<const double> ref);
double normwise_relative_error(std::span<const float> got, std::span<const float> ref);

// Fixture for tests that touch Vulkan: fails the test if it produced validation messages.
class VulkanTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  Context& ctx() { return *ctx_; }

 private:
  Context* ctx_ = nullptr;
  uint64_t messages_at_start_ = 0;
};

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};
// Runs `bin/vkterrain ARGS` (a shell command line; `env` may prefix variables).
CommandResult run_vkterrain(const std::string& args, const std::string& env = "");
std::string bin_dir();
std::string temp_dir(const std::string& name);  // a fresh empty directory for one test
// Where temp_dir() puts its directories: one folder per test process, removed when the binary
// ends (tests/support/main.cpp) unless VKTERRAIN_KEEP_TEST_DIRS=1.
std::string temp_root();
// Lines of `text` (without empty trailing line).
std::vector<std::string> lines(const std::string& text);

}  // namespace vkt::test
