# SPDX-License-Identifier: Apache-2.0
"""Nested choice of the per-point label thresholds (issue 26): for each held-out sequence S of
the labelled SemanticKITTI scans, the thresholds are chosen on the scans of the other 7
sequences only, their cell labels from S's fold model (trained without S by perf/real_points.py
--keep WORK); S's scans are never looked at. Criterion: the largest worst-sequence margin
(our F1 - Patchwork++'s F1 over the 7 training sequences, from real_points.py --json-out),
ties by pooled F1. The labelling is a NumPy mirror of host/mrf/point_labels.cpp (ground or
not only), checked against `vkterrain classify --point-labels` on three scans first.

  python3 perf/point_thresholds.py --work WORK --pwpp-json F.json [--build build]
      -> JSON {sequence: classify flags} on stdout (real_points.py --fold-classify)
"""
import argparse
import glob
import itertools
import json
import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from real_terrain import DATA, ROOT  # noqa: E402

GROUND_RAW = [40, 44, 48, 49, 60, 72]  # road, parking, sidewalk, other-ground, lane, terrain
UNLABELED_RAW = [0, 1, 52, 99]
NO_POINT = 2**31 - 1
UNIT = 1048576  # z quantum 2^-20 m
GRID = list(itertools.product([0.25, 0.3, 0.35], [0.03, 0.05, 0.08, 0.1], [2, 3], [0.1, 0.2]))
FLAGS = ("--point-ground-band %g --point-foot-band %g --point-surface-window %d "
         "--point-foot-tolerance %g")


class Scan:
    """One scan's points binned as host/grid (100 m grid, 0.5 m cells), and its truth."""

    def __init__(self, seq, frame, n=200):
        d = os.path.join(DATA, seq)
        p = np.fromfile(os.path.join(d, "velodyne", frame + ".bin"), np.float32).reshape(-1, 4)
        raw = np.fromfile(os.path.join(d, "labels", frame + ".label"), np.uint32) & 0xFFFF
        half, inv = np.float32(n * 0.25), np.float32(2.0)
        row = np.floor((half - p[:, 0]) * inv)
        col = np.floor((half - p[:, 1]) * inv)
        self.ok = ((row >= 0) & (row < n) & (col >= 0) & (col < n) & np.isfinite(p[:, 2])
                   & (np.abs(p[:, 2]) < 2048))
        self.cell = np.where(self.ok, row * n + col, 0).astype(np.int64)
        self.z = np.where(self.ok, np.rint(p[:, 2] * np.float32(UNIT)), 0).astype(np.int64)
        self.zmin = np.full(n * n, NO_POINT, np.int64)
        np.minimum.at(self.zmin, self.cell[self.ok], self.z[self.ok])
        self.scored = self.ok & ~np.isin(raw, UNLABELED_RAW)
        self.truth = np.isin(raw, GROUND_RAW)[self.scored]
        self.n = n


def window(a, n, r, fill):
    """(2r+1)^2 shifted copies of the n x n grid a (outside: fill)."""
    padded = np.pad(a.reshape(n, n), r, constant_values=fill)
    return np.stack([padded[r + i:r + i + n, r + j:r + j + n].reshape(-1)
                     for i in range(-r, r + 1) for j in range(-r, r + 1)])


def ground_points(s, labels, gb, fb, R, tol, r=1):
    """Per point ground or not, as point_labels_cpu (labels 0/1 are ground)."""
    n, zmin = s.n, s.zmin
    ground = ((labels & 3) <= 1) & (zmin != NO_POINT)
    low = lambda w: window(np.where(ground, zmin, NO_POINT), n, w, NO_POINT).min(0)  # noqa
    g_cell = np.minimum(low(r), zmin)
    lowest = low(R)
    z = window(np.where(ground, zmin, NO_POINT), n, R, NO_POINT)
    inside = z != NO_POINT
    diff = np.minimum(np.where(inside, z - lowest, 0), 1 << 24).sum(0)
    surface = np.where(lowest != NO_POINT, lowest + diff // np.maximum(inside.sum(0), 1),
                       NO_POINT)
    has = surface != NO_POINT
    g_obst = np.where(has & (zmin - surface <= round(tol * UNIT)), zmin, surface)
    c, lab = s.cell, labels[s.cell] & 3
    h_g, h_o = s.z - g_cell[c], s.z - g_obst[c]
    out = np.where(lab <= 1, (g_cell[c] != NO_POINT) & (h_g <= round(gb * UNIT)),
                   has[c] & (h_o <= round(fb * UNIT)))
    return out & s.ok


