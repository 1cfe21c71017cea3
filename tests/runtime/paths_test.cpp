// SPDX-License-Identifier: Apache-2.0
// VKTERRAIN_PATHS: the code paths the passes take (DeviceInfo::paths), forced to the
// discrete-GPU ones (staging included) or to the CPU-device ones, or left to the device type.
#include <cstdlib>
#include <optional>
#include <string>

#include "tests/support/vk_test.h"

namespace vkt {
namespace {

// Sets VKTERRAIN_PATHS for one scope and puts the old value back.
class PathsEnv {
 public:
  explicit PathsEnv(const char* value) {
    if (const char* v = std::getenv("VKTERRAIN_PATHS")) old_ = v;
    if (value)
      setenv("VKTERRAIN_PATHS", value, 1);
    else
      unsetenv("VKTERRAIN_PATHS");
  }
  ~PathsEnv() {
    if (old_)
      setenv("VKTERRAIN_PATHS", old_->c_str(), 1);
    else
      unsetenv("VKTERRAIN_PATHS");
  }

 private:
  std::optional<std::string> old_;
};

ContextOptions no_cache() {
  ContextOptions o;
  o.pipeline_cache = false;
  return o;
}

class PathsTest : public test::VulkanTest {};

TEST_F(PathsTest, GpuPathsStageAndReportGpu) {
  PathsEnv env("gpu");
  {
    Context c(no_cache());
    EXPECT_EQ(c.info().paths, "gpu");
    EXPECT_FALSE(c.info().cpu_paths());
    EXPECT_TRUE(c.use_staging());
  }
}

TEST_F(PathsTest, DeviceTypeDecidesByDefault) {
  for (const char* v : {static_cast<const char*>(nullptr), "", "device"}) {
    PathsEnv env(v);
    Context c(no_cache());
    EXPECT_EQ(c.info().paths, c.info().type == "cpu" ? "cpu" : "gpu");
    EXPECT_EQ(c.use_staging(), !c.info().unified_memory);
  }
}

TEST_F(PathsTest, CpuPathsOnAnyDevice) {
  PathsEnv env("cpu");
  Context c(no_cache());
  EXPECT_TRUE(c.info().cpu_paths());
  EXPECT_EQ(c.use_staging(), !c.info().unified_memory);
}

TEST_F(PathsTest, UnknownValueIsRefusedInOneLine) {
  PathsEnv env("fast");
  try {
    Context c(no_cache());
    FAIL() << "VKTERRAIN_PATHS=fast was accepted";
  } catch (const VulkanError& e) {
    EXPECT_EQ(std::string(e.what()), "VKTERRAIN_PATHS=fast is not gpu, cpu or device");
  }
}

}  // namespace
}  // namespace vkt
