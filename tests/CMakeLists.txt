# SPDX-License-Identifier: Apache-2.0
# One GoogleTest binary per folder (tests/<area>/*_test.cpp -> test_<area>), run on lavapipe
# with the validation layer on: any validation message fails the test. ctest lists every
# GoogleTest case as its own test, named <area>.<Suite>.<Case> and labelled <area>, so a failure
# names its case (`ctest -R mrf` or `ctest -L mrf` still runs an area).
vkt_find_package(GTest libgtest-dev)
include(GoogleTest)
file(GLOB VKT_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(vkt_test_support STATIC ${VKT_TEST_SUPPORT})
target_link_libraries(vkt_test_support PUBLIC vkt_runtime GTest::gtest)

# The sanitizer run (tools/ci-extra.sh asan) turns the layer off: the Release run has checked the
# Vulkan usage already, and the layer's own cost is not what that run is for.
option(VKT_TEST_VALIDATION "Run the tests with the Vulkan validation layer on" ON)
if(VKT_TEST_VALIDATION)
  set(VKT_TEST_VALIDATION_VALUE 1)
else()
  set(VKT_TEST_VALIDATION_VALUE 0)
endif()
set(VKT_LVP_ICD /usr/share/vulkan/icd.d/lvp_icd.x86_64.json)
set(VKT_TEST_ENV
    "VK_ICD_FILENAMES=${VKT_LVP_ICD}"
    "VKTERRAIN_VALIDATION=${VKT_TEST_VALIDATION_VALUE}"
    "VKTERRAIN_PIPELINE_CACHE=${CMAKE_BINARY_DIR}/pipeline-cache"
    "VKTERRAIN_PROGRESS=0"
    "VKT_BIN_DIR=${CMAKE_BINARY_DIR}/bin"
    "VKT_SOURCE_DIR=${CMAKE_SOURCE_DIR}"
    "ASAN_OPTIONS=detect_leaks=0")

# Links lib into target when one of srcs includes a header under prefix.
function(vkt_link_if_included target srcs prefix lib)
  foreach(src ${srcs})
    file(STRINGS ${src} uses REGEX "#include \"${prefix}")
    if(uses)
      target_link_libraries(${target} PRIVATE ${lib})
      return()
    endif()
  endforeach()
endfunction()

set(VKT_TEST_ENV_SCRIPT "")
set(VKT_CPU_ONLY_TEST_AREAS common io eval sensors ros)
file(GLOB VKT_TEST_AREAS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${VKT_TEST_AREAS})
  get_filename_component(area ${dir} NAME)
  if(NOT IS_DIRECTORY ${dir} OR area STREQUAL "support")
    continue()
  endif()
  file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  if(NOT srcs)
    continue()
  endif()
  add_executable(test_${area} ${srcs})
  # A test folder links its own area's library (and what that uses), so a half-finished
  # file elsewhere in host/ does not stop it building; tests/cli links everything.
  if(TARGET vkt_${area})
    target_link_libraries(test_${area} PRIVATE vkt_test_support vkt_${area})
  elseif(area STREQUAL "runtime")
    target_link_libraries(test_${area} PRIVATE vkt_test_support vkt_selfcheck)
  else()  # e.g. tests/cli: drives bin/vkterrain, links only the runtime
    target_link_libraries(test_${area} PRIVATE vkt_test_support vkt_runtime nlohmann_json::nlohmann_json)
  endif()
  # Tests that make their scenes with the simulators (e.g. the fusion tests' simulated drives),
  # score with the evaluation area or check the experiments link those too; the onboard
  # libraries never do.
  vkt_link_if_included(test_${area} "${srcs}" "host/sim/" vkt_sim)
  vkt_link_if_included(test_${area} "${srcs}" "host/eval/" vkt_eval)
  vkt_link_if_included(test_${area} "${srcs}" "perf/repro/" vkt_experiments)
  # Test folders that run bin/vkterrain (through run_vkterrain) rebuild it first, so that a
  # `--target test_<area>` build never tests a stale binary.
  foreach(src ${srcs})
    file(STRINGS ${src} runs_cli REGEX "run_vkterrain")
    if(runs_cli)
      add_dependencies(test_${area} vkterrain)
      break()
    endif()
  endforeach()
  # One process per case: main() still fails a process whose case made the validation layer
  # speak. PRE_TEST: the cases are listed when ctest runs, not at build time, so a build never
  # runs a test binary (and a sanitizer build lists its cases the same way).
  gtest_discover_tests(test_${area} TEST_PREFIX "${area}." DISCOVERY_MODE PRE_TEST
                       DISCOVERY_TIMEOUT 60 TEST_LIST test_${area}_cases
                       PROPERTIES LABELS ${area} TIMEOUT 600)
  string(APPEND VKT_TEST_ENV_SCRIPT "if(test_${area}_cases)\n"
         "  set_tests_properties(\${test_${area}_cases} PROPERTIES ENVIRONMENT [==[${VKT_TEST_ENV}]==])\n"
         "endif()\n")
  # The same cases with every pass on the path a discrete GPU takes (VKTERRAIN_PATHS=gpu:
  # staging copies, the shared-memory FFT, atomic GLCM counts, ...), label gpu_paths: one
  # process per area (not per case, to keep CI's time), the areas without a Vulkan pass left out.
  if(NOT area IN_LIST VKT_CPU_ONLY_TEST_AREAS)
    add_test(NAME gpu_paths.${area} COMMAND test_${area})
    set_tests_properties(gpu_paths.${area} PROPERTIES
                         ENVIRONMENT "${VKT_TEST_ENV};VKTERRAIN_PATHS=gpu" LABELS gpu_paths
                         TIMEOUT 1200)
  endif()
endforeach()

# The environment goes on once ctest has listed the cases: gtest_discover_tests would split a
# list-valued property (CMake 3.25), and a bracket argument keeps the list one value.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/test_environment.cmake "${VKT_TEST_ENV_SCRIPT}")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
             ${CMAKE_CURRENT_BINARY_DIR}/test_environment.cmake)

