#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Which obstacle cells the temporal run misses (issue 27): a diagnosis of an eval run of
perf/temporal/temporal_eval.py, not a score to tune on.

For every truth obstacle cell within 40 m of the scored frames (the eval's accumulated truth,
acc_NNNNNN.npy), the single-scan and temporal labels, split by
  - what the classifier had there: the frame's own returns (0, 1-3, 4+) and fused points (0, >0),
  - who saw the obstacle: the current frame (>= 2 of its points of an obstacle class in the
    cell) or earlier frames only (the truth cell is obstacle from the fused truth alone),
  - what it is: the most common obstacle class of the cell's points (vehicle, moving, person /
    bike, building, fence, vegetation, trunk, pole / sign),
  - range (cell centre from the sensor).

  /usr/bin/python3 perf/temporal/temporal_lost.py SEQ --eval DIR --fused FUSED_DIR
FUSED_DIR: `classify --temporal --fused-out` of the same frames with the temporal run's model.
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import temporal_eval as te  # noqa: E402

# SemanticKITTI raw ids of the obstacle classes, grouped (tests/eval/truth_rule_v2.py's map).
GROUPS = {
    "vehicle": [10, 13, 15, 16, 18, 20],
    "moving": list(range(252, 260)),
    "person/bike": [11, 30, 31, 32],
    "building": [50],
    "fence": [51],
    "vegetation": [70],
    "trunk": [71],
    "pole/sign": [80, 81],
}
GROUP_OF = {r: g for g, ids in GROUPS.items() for r in ids}
OBSTACLE_RAW = sorted(GROUP_OF)


def frame_blocks(seq, frames, k):
    """The accumulated cloud of frame k in the eval's order: each earlier frame's points without
    its moving ones, then frame k's own; returns the start of frame k's block."""
    start = 0
    for j in frames[:frames.index(k)]:
        _, lab = te.scan(seq, j)
        start += int(np.sum(~np.isin(lab, list(te.MOVING))))
    return start


def cell_counts(pts, n, cell, weights=None):
    row, col, ok = te.point_cells(pts, n, cell)
    out = np.zeros((n, n), np.int64)
    np.add.at(out, (row[ok], col[ok]), 1 if weights is None else weights[ok])
    return out


def dominant_group(pts, lab, n, cell):
    """Per cell, the group of its most common obstacle raw id ("" where none)."""
    row, col, ok = te.point_cells(pts, n, cell)
    obst = ok & np.isin(lab, OBSTACLE_RAW)
    names = list(GROUPS)
    counts = np.zeros((len(names), n, n), np.int64)
    for g, name in enumerate(names):
        m = obst & np.isin(lab, GROUPS[name])
        np.add.at(counts[g], (row[m], col[m]), 1)
    best = np.argmax(counts, axis=0)
    out = np.array(names, dtype=object)[best]
    out[counts.sum(axis=0) == 0] = ""
    return out


class Tally:
    def __init__(self):
        self.rows = {}

    def add(self, split, key, truth_obst, single_hit, temporal_hit):
        r = self.rows.setdefault((split, key), [0, 0, 0, 0])
        r[0] += int(np.sum(truth_obst))
        r[1] += int(np.sum(truth_obst & single_hit))
        r[2] += int(np.sum(truth_obst & temporal_hit))
        r[3] += int(np.sum(truth_obst & single_hit & ~temporal_hit))

    def print(self, total):
        print("| split | cells | share | single recall | temporal recall | lost by fusion | "
              "temporal misses |\n|---|---|---|---|---|---|---|")
        for (split, key), (n, s, t, lost) in self.rows.items():
            if not n:
                continue
            print("| %s: %s | %d | %.3f | %.3f | %.3f | %d | %d |" %
                  (split, key, n, n / total, s / n, t / n, lost, n - t))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("seq")
    ap.add_argument("--eval", required=True, help="the temporal_eval.py --out directory")
    ap.add_argument("--fused", required=True, help="classify --temporal --fused-out directory")
    ap.add_argument("--frames", default="0-9")
    ap.add_argument("--score", default="5-9")
    ap.add_argument("--cell", type=float, default=0.5)
    ap.add_argument("--run", default="temporal",
                    help="the eval's run to diagnose (temporal, temporal_single_model)")
    args = ap.parse_args()
    frames, scored = te.frame_range(args.frames), te.frame_range(args.score)
    tally, total, temporal_label = Tally(), 0, {}
    for k in scored:
        truth = np.load(os.path.join(args.eval, "acc_%06d.npy" % k))
        n = truth.shape[0]
        single = np.load(os.path.join(args.eval, "single", "%06d" % k, "labels.npy"))
        temporal = np.load(os.path.join(args.eval, args.run, "%06d" % k, "labels.npy"))
        own_pts, _ = te.scan(args.seq, k)
        fused = np.fromfile(os.path.join(args.fused, "%06d" % k, "scan.bin"),
                            np.float32).reshape(-1, 4)[len(own_pts):]
        acc = np.fromfile(os.path.join(args.eval, "acc_%06d.bin" % k), np.float32).reshape(-1, 4)
        acc_lab = np.fromfile(os.path.join(args.eval, "acc_%06d.label" % k), np.uint32)
        start = frame_blocks(args.seq, frames, k)
        now_obst = cell_counts(acc[start:], n, args.cell,
                               np.isin(acc_lab[start:], OBSTACLE_RAW).astype(np.int64))
        own, fz = cell_counts(own_pts, n, args.cell), cell_counts(fused, n, args.cell)
        group = dominant_group(acc, acc_lab, n, args.cell)
        near = te.within(n, args.cell, 40.0)
        obst = near & (truth == 2)
        total += int(obst.sum())
        sh, th = single == 2, temporal == 2
        half = n * args.cell / 2
        c = half - (np.arange(n) + 0.5) * args.cell
        rng = np.hypot(c[:, None], c[None, :])
        splits = {
            "own returns": {"0": own == 0, "1-3": (own >= 1) & (own <= 3), "4+": own >= 4},
            "fused points": {"0": fz == 0, ">0": fz > 0},
            "own 0 / fused": {"own 0, fused 0 (no input)": (own == 0) & (fz == 0),
                              "own 0, fused 1-3": (own == 0) & (fz >= 1) & (fz <= 3),
                              "own 0, fused 4+": (own == 0) & (fz >= 4)},
            "seen by": {"current frame": now_obst >= 2, "earlier frames only": now_obst < 2},
            "class": {g: group == g for g in GROUPS},
            "range": {"0-10 m": rng < 10, "10-20 m": (rng >= 10) & (rng < 20),
                      "20-30 m": (rng >= 20) & (rng < 30), "30-40 m": rng >= 30},
            "earlier only x own": {
                "own 0": (now_obst < 2) & (own == 0),
                "own 1+": (now_obst < 2) & (own >= 1)},
        }
        for split, parts in splits.items():
            for key, m in parts.items():
                tally.add(split, key, obst & m, sh, th)
        for lab in range(4):
            temporal_label[lab] = temporal_label.get(lab, 0) + int(np.sum(obst & ~th &
                                                                          (temporal == lab)))
    print("truth obstacle cells within 40 m, frames %s pooled: %d" % (args.score, total))
    print("temporal misses labelled road %d, rough %d, unknown %d" %
          (temporal_label[0], temporal_label[1], temporal_label[3]))
    tally.print(total)


if __name__ == "__main__":
    main()
