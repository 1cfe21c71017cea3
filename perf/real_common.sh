# SPDX-License-Identifier: Apache-2.0
# Sourced by the perf scripts that run on the real scans beside Patchwork++ (real_lidar.sh,
# real_terrain_speed.sh): `real_setup NAME DATA_SUBDIR BUILD` skips the script with one line when
# ../shared (the data, Patchwork++) is absent, else sets shared, data, vkt, work (a temporary
# directory removed on exit) and pwpp (PWPP_DRIVER, or Patchwork++ built into work), and runs
# Vulkan on lavapipe unless VK_ICD_FILENAMES says otherwise.
real_setup() {
  local name=$1 subdir=$2 build=$3
  shared=$(cd .. && pwd)/shared
  data=$shared/data/real
  if [ ! -d "$data/$subdir" ] || [ ! -f "$shared/peers/build-patchworkpp.sh" ]; then
    echo "$name: skipped: $shared (real scans, Patchwork++) is absent"
    exit 0
  fi
  vkt=$build/bin/vkterrain
  export VK_ICD_FILENAMES=${VK_ICD_FILENAMES:-/usr/share/vulkan/icd.d/lvp_icd.x86_64.json}
  export VKTERRAIN_PROGRESS=0
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  pwpp=${PWPP_DRIVER:-$(bash "$shared/peers/build-patchworkpp.sh" "$work/pwpp" | tail -1)}
}