def counts(s, labels, prm):
    g = ground_points(s, labels, *prm)[s.scored]
    t = s.truth
    return np.array([np.sum(t & g), np.sum(~t & g), np.sum(t & ~g)], np.int64)


def f1(c):
    return 2 * c[0] / (2 * c[0] + c[1] + c[2])


def classify(vkt, scan, model, out, extra=()):
    if not os.path.exists(os.path.join(out, "labels.npy")):
        subprocess.run([vkt, "classify", scan, "--model", model, "--backend", "cpu", "--out", out,
                        "--json"] + list(extra), check=True, capture_output=True)
    return np.load(os.path.join(out, "labels.npy")).reshape(-1).astype(np.int64)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--work", required=True, help="real_points.py --keep WORK (fold models)")
    ap.add_argument("--pwpp-json", required=True, help="real_points.py --json-out (Patchwork++)")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    a = ap.parse_args()
    if not os.path.isdir(DATA):
        print("point_thresholds: skipped: %s is absent" % DATA, file=sys.stderr)
        return 0
    vkt = os.path.join(a.build, "bin", "vkterrain")
    rows = json.load(open(a.pwpp_json))["rows"]
    keys = ("true_positive", "false_positive", "false_negative")
    pw = {q: f1([rows[q]["pwpp"][k] for k in keys]) for q in rows if q != "pooled"}
    frames = {q: sorted(os.path.basename(f)[:-6]
                        for f in glob.glob(os.path.join(DATA, q, "labels", "*.label")))
              for q in pw}
    scans = {(q, fr): Scan(q, fr) for q in pw for fr in frames[q]}
    check_mirror(vkt, a.work, scans)
    choice = {}
    for held in sorted(pw):
        model = os.path.join(a.work, "model-%s.json" % held)
        acc = {prm: {} for prm in GRID}
        for (q, fr), s in scans.items():
            if q == held:
                continue
            labels = classify(vkt, os.path.join(DATA, q, "velodyne", fr + ".bin"), model,
                              os.path.join(a.work, "inner", held, "%s_%s" % (q, fr)))
            for prm in GRID:
                acc[prm][q] = acc[prm].get(q, 0) + counts(s, labels, prm)

        def key(prm):
            return (min(f1(c) - pw[q] for q, c in acc[prm].items()),
                    f1(sum(acc[prm].values())))
        best = max(GRID, key=key)
        print("fold %s: %s, training worst margin %+.4f, pooled F1 %.4f"
              % (held, FLAGS % best, *key(best)), file=sys.stderr)
        choice[held] = FLAGS % best
    print(json.dumps(choice, indent=1))
    return 0


def check_mirror(vkt, work, scans):
    """The mirror equals `vkterrain classify --point-labels` (default flags) on three scans."""
    for q, fr in list(scans)[:: max(1, len(scans) // 3)][:3]:
        out = os.path.join(work, "mirror", "%s_%s" % (q, fr))
        scan = os.path.join(DATA, q, "velodyne", fr + ".bin")
        subprocess.run([vkt, "classify", scan, "--model", os.path.join(work, "model-%s.json" % q),
                        "--backend", "cpu", "--out", out, "--point-labels", "--json"],
                       check=True, capture_output=True)
        labels = np.load(os.path.join(out, "labels.npy")).reshape(-1).astype(np.int64)
        ours = np.load(os.path.join(out, "point_labels.npy")) <= 1
        s = scans[(q, fr)]
        mirror = ground_points(s, labels, 0.25, 0.1, 2, 0.2)
        if np.any(mirror[s.ok] != ours[s.ok]):
            sys.exit("point_thresholds: the NumPy mirror differs from vkterrain on %s_%s" % (q, fr))


if __name__ == "__main__":
    sys.exit(main())
