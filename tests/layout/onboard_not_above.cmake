# SPDX-License-Identifier: Apache-2.0
# ctest `layout.onboard_no_eval`: the onboard libraries (what runs on the robot) must not use an
# area above them (AREA, e.g. eval: host/eval, the offline evaluation). Checked three ways, since
# each alone misses a use: a symbol of vkt::AREA:: left undefined in the library (a call), an
# `#include "host/AREA/` in the area's sources (a constant or inline function leaves no symbol),
# and vkt_AREA among the libraries CMake links it with. Fails naming the library or file and
# the first use found.
#   cmake -DAREA=eval -DNM=nm -DLIBS="a.a;b.a" -DSOURCES="dir1;dir2" -DLINKS="vkt_a=x+y;..." -P
cmake_policy(SET CMP0057 NEW)  # if(IN_LIST) in a -P script
foreach(lib ${LIBS})
  execute_process(COMMAND ${NM} -C --undefined-only ${lib} OUTPUT_VARIABLE out
                  RESULT_VARIABLE rc ERROR_QUIET)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${lib}: nm failed (${rc})")
  endif()
  string(REGEX MATCH "[^\n]*vkt::${AREA}::[^\n]*" hit "${out}")
  if(hit)
    get_filename_component(name ${lib} NAME)
    string(STRIP "${hit}" hit)
    message(FATAL_ERROR "${name} uses host/${AREA}: ${hit}")
  endif()
endforeach()
foreach(dir ${SOURCES})
  file(GLOB_RECURSE files ${dir}/*.h ${dir}/*.cpp ${dir}/*.inc)
  foreach(f ${files})
    file(STRINGS ${f} hit REGEX "#include \"host/${AREA}/")
    if(hit)
      list(GET hit 0 first)
      message(FATAL_ERROR "${f} includes host/${AREA}: ${first}")
    endif()
  endforeach()
endforeach()
foreach(entry ${LINKS})  # "target=lib+lib+..."
  string(REGEX REPLACE "=.*" "" target "${entry}")
  string(REGEX REPLACE "^[^=]*=" "" deps "${entry}")
  string(REPLACE "+" ";" deps "${deps}")
  if("vkt_${AREA}" IN_LIST deps)
    message(FATAL_ERROR "${target} links vkt_${AREA}")
  endif()
endforeach()
list(LENGTH LIBS n)
message(STATUS "${n} onboard libraries: no vkt::${AREA}:: symbol, include or link")
