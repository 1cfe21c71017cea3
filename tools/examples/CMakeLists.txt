# SPDX-License-Identifier: Apache-2.0
# Example programs of the library API, built into bin/ and run by the tests (tests/mrf).
add_executable(example_onboard onboard.cpp)
# The simulator only makes its input scan when no file is given; the library is vkt_mrf.
target_link_libraries(example_onboard PRIVATE vkt_mrf vkt_sim)
if(TARGET test_mrf)
  add_dependencies(test_mrf example_onboard)
endif()
