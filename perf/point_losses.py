# SPDX-License-Identifier: Apache-2.0
"""Where the per-point ground labels lose points (issue 26 item 1): per held-out sequence, the
false positives (not ground, labelled 0/1) and false negatives (ground, labelled 2/3) of
`classify --point-labels --layers` outputs, by SemanticKITTI class, by the cell's MRF label, by
range and by the height above the cell's ground level G (ground_height.npy; "none": the cell
has no ground reference). Scored as `vkterrain eval --predicted-points` scores (labelled
points inside the grid; truth ground: road, parking, sidewalk, other-ground, lane, terrain).

  python3 perf/point_losses.py --out-dir WORK/out-TAG [--top 5]   -> Markdown on stdout
(WORK/out-TAG: the per-scan SEQ_FRAME/ directories of perf/real_points.py or point_posterior.py
--keep WORK, which hold labels.npy, point_labels.npy and, with --layers, ground_height.npy.)
"""
import argparse
import collections
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from point_thresholds import GROUND_RAW, Scan  # noqa: E402
from real_terrain import DATA  # noqa: E402

CLASS = {40: "road", 44: "parking", 48: "sidewalk", 49: "other-ground", 60: "lane",
         72: "terrain", 70: "vegetation", 71: "trunk", 50: "building", 51: "fence", 10: "car",
         80: "pole", 81: "sign", 18: "truck", 20: "other-vehicle", 30: "person", 252: "moving car"}
CELL = ("road", "rough", "obstacle", "unknown")
RANGES = ([10, 20, 35], ("0-10 m", "10-20 m", "20-35 m", "35+ m"))
HEIGHTS = ([0.05, 0.1, 0.15, 0.25, 0.5],
           ("<0.05", "0.05-0.1", "0.1-0.15", "0.15-0.25", "0.25-0.5", ">0.5"))


def losses(out_dir, d):
    """Counters of (kind, dimension) -> value -> points for one scan directory SEQ_FRAME."""
    q, fr = d.split("_")
    s = Scan(q, fr)
    p = np.fromfile(os.path.join(DATA, q, "velodyne", fr + ".bin"), np.float32).reshape(-1, 4)
    raw = np.fromfile(os.path.join(DATA, q, "labels", fr + ".label"), np.uint32) & 0xFFFF
    labels = np.load(os.path.join(out_dir, d, "labels.npy")).reshape(-1)
    ours = np.load(os.path.join(out_dir, d, "point_labels.npy")) <= 1
    truth = np.isin(raw, GROUND_RAW)
    cell = labels[s.cell] & 3
    rng = np.digitize(np.hypot(p[:, 0], p[:, 1]), RANGES[0])
    gh_file = os.path.join(out_dir, d, "ground_height.npy")
    if os.path.exists(gh_file):
        h = p[:, 2] - np.load(gh_file).reshape(-1)[s.cell]
        hb = np.where(np.isfinite(h), np.digitize(h, HEIGHTS[0]), -1)
    else:
        hb = np.full(len(p), -2)
    out = collections.defaultdict(collections.Counter)
    for kind, m in (("FP", s.scored & ours & ~truth), ("FN", s.scored & ~ours & truth)):
        idx = np.nonzero(m)[0]
        for dim, values, name in (("class", raw, lambda v: CLASS.get(v, str(v))),
                                  ("cell", cell, lambda v: CELL[v]),
                                  ("range", rng, lambda v: RANGES[1][v]),
                                  ("height above G", hb,
                                   lambda v: {-1: "none", -2: "n/a"}.get(v) or HEIGHTS[1][v])):
            u, c = np.unique(values[idx], return_counts=True)
            for v, k in zip(u, c):
                out[(kind, dim)][name(int(v))] += int(k)
    out[("n", "")]["true positive"] += int(np.sum(s.scored & ours & truth))
    return q, out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--top", type=int, default=5)
    a = ap.parse_args()
    if not os.path.isdir(DATA):
        print("point_losses: skipped: %s is absent" % DATA, file=sys.stderr)
        return 0
    seqs = collections.defaultdict(lambda: collections.defaultdict(collections.Counter))
    for d in sorted(os.listdir(a.out_dir)):
        q, out = losses(a.out_dir, d)
        for key, c in out.items():
            seqs[q][key].update(c)
    print("| sequence | TP | FP | FN | FP by class | FP by cell | FP by range | FP by height above G "
          "| FN by class | FN by cell | FN by range | FN by height above G |")
    print("|---" * 12 + "|")
    for q in sorted(seqs):
        t = seqs[q]
        fp, fn = sum(t[("FP", "cell")].values()), sum(t[("FN", "cell")].values())
        cols = []
        for kind in ("FP", "FN"):
            for dim in ("class", "cell", "range", "height above G"):
                cols.append(", ".join("%s %d" % kv for kv in t[(kind, dim)].most_common(a.top)))
        print("| %s | %d | %d | %d | %s |" % (q, t[("n", "")]["true positive"], fp, fn,
                                             " | ".join(cols)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
