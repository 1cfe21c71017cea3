#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Runs the same scenes through one tree's bin/vkterrain, so that two trees' outputs can be
# compared byte for byte (perf/compare/compare.py):
#   bash perf/compare/outputs.sh BIN OUTDIR
# Outputs are deterministic (fixed seeds); compare.py masks the timings in what prints them.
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
# Every classify option off its default, the tiled sweeps, many scans through one classifier.
run $B classify $D/scan_urban/scan.bin --out $D/cls_options_cpu --backend cpu --model sim --grid-size 60 --cell 0.4 --alpha 1.2 --sweeps 40 --t0 2 --rate 0.9 --tmin 0.1 --stop-fraction 0.01 --neighbourhood 4 --schedule synchronous --seed 5
run $B classify $D/scan_urban/scan.bin --out $D/cls_tiled_vulkan --backend vulkan --model sim --sweep-kernel tiled --stop-every 2 --stop-fraction 0.02
run $B simulate scan --scene rural --seed 4 --out $D/scan_rural
mkdir -p $D/many && cp $D/scan_urban/scan.bin $D/many/urban.bin && cp $D/scan_rural/scan.bin $D/many/rural.bin
run $B classify $D/many --out $D/cls_many_cpu --backend cpu
# The Python module beside the binary (BIN/../python), when it was built: the classifier with
# the same options, and the Dask runner on one local worker.
if [ -d "$(dirname "$B")/../python/vkterrain" ]; then
  ln -s "$(cd "$(dirname "$B")/../python" && pwd)" $D/python  # D is masked in the comparison
  run env PYTHONPATH=$D/python /usr/bin/python3 -c "import sys, vkterrain as v; c = v.TerrainClassifier(model='sim', backend='cpu', grid_size=60.0, cell=0.4, alpha=1.2, sweeps=40, t0=2.0, rate=0.9, tmin=0.1, stop_fraction=0.01, neighbourhood=4, schedule='synchronous', seed=5); r = c.classify(v.read_points(sys.argv[1])); v.write_outputs(sys.argv[2], r.labels, c.cell)" $D/scan_urban/scan.bin $D/py_options_cpu
  run env PYTHONPATH=$D/python /usr/bin/python3 -m vkterrain.batch $D/many --out $D/batch_many_cpu --backend cpu --scheduler local:1
fi
run $B simulate striper --samples 6 --seed 2 --out $D/striper_data
for be in vulkan cpu; do
  run $B striper --data $D/striper_data --out $D/striper_$be --latency-images 0 --backend $be
done
run $B bench table1 --frames 2 --grids 20 --svg $D/t1.svg --markdown $D/t1.md --backend vulkan
run $B bench quality --scenes rural --seeds 1 --train-seeds 1001 --grid-size 40 --backend vulkan
run $B simulate drive --seed 4 --minutes 0.3 --no-png --out $D/drive
run $B fuse --drive $D/drive --out $D/fuse_vulkan --backend vulkan
run $B simulate road --surface B --length 40.96 --seed 5 --out $D/road.npy
for shape in "16 256" "4 1024" "1 4096"; do python3 $(dirname "$0")/reshape_npy.py $D/road.npy $D/road_${shape/ /x}.npy $shape; done
for be in vulkan cpu; do
  for shape in 16x256 4x1024 1x4096; do
    run $B features psd --input $D/road_$shape.npy --dx 0.01 --out $D/psd_${shape}_$be.npy --backend $be
    run $B features psd --input $D/road_$shape.npy --dx 0.01 --window hann --bins 0:35:0.1 --out $D/psdb_${shape}_$be.npy --backend $be
  done
  run $B features cells $D/scan_urban/scan.bin --out $D/cells_$be.npy --backend $be
  run $B features glcm --input $D/drive/camera.npy --levels 32 --average --out $D/glcm_$be.npy --backend $be
done
