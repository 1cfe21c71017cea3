# SPDX-License-Identifier: Apache-2.0
"""Per-point cues beside the height above the ground level (issue 26 item 1): would any of them
separate the points the labelling gets wrong? On the kept held-out outputs of
perf/real_points.py / point_posterior.py (--keep WORK; labels.npy, ground_height.npy,
max_height.npy of `classify --point-labels --layers`), per point:

  fine_spread  the z range of its 0.2 m fine cell (the spread of its neighbourhood)
  fine_above   the highest z of its fine cell above it (a bush's base has its bush above)
  fine_below   its z above the fine cell's lowest
  ring_spread  the z range of its ring neighbours within 0.25 m (up to 8 points either side in
               file order, the same ring: KITTI .bin points are in firing order, a ring ends
               where the azimuth wraps)
  remission    the return's intensity
  cell_above   its cell's highest return above it; window_above: the 3 x 3 window's
  range        its horizontal range

First the distribution of each cue over the true and false ground points, then two rules: a
threshold on one cue that turns ground points into obstacles (or obstacle points within 0.3 m
of G into ground), and a ceiling: a lookup table over the joint bins of (cell label, height
above G, the current label, cues) learned on the other 7 sequences' held-out scans (majority
truth of the bin, at least 20 points, else the current label), scored on the held-out
sequence. F1 minus Patchwork++'s per sequence ("p": precision below Patchwork++'s).

  python3 perf/point_cues.py --out-dir WORK/out-TAG --pwpp-json D.json   -> Markdown
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from point_thresholds import Scan, f1, window  # noqa: E402
from point_variants import ground_points  # noqa: E402
from real_terrain import DATA  # noqa: E402

FINE_M = 0.2


def ring_spread(p, k_max=8, radius=0.25):
    az = np.arctan2(p[:, 1], p[:, 0])
    ring = np.zeros(len(p), np.int64)
    ring[np.nonzero(np.diff(az) < -np.pi)[0] + 1] = 1
    ring = np.cumsum(ring)
    n, idx = len(p), np.arange(len(p))
    lo, hi = p[:, 2].copy(), p[:, 2].copy()
    for k in range(1, k_max + 1):
        for j in (idx + k, idx - k):
            jj = np.clip(j, 0, n - 1)
            ok = (j >= 0) & (j < n) & (ring[jj] == ring)
            ok &= np.hypot(p[jj, 0] - p[:, 0], p[jj, 1] - p[:, 1]) <= radius
            lo = np.where(ok, np.minimum(lo, p[jj, 2]), lo)
            hi = np.where(ok, np.maximum(hi, p[jj, 2]), hi)
    return hi - lo


def fine_cell(p):
    n = int(round(100 / FINE_M))
    r = np.floor((50 - p[:, 0]) / FINE_M).astype(np.int64)
    c = np.floor((50 - p[:, 1]) / FINE_M).astype(np.int64)
    k = np.where((r >= 0) & (r < n) & (c >= 0) & (c < n), r * n + c, 0)
    lo, hi = np.full(n * n, np.inf), np.full(n * n, -np.inf)
    np.minimum.at(lo, k, p[:, 2])
    np.maximum.at(hi, k, p[:, 2])
    return hi[k] - lo[k], hi[k] - p[:, 2], p[:, 2] - lo[k]


def scan_cues(out_dir, d):
    q, fr = d.split("_")
    s = Scan(q, fr)
    p = np.fromfile(os.path.join(DATA, q, "velodyne", fr + ".bin"), np.float32).reshape(-1, 4)
    labels = np.load(os.path.join(out_dir, d, "labels.npy")).reshape(-1).astype(np.int64)
    gh = np.load(os.path.join(out_dir, d, "ground_height.npy")).reshape(-1)
    mh = np.load(os.path.join(out_dir, d, "max_height.npy")).reshape(-1)
    wmax = window(np.nan_to_num(mh, nan=-1e9), s.n, 1, -1e9).max(0)
    spread, above, below = fine_cell(p)
    m = s.scored
    return q, {"ours": ground_points(s, labels)[m], "truth": s.truth,
               "cell": (labels[s.cell] & 3)[m], "h": (p[:, 2] - gh[s.cell])[m],
               "fine_spread": spread[m], "fine_above": above[m], "fine_below": below[m],
               "ring_spread": ring_spread(p)[m], "remission": p[m, 3],
               "cell_above": (mh[s.cell] - p[:, 2])[m], "window_above": (wmax[s.cell] - p[:, 2])[m],
               "range": np.hypot(p[m, 0], p[m, 1])}


EDGES = {"fine_spread": [0.02, 0.05, 0.1, 0.2, 0.5], "fine_above": [0.02, 0.05, 0.1, 0.2, 0.5],
         "fine_below": [0.02, 0.05, 0.1, 0.2], "ring_spread": [0.01, 0.02, 0.04, 0.08],
         "remission": [0.15, 0.25, 0.3, 0.35, 0.45], "cell_above": [0.1, 0.3, 0.6, 1.2, 2.5],
         "window_above": [0.1, 0.3, 0.6, 1.2, 2.5], "range": [10, 20, 35]}
TABLES = [(), ("fine_above",), ("fine_below",), ("fine_above", "fine_below"), ("ring_spread",),
          ("remission",), ("range",), ("cell_above",), ("window_above",),
          ("fine_above", "fine_below", "ring_spread"),
          ("fine_above", "fine_below", "ring_spread", "remission", "range")]


def bins(z, cues):
    hb = np.digitize(np.nan_to_num(z["h"], nan=9.0), [-0.1, 0, 0.05, 0.1, 0.15, 0.25, 0.35, 0.5, 1])
    k = (z["cell"] * 16 + hb) * 2 + z["ours"]
    for c in cues:
        k = k * 8 + np.digitize(z[c], EDGES[c])
    return k


def counts(g, t):
    return np.array([np.sum(g & t), np.sum(g & ~t), np.sum(~g & t)])


def margins(cat, pw, rule):
    cells = []
    for q in sorted(cat):
        c, p = counts(rule(q, cat[q]), cat[q]["truth"]), pw[q]
        low = c[0] / (c[0] + c[1]) < p[0] / (p[0] + p[1])
        cells.append("%+.4f%s" % (f1(c) - f1(p), " p" if low else ""))
    return " | ".join(cells)


def table_rule(cat, cues):
    def rule(q, z):
        train = [cat[t] for t in cat if t != q]
        keys, inv = np.unique(np.concatenate([bins(x, cues) for x in train]), return_inverse=True)
        pos = np.bincount(inv, np.concatenate([x["truth"] for x in train]))
        tot = np.bincount(inv)
        k = bins(z, cues)
        i = np.clip(np.searchsorted(keys, k), 0, len(keys) - 1)
        known = (keys[i] == k) & (tot[i] >= 20)
        return np.where(known, pos[i] > 0.5 * tot[i], z["ours"])
    return rule


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--pwpp-json", required=True, help="real_points.py --json-out (Patchwork++)")
    a = ap.parse_args()
    if not os.path.isdir(DATA):
        print("point_cues: skipped: %s is absent" % DATA, file=sys.stderr)
        return 0
    rows = json.load(open(a.pwpp_json))["rows"]
    keys = ("true_positive", "false_positive", "false_negative")
    pw = {q: np.array([rows[q]["pwpp"][k] for k in keys]) for q in rows if q != "pooled"}
    per = {}
    for d in sorted(os.listdir(a.out_dir)):
        q, z = scan_cues(a.out_dir, d)
        per.setdefault(q, []).append(z)
    cat = {q: {k: np.concatenate([z[k] for z in v]) for k in v[0]} for q, v in per.items()}
    seqs = " | ".join(sorted(cat))
    print("Cue quartiles (25/50/75/90 %) over: TP (ground, labelled ground), FP (not ground, "
          "labelled ground), FN (ground, labelled obstacle, h < 0.6 m), TN (not ground, labelled "
          "obstacle, h < 0.6 m)\n")
    print("| cue | sequence | TP | FP | FN | TN |\n|---|---|---|---|---|---|")
    for cue in EDGES:
        for q in sorted(cat):
            z = cat[q]
            g, t, near = z["ours"], z["truth"], z["h"] < 0.6
            pc = lambda m: " ".join("%.3f" % v for v in np.percentile(z[cue][m], [25, 50, 75, 90]))  # noqa
            print("| %s | %s | %s | %s | %s | %s |" % (cue, q, pc(g & t), pc(g & ~t),
                                                       pc(~g & t & near), pc(~g & ~t & near)))
    print("\n| rule | %s |\n|---%s|" % (seqs, "|---" * len(cat)))
    print("| the labelling as it is | %s |" % margins(cat, pw, lambda q, z: z["ours"]))
    for cue, th in (("fine_above", 0.2), ("fine_above", 0.5), ("fine_spread", 0.2),
                    ("ring_spread", 0.04), ("ring_spread", 0.08)):
        print("| ground with %s > %g m: obstacle | %s |" % (cue, th, margins(
            cat, pw, lambda q, z: z["ours"] & ~(z[cue] > th))))
    for cue, th in (("fine_spread", 0.05), ("ring_spread", 0.02)):
        print("| obstacle within 0.3 m of G with %s <= %g m: ground | %s |" % (cue, th, margins(
            cat, pw, lambda q, z: z["ours"] | ((z["h"] < 0.3) & (z[cue] <= th)))))
    for cues in TABLES:
        print("| table: cell, h, label%s | %s |" % ("".join(", " + c for c in cues),
                                                  margins(cat, pw, table_rule(cat, cues))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
