#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# vkterrain set-up: installs the Debian 12 packages the project needs (as root, idempotent,
# skipping what is already there), then configures and builds with CMake.
#   bash tools/setup.sh            # packages + Release build of everything in ./build
#   bash tools/setup.sh vkterrain  # ... of the named targets only (tools/vkt: the CLI alone)
#   VKT_BUILD_TYPE=Debug VKT_BUILD_DIR=build-debug bash tools/setup.sh
#   VKT_SANITIZE=ON VKT_BUILD_DIR=build-asan bash tools/setup.sh   # ASan + UBSan
#   VKT_WERROR=ON bash tools/setup.sh   # warnings are errors (CI)
#   bash tools/setup.sh --ros [targets]  # also the Debian ROS 1 packages: ros/ (vkterrain_node,
#                                        # the graph test) builds where they are (ROS_PACKAGES)
# clang and libclang-rt-14-dev: the libFuzzer targets (tools/ci-extra.sh fuzz); python3:
# perf/run.sh's tables.
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  build-essential cmake pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers vulkan-tools
  glslang-tools glslang-dev spirv-tools
  libeigen3-dev libglm-dev libgtest-dev libgmock-dev libbenchmark-dev
  libsvm-dev liblzf-dev libpng-dev libcli11-dev nlohmann-json3-dev
  libfftw3-dev
  clang-format ccache
  clang libclang-rt-14-dev python3
  pybind11-dev python3-dev python3-pybind11 python3-numpy python3-pytest
  python3-dask python3-distributed python3-venv python3-pip python3-setuptools
)
# Debian 12's ROS 1 (Noetic-era roscpp 1.15): the node, bag input through librosbag, roscore and
# `rosbag` for the graph test. Installed with --ros (tools/test.sh passes it in CI).
ROS_PACKAGES=(
  ros-core-dev libroscpp-dev librosbag-dev libtf2-ros-dev libsensor-msgs-dev libnav-msgs-dev
  ros-core python3-rosbag python3-rostest python3-sensor-msgs python3-nav-msgs
)
if [ "${1:-}" = --ros ]; then
  shift
  PACKAGES+=("${ROS_PACKAGES[@]}")
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: missing Debian packages (${missing[*]}); run this script as root" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

BUILD_DIR=${VKT_BUILD_DIR:-build}
BUILD_TYPE=${VKT_BUILD_TYPE:-Release}
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE="$BUILD_TYPE" \
  -DVKT_SANITIZE="${VKT_SANITIZE:-OFF}" -DVKT_WERROR="${VKT_WERROR:-OFF}" >/dev/null
if [ "$#" -gt 0 ]; then
  cmake --build "$BUILD_DIR" -j "$(nproc)" --target "$@"
else
  cmake --build "$BUILD_DIR" -j "$(nproc)"
fi
