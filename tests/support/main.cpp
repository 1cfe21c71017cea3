// main() of every test binary: GoogleTest, plus a final check that the validation layer
// stayed silent for the whole run (a message outside any VulkanTest still fails the binary).
#include <gtest/gtest.h>

#include <cstdio>

#include "runtime/context.h"

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  int result = RUN_ALL_TESTS();
  if (vkt::Context::validation_message_count() != 0) {
    std::fprintf(stderr, "validation layer messages: %llu (see above)\n",
                 static_cast<unsigned long long>(vkt::Context::validation_message_count()));
    return 1;
  }
  return result;
}
