# SPDX-License-Identifier: Apache-2.0
# perf/bench_*.cpp: one Google Benchmark binary each (bin/bench_*). Speed targets live here,
# never in the unit tests. Results: perf/RESULTS.md.
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "vkterrain: benchmarks left out: Google Benchmark not found (Debian package libbenchmark-dev)")
  return()
endif()
# FFTW (GPL) is the spectral benchmark's peer only, never linked into a vkt_* library; without
# it bench_spectral is left out.
find_library(VKT_FFTW3F fftw3f)
find_path(VKT_FFTW3_INCLUDE fftw3.h)
file(GLOB VKT_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${VKT_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  if(name STREQUAL "bench_spectral" AND NOT (VKT_FFTW3F AND VKT_FFTW3_INCLUDE))
    message(STATUS "vkterrain: bench_spectral left out: FFTW not found (Debian package libfftw3-dev)")
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE vkt_host benchmark::benchmark)
endforeach()
if(TARGET bench_spectral)
  target_include_directories(bench_spectral PRIVATE ${VKT_FFTW3_INCLUDE})
  target_link_libraries(bench_spectral PRIVATE ${VKT_FFTW3F})
endif()
# bench_node times the ROS node's core (ros/core, no ROS needed) against the classifier.
if(TARGET bench_node)
  target_link_libraries(bench_node PRIVATE vkt_ros)
  target_include_directories(bench_node PRIVATE ${CMAKE_SOURCE_DIR})
endif()