# tools/gpu-check.sh in its short mode (on lavapipe, a few small cases of every step), so that
# the one command a GPU machine runs cannot rot; label gpu_check. Its quick mode runs the
# benchmarks, so the case exists only where they are built (the sanitizer and fuzz builds leave
# them out).
if(VKT_BUILD_PERF)
  add_test(NAME gpu_check_quick
           COMMAND bash ${CMAKE_SOURCE_DIR}/tools/gpu-check.sh ${CMAKE_BINARY_DIR}/gpu-check-quick --quick)
  set_tests_properties(gpu_check_quick PROPERTIES ENVIRONMENT "${VKT_TEST_ENV}" LABELS gpu_check
                       TIMEOUT 900)
endif()

if(VKT_FUZZ)
  add_subdirectory(fuzz)
endif()

# vkterrain_node in a real ROS 1 graph (tests/ros/graph_test.py: roscore on the loopback
# address, rosbag play, the CLI's labels compared byte for byte); skipped (77, one line) where
# ROS 1 or the node is absent. test_ros builds the CLI and the node it runs.
add_test(NAME ros.graph COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/ros/graph_test.py)
set_tests_properties(ros.graph PROPERTIES ENVIRONMENT "${VKT_TEST_ENV}" LABELS ros
                     SKIP_RETURN_CODE 77 TIMEOUT 900)
if(TARGET test_ros)
  target_link_libraries(test_ros PRIVATE vkt_ros_bag)
  add_dependencies(test_ros vkterrain)
  if(TARGET vkterrain_node)
    add_dependencies(test_ros vkterrain_node)
  endif()
endif()

# The CI package guard's own test (tools/check-packages.sh, run by tools/test.sh after the build).
add_test(NAME tools.check_packages COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_packages_test.sh)
set_tests_properties(tools.check_packages PROPERTIES ENVIRONMENT "${VKT_TEST_ENV}"
                     SKIP_RETURN_CODE 77 TIMEOUT 300)
