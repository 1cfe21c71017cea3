// SPDX-License-Identifier: Apache-2.0
// Progress prints a percent-and-rate line only when enabled (stderr a terminal, or forced).
#include "host/common/progress.h"

#include <cstdlib>

#include "tests/support/vk_test.h"

namespace vkt {
namespace {

std::string run_progress(const char* mode) {
  setenv("VKTERRAIN_PROGRESS", mode, 1);
  ::testing::internal::CaptureStderr();
  {
    Progress p("sweeps", 10, "sweeps");
    for (int i = 0; i < 10; ++i) p.advance();
  }
  return ::testing::internal::GetCapturedStderr();
}

TEST(Progress, QuietWhenNotATerminal) { EXPECT_EQ(run_progress("0"), ""); }

TEST(Progress, ShowsPercentAndRateWhenEnabled) {
  std::string out = run_progress("1");
  EXPECT_NE(out.find("sweeps"), std::string::npos);
  EXPECT_NE(out.find("100.0%"), std::string::npos) << out;
  EXPECT_NE(out.find("sweeps/s"), std::string::npos) << out;
}

}  // namespace
}  // namespace vkt
