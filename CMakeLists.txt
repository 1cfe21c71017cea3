# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.22)
project(vkterrain VERSION 0.1.0 LANGUAGES C CXX)

# Layout (see README "For developers"):
#   shaders/*.comp      -> compiled to SPIR-V, validated, embedded in vkt_runtime
#   runtime/*.cpp       -> vkt_runtime (the thin Vulkan runtime)
#   host/<area>/*.cpp   -> vkt_host (algorithms: CPU references + Vulkan orchestration)
#   perf/repro/*.cpp    -> vkt_experiments (the papers' tables and plots, quality studies)
#   tools/vkterrain/    -> bin/vkterrain (the CLI)
#   tests/<area>/       -> one GoogleTest binary per area, one ctest entry each
#   perf/bench_*.cpp    -> one Google Benchmark binary each
# New files are picked up by globs: add a file, re-run cmake (CONFIGURE_DEPENDS does it).

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# The static libraries are also linked into the Python module (python/), a shared object:
# position-independent code everywhere (on x86-64 it costs nothing measurable against -fPIE).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(VKT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VKT_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(VKT_BUILD_TESTS "Build the tests" ON)
option(VKT_BUILD_PERF "Build the benchmarks" ON)
option(VKT_WERROR "Treat compiler warnings as errors (CI turns it on: tools/test.sh with CI=true)" OFF)

# ccache, where installed, makes rebuilds (and builds of a second checkout) cheap on 2 cores.
find_program(VKT_CCACHE ccache)
if(VKT_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  # The sloppiness lets ccache cache files built with the CLI's precompiled header; the base
  # directory makes paths relative to the checkout, so a second checkout (a git worktree) hits
  # the cache the first one filled.
  set(VKT_CCACHE_LAUNCH ${CMAKE_COMMAND} -E env CCACHE_SLOPPINESS=pch_defines,time_macros
                        CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} ${VKT_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${VKT_CCACHE_LAUNCH})
  set(CMAKE_C_COMPILER_LAUNCHER ${VKT_CCACHE_LAUNCH})
endif()

# -ffp-contract=off: no silent fma contraction, so CPU references match shaders bit for bit.
add_compile_options(-ffp-contract=off -Wall -Wextra -Wno-unused-parameter -Wno-missing-field-initializers)
# Release builds at -O2, set as the Release flags so that no second -O overrides CMake's -O3:
# side by side on the CPU references (perf/results/build_flags.md), -O3 was no faster (geometric
# mean of CPU time 1.00 over 7 benchmarks, within the noise), and at -O2 the figures stay
# comparable with every one recorded so far; GCC 12 at -O3 also warns falsely (-Wrestrict inside
# std::string, host/mrf/evaluate.cpp), which VKT_WERROR would stop on.
string(REPLACE "-O3" "-O2" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")
string(REPLACE "-O3" "-O2" CMAKE_C_FLAGS_RELEASE "${CMAKE_C_FLAGS_RELEASE}")
if(VKT_WERROR)
  add_compile_options(-Werror)
endif()
if(VKT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/Dependencies.cmake)
include(cmake/Shaders.cmake)

# ---- runtime ---------------------------------------------------------------
file(GLOB VKT_RUNTIME_SOURCES CONFIGURE_DEPENDS runtime/*.cpp)
add_library(vkt_runtime STATIC ${VKT_RUNTIME_SOURCES} ${VKT_SHADER_SOURCES})
target_include_directories(vkt_runtime PUBLIC ${CMAKE_SOURCE_DIR} ${VULKAN_HEADERS_DIR}
                                               ${VKT_SHADER_INCLUDE_DIR})
# We load libvulkan.so.1 ourselves (runtime/vk_loader), so that a machine without a loader
# gets a clear message instead of a dynamic-linker failure.
target_compile_definitions(vkt_runtime PUBLIC VK_NO_PROTOTYPES)
target_link_libraries(vkt_runtime PUBLIC Threads::Threads ${CMAKE_DL_LIBS})
add_dependencies(vkt_runtime vkt_shaders)

# ---- host algorithms -------------------------------------------------------
# One static library per capability folder: host/<area>/*.cpp -> vkt_<area>. Its
# host/<area>/CMakeLists.txt names the other areas it uses: vkt_area(<area> DEPENDS io ...).
# vkt_host links them all (the CLI and the benchmarks use it).
add_library(vkt_deps INTERFACE)
target_include_directories(vkt_deps INTERFACE ${CMAKE_SOURCE_DIR} ${SVM_INCLUDE_DIR}
                                              ${LZF_INCLUDE_DIR} ${GLM_INCLUDE_DIR})
target_link_libraries(vkt_deps INTERFACE vkt_runtime Eigen3::Eigen nlohmann_json::nlohmann_json
                                         PNG::PNG ${SVM_LIBRARY} ${LZF_LIBRARY})
set(VKT_AREAS "" CACHE INTERNAL "")
function(vkt_area name)
  cmake_parse_arguments(A "" "" "DEPENDS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(srcs)
    add_library(vkt_${name} STATIC ${srcs})
    set(scope PUBLIC)
  else()
    add_library(vkt_${name} INTERFACE)
    set(scope INTERFACE)
  endif()
  target_link_libraries(vkt_${name} ${scope} vkt_deps)
  foreach(dep ${A_DEPENDS})
    target_link_libraries(vkt_${name} ${scope} vkt_${dep})
  endforeach()
  set(VKT_AREAS ${VKT_AREAS} ${name} CACHE INTERNAL "")
endfunction()
file(GLOB VKT_HOST_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/*)
foreach(dir ${VKT_HOST_DIRS})
  if(EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
add_subdirectory(perf/repro)  # vkt_experiments (tables, plots, quality studies)
add_library(vkt_host INTERFACE)
foreach(area ${VKT_AREAS})
  target_link_libraries(vkt_host INTERFACE vkt_${area})
endforeach()

# ---- ROS (ros/: the PointCloud2 core, bag input; the node where ROS 1 is found) ----
add_subdirectory(ros)

# ---- CLI -------------------------------------------------------------------
file(GLOB VKT_CLI_SOURCES CONFIGURE_DEPENDS tools/vkterrain/*.cpp)
add_executable(vkterrain ${VKT_CLI_SOURCES})
target_link_libraries(vkterrain PRIVATE vkt_host vkt_ros_bag CLI11::CLI11)
# CLI11 is header-only and heavy: every command file parsed it again, and together they were
# most of the CLI's build time (issue 15: the demo's first build). One precompiled header.
target_precompile_headers(vkterrain PRIVATE <CLI/CLI.hpp> <nlohmann/json.hpp>)

# ---- Python module (python/: pybind11, for Debian's /usr/bin/python3) -----------
add_subdirectory(python)

# ---- tests -----------------------------------------------------------------
if(VKT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- benchmarks ------------------------------------------------------------
if(VKT_BUILD_PERF)
  add_subdirectory(perf)
endif()
add_subdirectory(tools/examples)
