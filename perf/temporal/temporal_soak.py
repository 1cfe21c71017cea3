#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Issue 27 item 5: over a long simulated drive the temporal classifier's resident memory stays
flat and its per-frame time does not grow. Reads a sequence folder (`simulate scans`), classifies
every frame with TerrainClassifier(temporal=True) and prints, per block of 100 frames, the median
and max per-frame time (fusion + classify) and the resident memory (VmRSS) at the block's end.

  PYTHONPATH=build/python /usr/bin/python3 perf/temporal/temporal_soak.py SEQ [--backend cpu]
"""
import argparse
import os
import time

import numpy as np

import vkterrain


def rss_kb():
    for line in open("/proc/self/status"):
        if line.startswith("VmRSS:"):
            return int(line.split()[1])
    return 0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("seq")
    ap.add_argument("--backend", default="cpu")
    ap.add_argument("--block", type=int, default=100)
    args = ap.parse_args()
    poses = np.loadtxt(os.path.join(args.seq, "sensor_poses.txt")).reshape(-1, 3, 4)
    clf = vkterrain.TerrainClassifier(backend=args.backend, temporal=True)
    times = []
    print("| frames | median ms | max ms | resident MB |\n|---|---|---|---|")
    for k, p in enumerate(poses):
        pts = np.fromfile(os.path.join(args.seq, "velodyne", "%06d.bin" % k),
                          np.float32).reshape(-1, 4)
        pose = np.vstack([p, [0, 0, 0, 1]])
        t0 = time.perf_counter()
        clf.classify(pts, pose=pose)
        times.append(1000 * (time.perf_counter() - t0))
        if (k + 1) % args.block == 0:
            b = times[-args.block:]
            print("| %d-%d | %.1f | %.1f | %.1f |" % (k + 2 - args.block, k + 1, np.median(b),
                                                     max(b), rss_kb() / 1024))


if __name__ == "__main__":
    main()
