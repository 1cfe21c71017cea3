# SPDX-License-Identifier: Apache-2.0
# The Python module `vkterrain` (pybind11) and its Dask batch runner, for Debian's interpreter.
#
# It is built for /usr/bin/python3 (VKT_PYTHON), the interpreter Debian's python3-numpy,
# pybind11 and python3-dask serve, even where another python3 comes first on PATH (pyenv's, on
# the development machines, has no NumPy): a module built for that one could not import NumPy.
# Left out, with one message, when the interpreter, NumPy or pybind11 is missing.
#
#   build/python/vkterrain/__init__.py, batch.py, ...   copied from python/vkterrain/
#   build/python/vkterrain/_core.<abi>.so               the bindings (python/src/*.cpp)
# so that `PYTHONPATH=build/python /usr/bin/python3 -c "import vkterrain"` works after the build.
set(VKT_PYTHON /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is built for")

# A sanitizer build leaves it out: an ASan-instrumented extension cannot load into an
# uninstrumented interpreter (ASan must come first in the process), and the host code it binds is
# checked by the C++ suite there (tools/ci-extra.sh asan).
if(VKT_SANITIZE)
  message(STATUS "vkterrain Python module left out: a sanitizer build (VKT_SANITIZE=ON)")
  return()
endif()
if(NOT EXISTS ${VKT_PYTHON})
  message(STATUS "vkterrain Python module left out: no ${VKT_PYTHON} (Debian package python3)")
  return()
endif()
execute_process(COMMAND ${VKT_PYTHON} -c "import numpy" RESULT_VARIABLE vkt_numpy_missing
                OUTPUT_QUIET ERROR_QUIET)
if(vkt_numpy_missing)
  message(STATUS "vkterrain Python module left out: ${VKT_PYTHON} cannot import numpy "
                 "(Debian package python3-numpy)")
  return()
endif()
set(Python_EXECUTABLE ${VKT_PYTHON})
find_package(Python 3 COMPONENTS Interpreter Development.Module QUIET)
if(NOT Python_FOUND)
  message(STATUS "vkterrain Python module left out: no Python headers for ${VKT_PYTHON} "
                 "(Debian package python3-dev, pulled in by pybind11-dev)")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "vkterrain Python module left out: no pybind11 (Debian package pybind11-dev)")
  return()
endif()

set(VKT_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "")
file(GLOB VKT_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(vkterrain_python MODULE ${VKT_PY_SOURCES})
set_target_properties(vkterrain_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${VKT_PYTHON_DIR}/vkterrain)
target_link_libraries(vkterrain_python PRIVATE vkt_host)

# The pure-Python part is copied on every build (cheap), so an edit needs no re-configure.
add_custom_target(vkterrain_python_files ALL
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/vkterrain
          ${VKT_PYTHON_DIR}/vkterrain
  COMMENT "python/vkterrain -> ${VKT_PYTHON_DIR}/vkterrain")
add_dependencies(vkterrain_python vkterrain_python_files)
