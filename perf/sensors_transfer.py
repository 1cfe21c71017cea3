# SPDX-License-Identifier: Apache-2.0
"""Issue 28 item 3, the transfer figures: a model trained with `vkterrain train`'s defaults on
simulated HDL-64E scans only, scored on unseen simulated scans of other lidars (each at its own
height) of rural and forest scenes; obstacle and drivable recall pooled per sensor and scene.

  /usr/bin/python3 perf/sensors_transfer.py [--build build] [--train "ARGS"] [--classify "ARGS"]
      [--train-seeds 11 12] [--test-seeds 21 22 23] [--json-out F] [--keep DIR]

Every number comes from the CLI (`simulate scan`, `train`, `classify`, `eval --json`); this
script only pools the confusion matrices over the scans of a sensor and scene, and splits the
truth obstacle cells by what the scan shows of them (obstacle_kinds: standing, flat, no ground
seen; the simulator's default 100 m grid of 0.5 m cells).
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
# The lidars scored, each at a mounting typical of its use (m above the ground under it).
SENSORS = [("hdl64e-s2", 1.73), ("vlp16", 0.7), ("hdl32e", 2.2), ("os1-64", 1.3),
           ("os1-128", 1.0)]
SCENES = ["rural", "forest"]


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("sensors_transfer: failed: %s\n%s" % (" ".join(cmd), r.stderr.strip()))
    return r.stdout


def recalls(conf):
    c = np.array(conf, dtype=float)[:3, :]
    ratio = lambda a, b: float(a / b) if b > 0 else float("nan")
    return {"obstacle_recall": ratio(c[2, 2], c[2].sum()),
            "drivable_recall": ratio(c[:2, :2].sum(), c[:2].sum()),
            "rough_recall": ratio(c[1, 1], c[1].sum()),
            "obstacle_precision": ratio(c[2, 2], c[:, 2].sum())}


GRID_M, CELL_M, WINDOW = 100.0, 0.5, 3  # the simulator's and classify's defaults; 3 cells: 1.5 m


def obstacle_kinds(scan_bin, truth, labels):
    """Truth obstacle cells by what the scan shows of them, with the cells labelled obstacle:
    rows (cells, hit) for "standing" (the cell's highest return at least 0.25 m, the simulator's
    clearance, above the lowest return of the truth road/rough cells of the 7 x 7 window
    around), "flat" (below that: a return on the foot of a rock, the ground beside a bush) and
    "no ground seen" (no truth road/rough return in the window: a sparse sensor far out). The
    sensor frame's z: a tilt of 3 deg moves the window's edge 9 cm."""
    p = np.fromfile(scan_bin, np.float32).reshape(-1, 4)
    n = truth.shape[0]
    r = np.floor((GRID_M / 2 - p[:, 0]) / CELL_M).astype(int)  # row 0 ahead, column 0 left
    c = np.floor((GRID_M / 2 - p[:, 1]) / CELL_M).astype(int)
    ok = (r >= 0) & (r < n) & (c >= 0) & (c < n)
    r, c, z = r[ok], c[ok], p[ok, 2]
    zmax = np.full((n, n), -np.inf)
    np.maximum.at(zmax, (r, c), z)
    zmin = np.full((n, n), np.inf)
    np.minimum.at(zmin, (r, c), z)
    pad = np.pad(np.where(truth <= 1, zmin, np.inf), WINDOW, constant_values=np.inf)
    ground = np.full((n, n), np.inf)
    for a in range(2 * WINDOW + 1):
        for b in range(2 * WINDOW + 1):
            ground = np.minimum(ground, pad[a:a + n, b:b + n])
    ob = (truth == 2) & np.isfinite(zmax)
    seen = np.isfinite(ground)
    with np.errstate(invalid="ignore"):
        up = zmax - ground >= 0.25
    kinds = [ob & seen & up, ob & seen & ~up, ob & ~seen]
    return np.array([[m.sum(), (m & (labels == 2)).sum()] for m in kinds])


KINDS = ["standing", "flat", "no ground seen"]


def simulate(vkt, out, scene, seed, sensor, height):
    if not os.path.exists(os.path.join(out, "truth.npy")):
        run([vkt, "simulate", "scan", "--scene", scene, "--seed", str(seed), "--sensor", sensor,
             "--height", str(height), "--out", out])
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--train", default="", help="extra `vkterrain train` arguments")
    ap.add_argument("--classify", default="", help="extra `vkterrain classify` arguments")
    ap.add_argument("--train-seeds", nargs="*", type=int, default=[11, 12])
    ap.add_argument("--test-seeds", nargs="*", type=int, default=[21, 22, 23])
    ap.add_argument("--json-out")
    ap.add_argument("--keep", help="work directory to keep (default: a temporary one)")
    a = ap.parse_args()
    vkt = os.path.join(a.build, "bin", "vkterrain")
    work = a.keep or tempfile.mkdtemp(prefix="vkt-sensors-")
    os.makedirs(work, exist_ok=True)
    train = [simulate(vkt, os.path.join(work, "train", "%s%d" % (sc, s)), sc, s, "hdl64e-s2",
                      1.73) for sc in SCENES for s in a.train_seeds]
    model = os.path.join(work, "model.json")
    t = json.loads(run([vkt, "train", "--scans"] + train + ["--backend", "cpu", "--out", model,
                                                             "--json"] + a.train.split()))
    rows = {}
    for sensor, height in SENSORS:
        for scene in SCENES:
            conf = np.zeros((4, 4))
            kinds = np.zeros((3, 2))
            detected = []
            for seed in a.test_seeds:
                d = simulate(vkt, os.path.join(work, "test", "%s-%s%d" % (sensor, scene, seed)),
                             scene, seed, sensor, height)
                out = os.path.join(d, "out")
                c = json.loads(run([vkt, "classify", os.path.join(d, "scan.bin"), "--model", model,
                                    "--backend", "cpu", "--out", out, "--json"]
                                   + a.classify.split()))
                detected.append(c["sensor"].get("name"))
                e = json.loads(run([vkt, "eval", "--truth", os.path.join(d, "truth.npy"),
                                    "--labels", os.path.join(out, "labels.npy"), "--json"]))
                conf += np.array(e["confusion"])
                kinds += obstacle_kinds(os.path.join(d, "scan.bin"),
                                        np.load(os.path.join(d, "truth.npy")),
                                        np.load(os.path.join(out, "labels.npy")))
            f = recalls(conf)
            f["obstacle_kinds"] = {k: {"cells": int(kinds[i, 0]),
                                       "recall": float(kinds[i, 1] / kinds[i, 0])
                                       if kinds[i, 0] else float("nan")}
                                   for i, k in enumerate(KINDS)}
            f["detected"] = sorted(set(str(x) for x in detected))
            rows["%s %s" % (sensor, scene)] = f
    cols = ["obstacle_recall", "drivable_recall", "rough_recall", "obstacle_precision"]
    print("recipe chosen: %s; features: %s" % (t.get("recipe"), ", ".join(t.get("features", []))))
    print("| sensor, scene | detected | " + " | ".join(c.replace("_", " ") for c in cols) + " |")
    print("|---" * (len(cols) + 2) + "|")
    for k, f in rows.items():
        print("| %s | %s | " % (k, ", ".join(f["detected"])) +
              " | ".join("%.3f" % f[c] for c in cols) + " |")
    print("\nTruth obstacle cells by what the scan shows of them (cells, recall):")
    print("| sensor, scene | " + " | ".join(KINDS) + " |")
    print("|---" * (len(KINDS) + 1) + "|")
    for k, f in rows.items():
        print("| %s | " % k + " | ".join("%d, %.3f" % (f["obstacle_kinds"][x]["cells"],
                                                     f["obstacle_kinds"][x]["recall"])
                                         for x in KINDS) + " |")
    if a.json_out:
        with open(a.json_out, "w") as fh:
            json.dump({"train": a.train, "classify": a.classify, "train_seeds": a.train_seeds,
                       "test_seeds": a.test_seeds, "recipe": t.get("recipe"), "rows": rows}, fh,
                      indent=1)
    if not a.keep:
        shutil.rmtree(work)
    return 0


if __name__ == "__main__":
    sys.exit(main())
