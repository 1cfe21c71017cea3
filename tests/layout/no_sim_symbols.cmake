# SPDX-License-Identifier: Apache-2.0
# ctest `onboard_no_sim`: the onboard libraries (what runs on the robot) must not use the
# simulators. Fails naming the library and the first vkt::sim:: symbol it leaves undefined.
#   cmake -DNM=nm -DLIBS="a.a;b.a" -P no_sim_symbols.cmake
foreach(lib ${LIBS})
  execute_process(COMMAND ${NM} -C --undefined-only ${lib} OUTPUT_VARIABLE out
                  RESULT_VARIABLE rc ERROR_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${lib}: nm failed (${rc})")
  endif()
  string(REGEX MATCH "[^\n]*vkt::sim::[^\n]*" hit "${out}")
  if(hit)
    get_filename_component(name ${lib} NAME)
    string(STRIP "${hit}" hit)
    message(FATAL_ERROR "${name} uses the simulator: ${hit}")
  endif()
endforeach()
list(LENGTH LIBS n)
message(STATUS "${n} onboard libraries, no vkt::sim:: symbol used")
