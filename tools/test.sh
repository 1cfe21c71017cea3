#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The whole test suite after doing all set-up itself: packages, a Release build, then ctest
# on lavapipe with the validation layer on (tests/CMakeLists.txt sets the environment).
# In CI (CI=true) warnings are errors, ROS 1 is installed (the graph test runs), and
# tools/ci-extra.sh follows: the format check, the
# suite's fast areas under ASan + UBSan and a short run of every fuzz target.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
# VKT_BUILD_DIR: relative to the checkout, or absolute.
build="$(cd "$root" && realpath -m -- "${VKT_BUILD_DIR:-build}")"
# CI also installs ROS 1 (setup.sh --ros), so that ros.graph (vkterrain_node in a real roscore
# graph) runs there instead of skipping: about 2.5 min of apt on the 2-core VM (ros/README.md).
# VKT_ROS=1 does the same outside CI.
setup_args=()
if [ "${CI:-}" = true ]; then export VKT_WERROR=${VKT_WERROR:-ON}; fi
if [ "${CI:-}" = true ] || [ "${VKT_ROS:-}" = 1 ]; then setup_args=(--ros); fi
bash "$root/tools/setup.sh" "${setup_args[@]}"
# Every system file the build used must come from a package setup.sh installs (CI guard).
bash "$root/tools/check-packages.sh" "$build" "$root/tools/setup.sh"
cd "$build"
ctest --output-on-failure -j "$(nproc)" "$@"
if [ "${CI:-}" = true ]; then bash "$root/tools/ci-extra.sh"; fi
