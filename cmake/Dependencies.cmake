# SPDX-License-Identifier: Apache-2.0
# The system libraries and tools the build uses, each found with the Debian package that
# provides it (tools/setup.sh installs them all; tools/check-packages.sh checks that list).
# A required one that is missing stops configure with one line naming its package; one that
# only a benchmark or a peer comparison needs leaves that target out with one line.

# vkt_missing(<what> <debian-package>): stop configure, naming the package to install.
function(vkt_missing what package)
  message(FATAL_ERROR "vkterrain: ${what} not found (Debian package ${package})")
endfunction()

# vkt_find_path(<var> <debian-package> <header> [PATH_SUFFIXES ...])
macro(vkt_find_path var package header)
  find_path(${var} NAMES ${header} ${ARGN})
  if(NOT ${var})
    vkt_missing("${header}" ${package})
  endif()
endmacro()

# vkt_find_library(<var> <debian-package> <name>)
macro(vkt_find_library var package name)
  find_library(${var} NAMES ${name})
  if(NOT ${var})
    vkt_missing("lib${name}" ${package})
  endif()
endmacro()

# vkt_find_program(<var> <debian-package> <program>)
macro(vkt_find_program var package program)
  find_program(${var} ${program})
  if(NOT ${var})
    vkt_missing("${program}" ${package})
  endif()
endmacro()

# vkt_find_package(<name> <debian-package> [find_package arguments...])
macro(vkt_find_package name package)
  find_package(${name} ${ARGN} QUIET)
  if(NOT ${name}_FOUND)
    vkt_missing("${name}" ${package})
  endif()
endmacro()

find_package(Threads REQUIRED)
vkt_find_package(Eigen3 libeigen3-dev 3.3 NO_MODULE)
vkt_find_package(nlohmann_json nlohmann-json3-dev 3)
vkt_find_package(CLI11 libcli11-dev CONFIG)
vkt_find_package(PNG libpng-dev)
vkt_find_library(SVM_LIBRARY libsvm-dev svm)
vkt_find_path(SVM_INCLUDE_DIR libsvm-dev libsvm/svm.h)
vkt_find_library(LZF_LIBRARY liblzf-dev lzf)
vkt_find_path(LZF_INCLUDE_DIR liblzf-dev lzf.h PATH_SUFFIXES liblzf)
vkt_find_path(GLM_INCLUDE_DIR libglm-dev glm/glm.hpp)
vkt_find_path(VULKAN_HEADERS_DIR libvulkan-dev vulkan/vulkan.h)
vkt_find_program(GLSLANG_VALIDATOR glslang-tools glslangValidator)
vkt_find_program(SPIRV_VAL spirv-tools spirv-val)
