// SPDX-License-Identifier: Apache-2.0
// main() of every test binary: GoogleTest, plus a final check that the validation layer
// stayed silent for the whole run (a message outside any VulkanTest still fails the binary).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "runtime/context.h"
#include "tests/support/vk_test.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  int result = RUN_ALL_TESTS();
  const char* keep = std::getenv("VKTERRAIN_KEEP_TEST_DIRS");
  if (!keep || std::string(keep) != "1") {
    std::error_code ignored;  // a directory still in use must not fail the run
    std::filesystem::remove_all(vkt::test::temp_root(), ignored);
  }
  if (vkt::Context::validation_message_count() != 0) {
    std::fprintf(stderr, "validation layer messages: %llu (see above)\n",
                 static_cast<unsigned long long>(vkt::Context::validation_message_count()));
    return 1;
  }
  return result;
}
