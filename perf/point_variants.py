# SPDX-License-Identifier: Apache-2.0
"""Variants of the per-point ground labelling against Patchwork++ (issue 26 item 1), on kept
held-out cell labels: a NumPy mirror of host/mrf/point_labels.cpp (perf/point_thresholds.py's,
ground or not only) with one change each. The cell labels are the held-out ones of
perf/real_points.py / point_posterior.py --keep WORK, and the variants are looked at on those
same scans: a description of the choices, not a held-out figure (perf/point_thresholds.py
chooses thresholds nested).

  python3 perf/point_variants.py --out-dir WORK/out-TAG --pwpp-json D.json   -> Markdown
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from point_thresholds import NO_POINT, UNIT, Scan, f1, window  # noqa: E402
from real_terrain import DATA  # noqa: E402

VARIANTS = [  # name, keywords of ground_points
    ("default: r 1, ground band 0.25, foot band 0.1, R 2, tolerance 0.2", {}),
    ("no ground cell in the 5 x 5 window: the 7 x 7 window's surface", {"fallback": 3}),
    ("no ground cell in the 5 x 5 window: the 9 x 9 window's surface", {"fallback": 4}),
    ("road/rough cells: own Zmin (r 0)", {"r": 0}),
    ("rough cells only: own Zmin (r 0)", {"r_rough": 0}),
    ("road/rough cells: r 2 (5 x 5)", {"r": 2}),
    ("9 x 9 fallback and rough r 0", {"fallback": 4, "r_rough": 0}),
]


def surface(zmin, ground, n, R):
    z = window(np.where(ground, zmin, NO_POINT), n, R, NO_POINT)
    lowest = z.min(0)
    inside = z != NO_POINT
    diff = np.minimum(np.where(inside, z - lowest, 0), 1 << 24).sum(0)
    return np.where(lowest != NO_POINT, lowest + diff // np.maximum(inside.sum(0), 1), NO_POINT)


def ground_points(s, labels, gb=0.25, fb=0.1, R=2, tol=0.2, r=1, fallback=None, r_rough=None):
    n, zmin = s.n, s.zmin
    ground = ((labels & 3) <= 1) & (zmin != NO_POINT)
    low = lambda w: window(np.where(ground, zmin, NO_POINT), n, w, NO_POINT).min(0)  # noqa
    g_cell = np.minimum(low(r), zmin)
    if r_rough is not None:
        g_cell = np.where((labels & 3) == 1, np.minimum(low(r_rough), zmin), g_cell)
    sf = surface(zmin, ground, n, R)
    if fallback is not None:
        sf = np.where(sf == NO_POINT, surface(zmin, ground, n, fallback), sf)
    has = sf != NO_POINT
    g_obst = np.where(has & (zmin - sf <= round(tol * UNIT)), zmin, sf)
    c, lab = s.cell, labels[s.cell] & 3
    out = np.where(lab <= 1, (g_cell[c] != NO_POINT) & (s.z - g_cell[c] <= round(gb * UNIT)),
                   has[c] & (s.z - g_obst[c] <= round(fb * UNIT)))
    return out & s.ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--pwpp-json", required=True, help="real_points.py --json-out (Patchwork++)")
    a = ap.parse_args()
    if not os.path.isdir(DATA):
        print("point_variants: skipped: %s is absent" % DATA, file=sys.stderr)
        return 0
    rows = json.load(open(a.pwpp_json))["rows"]
    keys = ("true_positive", "false_positive", "false_negative")
    pw = {q: [rows[q]["pwpp"][k] for k in keys] for q in rows if q != "pooled"}
    scans = []
    for d in sorted(os.listdir(a.out_dir)):
        q, fr = d.split("_")
        labels = np.load(os.path.join(a.out_dir, d, "labels.npy")).reshape(-1).astype(np.int64)
        scans.append((q, Scan(q, fr), labels))
    seqs = sorted(pw)
    print("| variant | pooled F1 | " + " | ".join(seqs) + " |")
    print("|---" * (len(seqs) + 2) + "|")
    for name, kw in VARIANTS:
        acc = {}
        for q, s, labels in scans:
            g, t = ground_points(s, labels, **kw)[s.scored], s.truth
            acc[q] = acc.get(q, 0) + np.array([np.sum(t & g), np.sum(~t & g), np.sum(t & ~g)])
        cells = []
        for q in seqs:
            c, p = acc[q], pw[q]
            low_precision = c[0] / (c[0] + c[1]) < p[0] / (p[0] + p[1])
            cells.append("%+.4f%s" % (f1(c) - f1(p), " (precision below)" if low_precision else ""))
        print("| %s | %.4f | %s |" % (name, f1(sum(acc.values())), " | ".join(cells)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
