#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Truth rule v2 (issue 25) written out plainly in NumPy, the reference `vkterrain truth` must equal.

  truth_rule_v2.py SCAN LABELS --out truth.npy            the reference truth of one scan
  truth_rule_v2.py --vkterrain BIN SCAN LABELS [SCAN LABELS ...]
      runs `BIN truth --rule v2` on each scan and compares it with the reference cell for cell;
      exit 0 when every scan is equal, 1 when one differs, 77 when NumPy is missing

SCAN: KITTI .bin (float32 x, y, z, remission) or .npy (N x 3 or N x 4); LABELS: SemanticKITTI
.label (uint32, low 16 bits the raw id) or .npy of learning ids. Grid of host/grid/grid_spec.h
(100 m, 0.5 m cells, row = floor((half - x) * inv_cell) in float32).

The rule (host/grid/README.md "Truth from labels"): ground-road = road, parking, sidewalk
(learning ids 9, 10, 11; lane marking is road), ground-rough = other-ground, terrain (12, 17),
obstacle = 1..8, 13..16, 18, 19, unlabeled = 0. An obstacle point counts when its z is at most
2.0 m above the local ground of its cell: the median z of the ground points of the 5 x 5 cells
around it; where there are none, of the 21 x 21 cells around; else -1.73 m (-sensor height).
A cell: obstacle with >= 2 counted obstacle points; else road or rough by the majority of its
ground points (a tie goes to road); unknown (3) without points; 255 (ignored) otherwise.
Every height in float32, the median as numpy.median computes it.
"""
import os
import subprocess
import sys
import tempfile

try:
    import numpy as np
except ImportError:
    print("truth_rule_v2: skipped: NumPy is missing (Debian package python3-numpy)")
    sys.exit(77)

# SemanticKITTI's learning_map (semantic-kitti.yaml): raw id -> learning id.
LEARNING_MAP = {0: 0, 1: 0, 10: 1, 11: 2, 13: 5, 15: 3, 16: 5, 18: 4, 20: 5, 30: 6, 31: 7,
                32: 8, 40: 9, 44: 10, 48: 11, 49: 12, 50: 13, 51: 14, 52: 0, 60: 9, 70: 15,
                71: 16, 72: 17, 80: 18, 81: 19, 99: 0, 252: 1, 253: 7, 254: 6, 255: 8, 256: 5,
                257: 5, 258: 4, 259: 5}
ROAD = [9, 10, 11]
ROUGH = [12, 17]
OBSTACLE = [1, 2, 3, 4, 5, 6, 7, 8, 13, 14, 15, 16, 18, 19]
SIZE, CELL = 100.0, 0.5
SENSOR_HEIGHT, OBSTACLE_MAX_HEIGHT, MIN_OBSTACLE_POINTS = 1.73, 2.0, 2
NEAR, FAR = 2, 10  # window radii: 5 x 5 and 21 x 21 cells


def read_points(path):
    if path.endswith(".bin"):
        return np.fromfile(path, dtype=np.float32).reshape(-1, 4)[:, :3]
    return np.load(path).astype(np.float32)[:, :3]


def read_labels(path):
    if path.endswith(".label"):
        raw = np.fromfile(path, dtype=np.uint32) & 0xFFFF
        lut = np.full(65536, -1, dtype=np.int64)
        for k, v in LEARNING_MAP.items():
            lut[k] = v
        ids = lut[raw]
        if (ids < 0).any():
            sys.exit(f"{path}: raw id {raw[ids < 0][0]} is not in the learning map")
        return ids
    return np.load(path).astype(np.int64).ravel()


def cell_of(xyz):
    """Row and column of every point, and which points are in the grid with finite x, y, z."""
    n = int(np.floor(SIZE / CELL + 0.5))
    half = np.float32(n) * np.float32(CELL) * np.float32(0.5)
    inv = np.float32(1.0) / np.float32(CELL)
    with np.errstate(invalid="ignore"):
        u = (half - xyz[:, 0]) * inv
        v = (half - xyz[:, 1]) * inv
        ok = np.isfinite(xyz).all(axis=1) & (u >= 0) & (u < n) & (v >= 0) & (v < n)
    row = np.where(ok, u, 0).astype(np.int64)
    col = np.where(ok, v, 0).astype(np.int64)
    return n, row, col, ok


def local_ground(n, row, col, ground_z):
    """Median ground z around (row, col) and where it came from: near, far or sensor."""
    for radius, source in ((NEAR, "near"), (FAR, "far")):
        parts = [ground_z[(y, x)]
                 for y in range(max(0, row - radius), min(n - 1, row + radius) + 1)
                 for x in range(max(0, col - radius), min(n - 1, col + radius) + 1)
                 if (y, x) in ground_z]
        if parts:
            return np.float32(np.median(np.concatenate(parts))), source
    return -np.float32(SENSOR_HEIGHT), "sensor"


def truth_v2(xyz, ids):
    """The v2 truth (n x n uint8) and how many obstacle cells took each ground source."""
    n, row, col, ok = cell_of(xyz)
    z, ids, row, col = xyz[ok, 2], ids[ok], row[ok], col[ok]
    ground = np.isin(ids, ROAD + ROUGH)
    ground_z = {}
    for r, c, h in zip(row[ground], col[ground], z[ground]):
        ground_z.setdefault((int(r), int(c)), []).append(h)
    ground_z = {k: np.array(v, dtype=np.float32) for k, v in ground_z.items()}
    obstacle = np.isin(ids, OBSTACLE)
    limit = np.zeros((n, n), dtype=np.float32)
    sources = {"near": 0, "far": 0, "sensor": 0}
    for r, c in set(zip(row[obstacle].tolist(), col[obstacle].tolist())):
        g, source = local_ground(n, r, c, ground_z)
        limit[r, c] = g + np.float32(OBSTACLE_MAX_HEIGHT)
        sources[source] += 1
    low = obstacle & (z <= limit[row, col])
    count = lambda mask: np.bincount(row[mask] * n + col[mask], minlength=n * n)
    points = count(np.ones(len(z), dtype=bool))
    road, rough = count(np.isin(ids, ROAD)), count(np.isin(ids, ROUGH))
    truth = np.full(n * n, 255, dtype=np.uint8)
    truth[points == 0] = 3
    drivable = (points > 0) & (road + rough > 0)
    truth[drivable & (road >= rough)] = 0
    truth[drivable & (road < rough)] = 1
    truth[count(low) >= MIN_OBSTACLE_POINTS] = 2
    return truth.reshape(n, n), sources


def compare(vkterrain, scan, labels):
    truth, sources = truth_v2(read_points(scan), read_labels(labels))
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "truth.npy")
        subprocess.run([vkterrain, "truth", "--points", scan, "--point-labels", labels, "--out",
                        out, "--rule", "v2", "--json"], check=True, stdout=subprocess.DEVNULL)
        cli = np.load(out)
    differ = int(np.sum(cli != truth)) if cli.shape == truth.shape else truth.size
    counts = ", ".join(f"{name} {int(np.sum(truth == v))}" for name, v in
                       (("road", 0), ("rough", 1), ("obstacle", 2), ("ignored", 255)))
    print(f"{scan}: {'equal' if differ == 0 else f'{differ} cells differ'} ({counts}; local "
          f"ground of the obstacle-point cells: {sources['near']} from 5 x 5, {sources['far']} "
          f"from 21 x 21, {sources['sensor']} at the sensor level)")
    return differ == 0


def main(argv):
    if argv[:1] == ["--vkterrain"] and len(argv) >= 4 and len(argv) % 2 == 0:
        pairs = list(zip(argv[2::2], argv[3::2]))
        return 0 if all([compare(argv[1], s, l) for s, l in pairs]) else 1
    if len(argv) == 4 and argv[2] == "--out":
        np.save(argv[3], truth_v2(read_points(argv[0]), read_labels(argv[1]))[0])
        return 0
    sys.exit(__doc__.split("\n\n")[1])


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
