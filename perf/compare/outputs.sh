#!/usr/bin/env bash
# Runs the same scenes through bin/vkterrain: compare.sh BIN OUTDIR. Outputs are deterministic
# (fixed seeds); timing files are listed by compare_trees.sh and compared with timings masked.
set -u
B=$1; D=$2; rm -rf $D; mkdir -p $D
export VK_ICD_FILENAMES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json VKTERRAIN_PROGRESS=0
run() { echo "+ $*" >> $D/log; "$@" > $D/$(echo "$*" | md5sum | cut -c1-8).out 2>>$D/log || echo "rc=$? $*" >> $D/log; }
run $B simulate scan --scene urban --seed 3 --out $D/scan_urban
for be in vulkan cpu; do
  run $B demo --out $D/demo_$be --backend $be
  run $B classify $D/scan_urban/scan.bin --out $D/cls_urban_$be --backend $be
  run $B classify $D/scan_urban/scan.bin --out $D/cls_urban_stop_$be --stop-fraction 0.001 --backend $be
  run $B eval --labels $D/cls_urban_$be/labels.npy --truth $D/scan_urban/truth.npy --json
done
run $B simulate striper --samples 6 --seed 2 --out $D/striper_data
for be in vulkan cpu; do
  run $B striper --data $D/striper_data --out $D/striper_$be --latency-images 0 --backend $be
done
run $B bench table1 --frames 2 --grids 20 --svg $D/t1.svg --markdown $D/t1.md --backend vulkan
run $B bench quality --scenes rural --seeds 1 --train-seeds 1001 --grid-size 40 --backend vulkan
run $B simulate drive --seed 4 --minutes 0.3 --no-png --out $D/drive
run $B fuse --drive $D/drive --out $D/fuse_vulkan --backend vulkan
run $B simulate road --surface B --length 40.96 --seed 5 --out $D/road.npy
for shape in "16 256" "4 1024" "1 4096"; do python3 $(dirname "$0")/house-layout-reshape-npy.py $D/road.npy $D/road_${shape/ /x}.npy $shape; done
for be in vulkan cpu; do
  for shape in 16x256 4x1024 1x4096; do
    run $B features psd --input $D/road_$shape.npy --dx 0.01 --out $D/psd_${shape}_$be.npy --backend $be
    run $B features psd --input $D/road_$shape.npy --dx 0.01 --window hann --bins 0:35:0.1 --out $D/psdb_${shape}_$be.npy --backend $be
  done
  run $B features cells $D/scan_urban/scan.bin --out $D/cells_$be.npy --backend $be
  run $B features glcm --input $D/drive/camera.npy --levels 32 --average --out $D/glcm_$be.npy --backend $be
done