# The licence-line fixer and check (tools/spdx.py: tools/format.sh --spdx and --check).
add_test(NAME tools.spdx COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/spdx_test.sh)
set_tests_properties(tools.spdx PROPERTIES ENVIRONMENT "${VKT_TEST_ENV}" LABELS tools TIMEOUT 60)

# The onboard libraries never use the simulators (the simulators and the experiments use them).
set(VKT_ONBOARD_AREAS io common grid mrf spectral texture classify fusion striper sensors)
set(onboard_libs "")
foreach(area ${VKT_ONBOARD_AREAS})
  list(APPEND onboard_libs $<TARGET_FILE:vkt_${area}>)
endforeach()
add_test(NAME layout.onboard_no_sim
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DLIBS=${onboard_libs}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/layout/no_sim_symbols.cmake)

# Nor the evaluation area (host/eval: truth rules, scoring, recipe choice), which sits above them
# (the CLI, the experiments and the tests may use it): by symbol, by include and by link. The
# three layout.eval_check_* cases run the same check on the experiments, which do use it, so
# that each of its three ways is seen to fail.
function(vkt_link_list out)
  set(list "")
  foreach(target ${ARGN})
    list(APPEND list "${target}=$<JOIN:$<TARGET_PROPERTY:${target},LINK_LIBRARIES>,+>")
  endforeach()
  set(${out} "${list}" PARENT_SCOPE)
endfunction()
set(onboard_targets "")
set(onboard_sources "")
foreach(area ${VKT_ONBOARD_AREAS})
  list(APPEND onboard_targets vkt_${area})
  list(APPEND onboard_sources ${CMAKE_SOURCE_DIR}/host/${area})
endforeach()
vkt_link_list(onboard_links ${onboard_targets})
set(VKT_NOT_ABOVE ${CMAKE_CURRENT_SOURCE_DIR}/layout/onboard_not_above.cmake)
add_test(NAME layout.onboard_no_eval
         COMMAND ${CMAKE_COMMAND} -DAREA=eval -DNM=${CMAKE_NM} "-DLIBS=${onboard_libs}"
                 "-DSOURCES=${onboard_sources}" "-DLINKS=${onboard_links}" -P ${VKT_NOT_ABOVE})
function(vkt_eval_check name expect definition)
  add_test(NAME layout.eval_check_${name}
           COMMAND ${CMAKE_COMMAND} -DAREA=eval -DNM=${CMAKE_NM} "${definition}" -P ${VKT_NOT_ABOVE})
  set_tests_properties(layout.eval_check_${name} PROPERTIES PASS_REGULAR_EXPRESSION "${expect}")
endfunction()
vkt_link_list(experiments_links vkt_experiments)
# The expected text may wrap where the checkout's path is long (cmake breaks message lines).
vkt_eval_check(symbols "libvkt_experiments.a uses host/eval:" "-DLIBS=$<TARGET_FILE:vkt_experiments>")
vkt_eval_check(includes "includes host/eval:[ \n]+#include" "-DSOURCES=${CMAKE_SOURCE_DIR}/perf/repro")
vkt_eval_check(links "vkt_experiments links vkt_eval" "-DLINKS=${experiments_links}")

# tests/python: pytest with Debian's interpreter (VKT_PYTHON, python/CMakeLists.txt), the one the
# module is built for, whatever python3 comes first on PATH; the environment above, plus the
# module's directory.
if(TARGET vkterrain_python)
  execute_process(COMMAND ${VKT_PYTHON} -c "import pytest" RESULT_VARIABLE vkt_pytest_missing
                  OUTPUT_QUIET ERROR_QUIET)
  if(vkt_pytest_missing)
    message(STATUS "Python tests left out: ${VKT_PYTHON} cannot import pytest "
                   "(Debian package python3-pytest)")
  else()
    add_test(NAME python COMMAND ${VKT_PYTHON} -m pytest -q -p no:cacheprovider
                                 ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python PROPERTIES
                         ENVIRONMENT "${VKT_TEST_ENV};PYTHONPATH=${VKT_PYTHON_DIR}" TIMEOUT 1200)
  endif()
endif()
