#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""What limits pipeline A on real terrain (issue 25): the isolated obstacles and the likelihood.

Reads the work directory `perf/real_terrain.py --keep DIR` leaves (scans/<seq>_<frame>/truth.npy,
the held-out labels out/<seq>_<frame>/labels.npy) and the cell features of each scan as the
built-in real model sees them (`vkterrain features cells --heights ground --height-cap 2`), then
reports, pooled over the 24 scans:

1. Isolated truth obstacle cells (no obstacle 8-neighbour) kept as obstacle, split by whether the
   cell has any vertical extent (height_range > 0.1 m or height_above_local_ground > 0.2 m): the
   others are two or three obstacle-labelled points at ground height, which no geometric feature
   tells from ground.
2. Per-cell classifiers on the relative recipe's ten features, leave one sequence out (train on
   seven sequences, classify the eighth; no MRF): diagonal Gaussian mixtures as our class models
   are (one per class and point-count band, K components by k-means, then hard assignment, the
   energy the least over components), and with --knn a 25-nearest-neighbour vote (standardised
   features, 40,000 training cells, the 4-29 point band only; minutes).
   The gap between the two is what a richer likelihood could gain on the same features.
   With --likelihoods also richer class densities on the same folds: K = 64 hard, K = 16 and 64
   soft (log-sum-exp over the components instead of the least), and a Gaussian kernel density
   over 1,000 training cells a class and band (bandwidth h x the band's spread); minutes each.

  python3 perf/real_terrain.py --train "--recipe relative" --keep DIR
  python3 perf/real_terrain_ceiling.py DIR [--build build] [--knn] [--likelihoods]
"""
import argparse
import glob
import os
import subprocess
import sys
import warnings

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "..", "shared", "data", "real", "semantickitti", "sequences")
# The relative recipe's features (host/grid/train_recipe.cpp), as indices of `features cells`.
NAMES = ["height_std", "height_range", "height_disturbance", "height_above_ground",
         "height_above_neighbours", "height_above_local_ground", "height_above_sloped_ground",
         "remission_mean", "remission_neighbourhood", "range"]
MIN_COUNT = {"height_std": 2, "height_range": 2, "height_disturbance": 3}
BANDS = [(1, 4), (4, 30), (30, np.inf)]


def cell_features(vkt, work, scan_dir):
    name = os.path.basename(scan_dir)
    out = os.path.join(work, "features", name + ".npy")
    if not os.path.exists(out):
        os.makedirs(os.path.dirname(out), exist_ok=True)
        subprocess.run([vkt, "features", "cells", os.path.join(scan_dir, "scan.bin"), "--heights",
                        "ground", "--height-cap", "2", "--backend", "cpu", "--out", out],
                       check=True, capture_output=True)
    return np.load(out)


def feature_columns(vkt):
    names = subprocess.run([vkt, "features", "cells", "--list"], check=True, capture_output=True,
                           text=True).stdout.split()
    return names, [names.index(n) for n in NAMES]


def isolated(truth):
    ob = truth == 2
    padded = np.pad(ob, 1)
    neighbours = sum(padded[1 + dy:1 + dy + ob.shape[0], 1 + dx:1 + dx + ob.shape[1]].astype(int)
                     for dy in (-1, 0, 1) for dx in (-1, 0, 1) if dy or dx)
    return ob & (neighbours == 0)


def design(f, names, cols):
    X = np.stack([f[..., c] for c in cols], -1).astype(np.float64)
    count = f[..., names.index("count")]
    for k, n in enumerate(NAMES):
        X[..., k][count < MIN_COUNT.get(n, 1)] = np.nan  # the energy's minimum-count rule
    return X, count


def energy(X, comp):
    mu, sd, log_w = comp
    z = (X - mu) / sd
    return np.nansum(0.5 * z * z + np.log(sd), 1) - log_w  # NaN terms left out, as Ef does


def fit_mixture(X, K, rng):
    K = max(1, min(K, len(X) // 50))
    mu, sd = np.nanmean(X, 0), np.nanstd(X, 0) + 1e-6
    Z = np.nan_to_num((X - mu) / sd)
    sample = Z[rng.choice(len(Z), min(len(Z), 20000), replace=False)]
    centres = sample[rng.choice(len(sample), K, replace=False)]
    for _ in range(10):
        a = ((sample[:, None] - centres[None]) ** 2).sum(-1).argmin(1)
        for k in range(K):
            if (a == k).any():
                centres[k] = sample[a == k].mean(0)
    label = ((Z[:, None] - centres[None]) ** 2).sum(-1).argmin(1)
    comps = []
    for _ in range(5):  # hard-assignment refits: the energy the least over components
        comps = []
        for k in range(K):
            W = X[label == k]
            if len(W) < 15:
                continue
            s = np.nanstd(W, 0)
            comps.append((np.nan_to_num(np.nanmean(W, 0)),
                          np.where(np.isfinite(s), np.maximum(s, 1e-3), 1.0), np.log(len(W) / len(X))))
        label = np.stack([energy(X, c) for c in comps], 1).argmin(1)
    return comps


def soft_energy(X, comps):
    """-log of the mixture's density (the components' energies combined by log-sum-exp)."""
    E = np.stack([energy(X, q) for q in comps], 1)
    m = E.min(1, keepdims=True)
    return m[:, 0] - np.log(np.exp(-(E - m)).sum(1))


def kde_energy(X, prototypes, h, spread):
    """-log of a Gaussian kernel density over `prototypes` (bandwidth h x spread per feature,
    NaN terms left out as in Ef; the constant normalisation is the same for every class)."""
    out = np.empty(len(X))
    for i in range(0, len(X), 2000):
        z = (X[i:i + 2000, None, :] - prototypes[None]) / (h * spread)
        e = np.nansum(0.5 * z * z, -1)
        m = e.min(1, keepdims=True)
        out[i:i + 2000] = m[:, 0] - np.log(np.exp(-(e - m)).mean(1))
    return out


def band_of(count):
    return np.select([count < 4, count < 30], [0, 1], 2)


def confusion_figures(conf):
    rec = np.diag(conf) / np.maximum(conf.sum(1), 1)
    return "accuracy %.3f, recall road %.3f rough %.3f obstacle %.3f" % (
        np.trace(conf) / conf.sum(), rec[0], rec[1], rec[2])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("work", help="a `perf/real_terrain.py --keep` directory")
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--knn", action="store_true", help="also the 25-nearest-neighbour vote")
    ap.add_argument("--likelihoods", action="store_true",
                    help="also K = 64 hard, K = 16 / 64 soft mixtures and kernel densities")
    a = ap.parse_args()
    warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN columns of tiny groups
    if not os.path.isdir(DATA):
        print("real_terrain_ceiling: skipped: %s is absent" % DATA)
        return 0
    vkt = os.path.join(a.build, "bin", "vkterrain")
    names, cols = feature_columns(vkt)
    scans = sorted(glob.glob(os.path.join(a.work, "scans", "*")))
    if not scans:
        print("real_terrain_ceiling: %s has no scans/ (run perf/real_terrain.py --keep)" % a.work,
              file=sys.stderr)
        return 1
    cells = {}
    kept = {True: [0, 0], False: [0, 0]}
    for d in scans:
        name = os.path.basename(d)
        f = cell_features(vkt, a.work, d)
        truth = np.load(os.path.join(d, "truth.npy"))
        cells[name] = (f, truth)
        labels_file = os.path.join(a.work, "out", name, "labels.npy")
        if os.path.exists(labels_file):
            labels = np.load(labels_file)
            iso = isolated(truth)
            evidence = (f[..., names.index("height_range")] > 0.1) | \
                       (f[..., names.index("height_above_local_ground")] > 0.2)
            for e in (True, False):
                m = iso & (evidence == e)
                kept[e][0] += int((labels[m] == 2).sum())
                kept[e][1] += int(m.sum())
    print("## Isolated truth obstacle cells kept (the held-out labels)\n")
    for e, what in ((True, "with vertical extent"), (False, "flat (points at ground height)")):
        k, n = kept[e]
        print("- %s: %d / %d (%.3f)" % (what, k, n, k / max(n, 1)))
    k = kept[True][0] + kept[False][0]
    n = kept[True][1] + kept[False][1]
    print("- all: %d / %d (%.3f)\n" % (k, n, k / max(n, 1)))

    rng = np.random.default_rng(0)
    sequences = sorted({n.split("_")[0] for n in cells})
    print("## Per-cell classifiers, leave one sequence out (no MRF)\n")
    runs = [("diagonal mixture K=%d" % K, K, "hard", 0) for K in (1, 4, 16)]
    if a.likelihoods:
        runs += [("diagonal mixture K=64", 64, "hard", 0), ("soft mixture K=16", 16, "soft", 0),
                 ("soft mixture K=64", 64, "soft", 0),
                 ("kernel density 1000, h=0.3", 1000, "kde", 0.3),
                 ("kernel density 1000, h=0.5", 1000, "kde", 0.5)]
    runs += [("kNN 25", 0, "knn", 0)] if a.knn else []
    for title, K, form, h in runs:
        conf, conf_mid = np.zeros((3, 3)), np.zeros((3, 3))
        for s in sequences:
            def stack(names_):
                Xs, ts, bs = [], [], []
                for n in names_:
                    f, t = cells[n]
                    X, c = design(f, names, cols)
                    m = (c > 0) & (t < 3)
                    Xs.append(X[m]); ts.append(t[m]); bs.append(band_of(c[m]))
                return np.concatenate(Xs), np.concatenate(ts), np.concatenate(bs)
            X, t, b = stack([n for n in cells if not n.startswith(s + "_")])
            Xt, tt, bt = stack([n for n in cells if n.startswith(s + "_")])
            if form == "knn":
                sel, tsel = b == 1, bt == 1
                mu, sd = X[sel].mean(0), X[sel].std(0) + 1e-9
                idx = rng.choice(int(sel.sum()), min(int(sel.sum()), 40000), replace=False)
                train, tl = ((X[sel] - mu) / sd)[idx], t[sel][idx]
                test = (Xt[tsel] - mu) / sd
                pred = np.concatenate([
                    np.stack([(tl[np.argpartition(((test[i:i + 500, None] - train[None]) ** 2).sum(-1),
                                                  25, 1)[:, :25]] == c).sum(1) for c in range(3)],
                             1).argmax(1) for i in range(0, len(test), 500)])
                np.add.at(conf_mid, (tt[tsel], pred), 1)
                continue
            E = np.full((len(Xt), 3), np.inf)
            for band in range(3):
                sel = bt == band
                for c in range(3):
                    m = (t == c) & (b == band)
                    if m.sum() < 15 or not sel.any():
                        continue
                    prior = np.log(m.sum() / (b == band).sum())
                    if form == "kde":
                        pick = rng.choice(int(m.sum()), min(K, int(m.sum())), replace=False)
                        spread = np.nanstd(X[b == band], 0) + 1e-6
                        E[sel, c] = kde_energy(Xt[sel], X[m][pick], h, spread) - prior
                        continue
                    comps = fit_mixture(X[m], K, rng)
                    if form == "soft":
                        E[sel, c] = soft_energy(Xt[sel], comps) - prior
                    else:
                        E[sel, c] = np.min(np.stack([energy(Xt[sel], q) for q in comps], 1),
                                           1) - prior
            p = E.argmin(1)
            np.add.at(conf, (tt, p), 1)
            np.add.at(conf_mid, (tt[bt == 1], p[bt == 1]), 1)
        line = "- %s: 4-29 points %s" % (title, confusion_figures(conf_mid))
        if form != "knn":
            line += "; every band %s" % confusion_figures(conf)
        print(line, flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
