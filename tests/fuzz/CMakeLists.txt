# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets for the parsers, one per tests/fuzz/fuzz_*.cpp (configure with
# CC=clang CXX=clang++ -DVKT_FUZZ=ON; tools/ci-extra.sh fuzz builds and runs every one):
#   build/bin/fuzz_point_cloud -max_total_time=600 corpus/
# Each links the I/O library's sources, built here with the fuzzer and sanitizer instrumentation,
# plus the one reader of another area it fuzzes (VKT_FUZZ_EXTRA_<name>).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VKT_FUZZ needs clang (libFuzzer)")
endif()
file(GLOB VKT_IO_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/io/*.cpp)
set(VKT_FUZZ_EXTRA_fuzz_calibration ${CMAKE_SOURCE_DIR}/host/striper/calibration.cpp)
set(VKT_FUZZ_EXTRA_fuzz_class_model ${CMAKE_SOURCE_DIR}/host/grid/class_model.cpp
                                    ${CMAKE_SOURCE_DIR}/host/grid/cell_feature_table.cpp)
file(GLOB VKT_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${VKT_FUZZ_TARGETS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${name}.cpp ${VKT_IO_FUZZ_SOURCES} ${VKT_FUZZ_EXTRA_${name}})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR} ${LZF_INCLUDE_DIR})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined -g)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE PNG::PNG ${LZF_LIBRARY} nlohmann_json::nlohmann_json)
endforeach()
# The PointCloud2 reader of the ROS node and bag input (no ROS type in it).
target_sources(fuzz_cloud2 PRIVATE ${CMAKE_SOURCE_DIR}/ros/core/cloud2.cpp)
