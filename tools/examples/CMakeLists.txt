# Example programs of the library API, built into bin/ and run by the tests (tests/mrf).
add_executable(example_onboard onboard.cpp)
target_link_libraries(example_onboard PRIVATE vkt_mrf)
if(TARGET test_mrf)
  add_dependencies(test_mrf example_onboard)
endif()
