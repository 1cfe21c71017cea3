# perf/bench_*.cpp: one Google Benchmark binary each (bin/bench_*). Speed targets live here,
# never in the unit tests. Results: perf/RESULTS.md.
find_package(benchmark REQUIRED)
file(GLOB VKT_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${VKT_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE vkt_host benchmark::benchmark)
endforeach()
# FFTW (GPL) is the spectral benchmark's peer only, never linked into a vkt_* library.
if(TARGET bench_spectral)
  target_link_libraries(bench_spectral PRIVATE fftw3f)
endif()
