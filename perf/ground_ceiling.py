#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""Per-point ground F1 that a 0.5 m cell labeller can reach on a labelled scan (issue 16).

  ground_ceiling.py SCAN.npy LABELS.npy TRUTH.npy NAME  -> two Markdown rows

A point is predicted ground when its cell is road or rough (host/eval/ground_eval.h). Row 1, the
ceiling: each cell ground when most of its labelled points are ground. Row 2: the labels equal
the scoring truth (`vkterrain truth`; ignored cells counted as not ground). Same grid as
host/grid/grid_spec.h (100 m, 0.5 m, row = floor((50 - x) / 0.5)); unlabelled points left out.
"""
import sys

import numpy as np

GROUND = [9, 10, 11, 12, 17]  # road, parking, sidewalk, other-ground, terrain (learning ids)


def scores(ground_truth, ground_pred):
    tp = np.sum(ground_truth & ground_pred)
    p = tp / np.sum(ground_pred)
    r = tp / np.sum(ground_truth)
    return p, r, 2 * p * r / (p + r)


def main(scan, labels, truth, name):
    pts = np.load(scan).astype(np.float32)
    ids = np.load(labels).astype(np.int64).ravel()
    cells = np.load(truth)
    n = cells.shape[0]
    inv = np.float32(1.0 / 0.5)
    r = np.floor((np.float32(50.0) - pts[:, 0]) * inv).astype(np.int64)
    c = np.floor((np.float32(50.0) - pts[:, 1]) * inv).astype(np.int64)
    keep = (r >= 0) & (r < n) & (c >= 0) & (c < n) & (ids != 0)
    cell = r[keep] * n + c[keep]
    ground = np.isin(ids[keep], GROUND)
    g = np.bincount(cell, weights=ground, minlength=n * n)
    t = np.bincount(cell, minlength=n * n)
    majority = (2 * g > t)[cell]
    exact = np.isin(cells.ravel(), [0, 1])[cell]
    for label, pred in (("cell labeller ceiling (majority ground)", majority),
                        ("labels = the scoring truth", exact)):
        p, rc, f1 = scores(ground, pred)
        print(f"| {label} | {name} | - | - | - | - | {p:.3f} | {rc:.3f} | {f1:.3f} |")


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit("usage: ground_ceiling.py SCAN.npy LABELS.npy TRUTH.npy NAME")
    main(*sys.argv[1:])
