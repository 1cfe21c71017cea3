# SPDX-License-Identifier: Apache-2.0
"""Pipeline A on real terrain (issue 25): leave one sequence out over the labelled SemanticKITTI
scans of ../shared/data/real/semantickitti (train on every other sequence, classify and score
the scans of the one left out), every figure per sequence and pooled, as Markdown on stdout and
JSON in --json-out.

  python3 perf/real_terrain.py [--build build] [--train "ARGS"] [--classify "ARGS"]
      [--backend cpu] [--rule v2] [--sequences 01 04 ...] [--json-out F] [--pictures DIR]

Every number comes from the CLI (`vkterrain truth`, `train`, `classify`, `eval --json`); this
script only pools the confusion matrices and point counts over the scans of a sequence and over
all scans. Skips with one line where the data is absent.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
DATA = os.path.join(os.path.dirname(ROOT), "shared", "data", "real", "semantickitti", "sequences")


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("real_terrain: failed: %s\n%s" % (" ".join(cmd), r.stderr.strip()))
    return r.stdout


def scans_of(seq):
    d = os.path.join(DATA, seq, "velodyne")
    return sorted(f[:-4] for f in os.listdir(d) if f.endswith(".bin"))


def isolated_counts(truth, labels):
    """Truth obstacle cells none of whose 8 neighbours is a truth obstacle: (kept, total)."""
    t = truth == 2
    p = np.pad(t, 1)
    n = t.shape[0]
    nb = sum(p[1 + a:1 + a + n, 1 + b:1 + b + n] for a in (-1, 0, 1) for b in (-1, 0, 1)
             if (a, b) != (0, 0))
    iso = t & (nb == 0)
    return int((iso & (labels == 2)).sum()), int(iso.sum())


def figures(conf, ground, iso):
    c = np.array(conf, dtype=float)[:3, :]  # truth road, rough, obstacle x label 0..3

    def ratio(a, b):
        return float(a / b) if b > 0 else float("nan")

    f = {
        "obstacle_recall": ratio(c[2, 2], c[2].sum()),
        "drivable_recall": ratio(c[:2, :2].sum(), c[:2].sum()),
        "road_recall": ratio(c[0, 0], c[0].sum()),
        "rough_recall": ratio(c[1, 1], c[1].sum()),
        "obstacle_precision": ratio(c[2, 2], c[:, 2].sum()),
        "road_precision": ratio(c[0, 0], c[:, 0].sum()),
        "rough_precision": ratio(c[1, 1], c[:, 1].sum()),
        "isolated_obstacles_kept": ratio(iso[0], iso[1]),
    }
    for k, name in enumerate(["road", "rough", "obstacle"]):
        f[name + "_iou"] = ratio(c[k, k], c[k].sum() + c[:, k].sum() - c[k, k])
    tp, fp, fn = ground["true_positive"], ground["false_positive"], ground["false_negative"]
    p, r = ratio(tp, tp + fp), ratio(tp, tp + fn)
    f["ground_precision"], f["ground_recall"] = p, r
    f["ground_f1"] = ratio(2 * p * r, p + r)
    return f


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--train", default="", help="extra `vkterrain train` arguments")
    ap.add_argument("--classify", default="", help="extra `vkterrain classify` arguments")
    ap.add_argument("--backend", default="cpu")
    ap.add_argument("--rule", default="v2")
    ap.add_argument("--sequences", nargs="*", help="the folds (default: every sequence)")
    ap.add_argument("--json-out")
    ap.add_argument("--pictures", help="write each held-out scan's truth | labels PNG here")
    ap.add_argument("--keep", help="work directory to keep (default: a temporary one)")
    ap.add_argument("--pwpp", help="a Patchwork++ driver (../shared/peers/build-patchworkpp.sh): "
                    "also score its per-point ground mask on the same points")
    ap.add_argument("--no-remission", action="store_true",
                    help="classify the held-out scans as x, y, z only (.npy N x 3), as a scan "
                         "without remission reads; the models are trained as usual")
    a = ap.parse_args()
    if not os.path.isdir(DATA):
        print("real_terrain: skipped: %s is absent" % DATA)
        return 0
    vkt = os.path.join(a.build, "bin", "vkterrain")
    work = a.keep or tempfile.mkdtemp(prefix="vkt-real-terrain-")
    os.makedirs(work, exist_ok=True)
    seqs = sorted(os.listdir(DATA))
    folds = a.sequences or seqs
    dirs = {}
    for s in seqs:
        for fr in scans_of(s):
            d = os.path.join(work, "scans", "%s_%s" % (s, fr))
            os.makedirs(d, exist_ok=True)
            scan = os.path.join(DATA, s, "velodyne", fr + ".bin")
            if not os.path.exists(os.path.join(d, "scan.bin")):
                os.symlink(scan, os.path.join(d, "scan.bin"))
            rule = ["--rule", a.rule] if a.rule else []
            run([vkt, "truth", "--points", scan, "--point-labels",
                 os.path.join(DATA, s, "labels", fr + ".label"), "--out",
                 os.path.join(d, "truth.npy"), "--json"] + rule)
            dirs.setdefault(s, []).append((fr, d))
    rows, pooled = {}, {"conf": np.zeros((4, 4)), "ground": None, "iso": [0, 0]}

    def add_ground(acc, g):
        if acc is None:
            return dict(g)
        return {k: acc[k] + g[k] for k in acc}

    for s in folds:
        model = os.path.join(work, "model-%s.json" % s)
        train_dirs = [d for t in seqs if t != s for _, d in dirs[t]]
        run([vkt, "train", "--scans"] + train_dirs + ["--backend", "cpu", "--out", model, "--json"]
            + a.train.split())
        acc = {"conf": np.zeros((4, 4)), "ground": None, "iso": [0, 0]}
        for fr, d in dirs[s]:
            out = os.path.join(work, "out", "%s_%s" % (s, fr))
            scan = os.path.join(d, "scan.bin")
            if a.no_remission:
                xyz = np.fromfile(scan, np.float32).reshape(-1, 4)[:, :3]
                scan = os.path.join(work, "xyz_%s_%s.npy" % (s, fr))
                np.save(scan, np.ascontiguousarray(xyz))
            run([vkt, "classify", scan, "--model", model, "--backend",
                 a.backend, "--out", out, "--json"] + a.classify.split())
            picture = ["--picture", os.path.join(a.pictures, "%s_%s.png" % (s, fr))] \
                if a.pictures else []
            if a.pictures:
                os.makedirs(a.pictures, exist_ok=True)
            e = json.loads(run([vkt, "eval", "--truth", os.path.join(d, "truth.npy"), "--labels",
                                os.path.join(out, "labels.npy")] + picture + ["--points",
                                os.path.join(d, "scan.bin"), "--point-labels",
                                os.path.join(DATA, s, "labels", fr + ".label"), "--json"]))
            truth = np.load(os.path.join(d, "truth.npy"))
            labels = np.load(os.path.join(out, "labels.npy"))
            kept, total = isolated_counts(truth, labels)
            if a.pwpp:
                run([a.pwpp, "--reps", "1", "--out", work, scan])
                stem = os.path.splitext(os.path.basename(scan))[0]
                g = json.loads(run([vkt, "eval", "--ground-mask",
                                    os.path.join(work, stem + "_first.npy"), "--points", scan,
                                    "--point-labels",
                                    os.path.join(DATA, s, "labels", fr + ".label"), "--json"]))
                for k in (acc, pooled):
                    k["pwpp"] = add_ground(k.get("pwpp"), g["points"])
            for k in (acc, pooled):
                k["conf"] += np.array(e["confusion"])
                k["ground"] = add_ground(k["ground"], e["points"])
                k["iso"][0] += kept
                k["iso"][1] += total
        rows[s] = figures(acc["conf"], acc["ground"], acc["iso"])
        if a.pwpp:
            rows[s]["pwpp_ground_f1"] = figures(acc["conf"], acc["pwpp"], acc["iso"])["ground_f1"]
    rows["pooled"] = figures(pooled["conf"], pooled["ground"], pooled["iso"])
    if a.pwpp:
        rows["pooled"]["pwpp_ground_f1"] = figures(pooled["conf"], pooled["pwpp"],
                                                   pooled["iso"])["ground_f1"]
    cols = ["obstacle_recall", "drivable_recall", "road_recall", "rough_recall",
            "obstacle_precision", "isolated_obstacles_kept", "road_iou", "rough_iou",
            "obstacle_iou", "ground_f1"] + (["pwpp_ground_f1"] if a.pwpp else [])
    print("| sequence | " + " | ".join(c.replace("_", " ") for c in cols) + " |")
    print("|---" * (len(cols) + 1) + "|")
    for s, f in rows.items():
        print("| %s | " % s + " | ".join("%.3f" % f[c] for c in cols) + " |")
    if a.json_out:
        with open(a.json_out, "w") as fh:
            json.dump({"train": a.train, "classify": a.classify, "backend": a.backend,
                       "rule": a.rule, "rows": rows}, fh, indent=1)
    if not a.keep:
        shutil.rmtree(work)
    return 0


if __name__ == "__main__":
    sys.exit(main())
