#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Terrain over a drive (issue 27): single-scan `classify` against `classify --temporal`, side by
side in one run, on a SemanticKITTI sequence folder (real, or `simulate scans`).

Truth of frame k: the labelled points of every frame so far (of those given) moved into frame k
by the poses (inv(Tr) P Tr, computed here independently of the C++ reader), moving classes
(raw ids 252-259) only from frame k itself, through `vkterrain truth` (rule v2). Scores, pooled
over the scored frames, over the cells within 40 m of the sensor whose truth is known (road,
rough, obstacle): coverage (labelled other than unknown), obstacle / drivable / rough recall,
obstacle precision; and the per-point ground F1 of each frame's own points (ground: raw ids
40 road, 44 parking, 48 sidewalk, 49 other-ground, 60 lane-marking, 72 terrain; 0, 1, 52, 99
unlabelled; predicted ground: the point's cell labelled road or rough).
Speed: `bench scans` with and without --temporal on the same scans, CPU and Vulkan.

--heldout: the models are trained here, leaving SEQ's sequence out (never scoring a scan a model
saw): on frames 0 and 5 of every other sequence folder beside SEQ (`vkterrain train --recipe
relative`). The single-scan model learns from each scan alone (truth of the scan); the fused
model from what `classify --temporal` gives the classifier: frame 0 alone, frame 5 with frame 0's
points fused into it (`--fused-out`), truth of frame 5 from the labelled points of both. The
single-scan run uses the single-scan model; the temporal run the fused model (and, for
comparison, the single-scan model: "temporal_single_model", scores only).

  /usr/bin/python3 perf/temporal/temporal_eval.py SEQ --frames 0-9 --score 5-9 --out DIR
  /usr/bin/python3 perf/temporal/temporal_eval.py SEQ --heldout --out DIR
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np

MOVING = range(252, 260)
GROUND = {40, 44, 48, 49, 60, 72}
UNLABELLED = {0, 1, 52, 99}


def frame_range(text):
    a, _, b = text.partition("-")
    return list(range(int(a), int(b or a) + 1))


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), r.stderr))
    return r.stdout


def poses_of(seq):
    """Sensor-to-world 4 x 4 poses, line k = frame k: inv(Tr) P Tr."""
    tr = None
    for line in open(os.path.join(seq, "calib.txt")):
        if line.startswith("Tr:"):
            tr = np.vstack([np.array(line.split()[1:], float).reshape(3, 4), [0, 0, 0, 1]])
    p = np.loadtxt(os.path.join(seq, "poses.txt")).reshape(-1, 3, 4)
    p = np.concatenate([p, np.tile([[[0, 0, 0, 1.0]]], (len(p), 1, 1))], axis=1)
    return [np.linalg.inv(tr) @ pk @ tr for pk in p]


def scan(seq, k):
    pts = np.fromfile(os.path.join(seq, "velodyne", "%06d.bin" % k), np.float32).reshape(-1, 4)
    lab = np.fromfile(os.path.join(seq, "labels", "%06d.label" % k), np.uint32) & 0xFFFF
    return pts, lab


def truth_of(args, seq, poses, frames, k, work):
    """Accumulated truth of frame k in its own grid (rows x cols, 255 ignored)."""
    inv_k = np.linalg.inv(poses[k])
    clouds, labels = [], []
    for j in frames[:frames.index(k) + 1]:  # the frames so far, in drive order
        pts, lab = scan(seq, j)
        if j != k:
            keep = ~np.isin(lab, list(MOVING))
            pts, lab = pts[keep], lab[keep]
        m = inv_k @ poses[j]
        xyz = pts[:, :3].astype(np.float64) @ m[:3, :3].T + m[:3, 3]
        clouds.append(np.hstack([xyz.astype(np.float32), pts[:, 3:4]]))
        labels.append(lab.astype(np.uint32))
    pb, lb, tb = (os.path.join(work, "acc_%06d.%s" % (k, e)) for e in ("bin", "label", "npy"))
    np.concatenate(clouds).astype(np.float32).tofile(pb)
    np.concatenate(labels).tofile(lb)
    run([args.bin, "truth", "--points", pb, "--point-labels", lb, "--out", tb])
    return np.load(tb)


def train_heldout(args, work):
    """Single-scan and fused models from frames 0 and 5 of the sequences beside args.seq."""
    root, held = os.path.split(os.path.normpath(args.seq))
    groups = {}  # sequence -> its single and fused training dirs
    for t in sorted(os.listdir(root)):
        seq = os.path.join(root, t)
        if t == held or not os.path.isfile(os.path.join(seq, "poses.txt")):
            continue
        frames = [0, 5]
        files = [os.path.join(seq, "velodyne", "%06d.bin" % k) for k in frames]
        if not all(os.path.exists(f) for f in files):
            continue
        fdir = os.path.join(work, "fused_" + t)
        run([args.bin, "classify", *files, "--out", os.path.join(work, "out_" + t), "--backend",
             "cpu", "--temporal", "--fused-out", fdir] + args.extra.split())
        poses = poses_of(seq)
        g = groups[t] = {"seq": seq, "single": [], "fused": []}
        if args.both_directions:  # frame 0 with frame 5 fused: the drive backwards
            bdir = os.path.join(work, "fused_back_" + t)
            run([args.bin, "classify", files[1], files[0], "--out",
                 os.path.join(work, "out_back_" + t), "--backend", "cpu", "--temporal",
                 "--fused-out", bdir] + args.extra.split())
            fd = os.path.join(bdir, "%06d" % frames[0])
            np.save(os.path.join(fd, "truth.npy"),
                    truth_of(args, seq, poses, frames[::-1], frames[0], fd))
            g["fused_back"] = fd
        for k in frames:
            d = os.path.join(work, "single_%s_%06d" % (t, k))
            os.makedirs(d, exist_ok=True)
            if not os.path.exists(os.path.join(d, "scan.bin")):
                os.symlink(os.path.abspath(files[frames.index(k)]), os.path.join(d, "scan.bin"))
            run([args.bin, "truth", "--points", files[frames.index(k)], "--point-labels",
                 os.path.join(seq, "labels", "%06d.label" % k), "--out",
                 os.path.join(d, "truth.npy")])
            g["single"].append(d)
            fd = os.path.join(fdir, "%06d" % k)
            np.save(os.path.join(fd, "truth.npy"), truth_of(args, seq, poses, frames, k, fd))
            g["fused"].append(fd)
    if args.both_directions:  # extra training cells, never a fold's test scan
        for g in groups.values():
            g["fused_train"] = g["fused"] + [g["fused_back"]]
    fused_flags = args.train_fused.split()
    cv = None
    if args.choose_band_offset:
        cv = choose_band_offset(args, work, groups)
        fused_flags += ["--band-offset", "obstacle:%s,0,0" % cv["chosen"]]
    models = {}
    for name in ("single", "fused"):
        models[name] = os.path.join(work, "model-%s.json" % name)
        train(args, [d for g in groups.values() for d in g.get(name + "_train", g[name])],
              models[name], fused_flags if name == "fused" else [])
    if cv and cv.get("own"):  # the second model of own cells: the single-scan model
        cv["own_flags"] = own_flags(cv["own"], models["single"])
    return models, cv


def own_flags(own, single_model):
    """classify's flags of an own-cell choice ("4" or "4+own": threshold, feature source)."""
    if own == "none":
        return []
    n, _, src = own.partition("+")
    return ["--own-model", single_model, "--own-min", n] + (["--own-features"] if src else [])


def train(args, dirs, out, flags):
    run([args.bin, "train", "--scans", *dirs, "--recipe", "relative", "--backend", "cpu", "--out",
         out] + args.train.split() + flags)


def choose_band_offset(args, work, groups):
    """The fused model's obstacle energy offset for cells of fewer than 4 points, chosen by
    leave-one-sequence-out over the training sequences only (their frame 5 with frame 0 fused,
    classified as the temporal run's classifier input, --fused-out): of the candidates whose
    pooled obstacle precision is at most 0.02 below the single-scan model's on the same cells,
    the one of the highest obstacle recall (else the most precise).
    With --own-models the candidates are pairs (offset, own-cell choice): "none" (the fused
    model everywhere) or N[+own] (cells of N own returns or more scored by the fold's single-scan
    model, on the fused or +own the own points' features). Rule (written before any run): of the
    pairs whose pooled obstacle precision is at most 0.02 below the single-scan model's and whose
    per-point ground F1 is at least the single-scan model's, the one of the highest obstacle
    recall; if none has that F1, the highest F1 of those within the precision; else the most
    precise."""
    trained = {}

    def fold_model(kind, flags, fold):
        key = (kind, tuple(flags), fold)
        if key not in trained:
            trained[key] = os.path.join(work, "cv-%s-%s-%d.json" % (kind, fold, len(trained)))
            train(args, [d for t, g in groups.items() if t != fold
                         for d in g.get(kind + "_train", g[kind])], trained[key], flags)
        return trained[key]

    def fold_scores(kind, flags, fold, own="none"):
        model = fold_model(kind, flags, fold)
        g = groups[fold]
        out = os.path.join(work, "cv-out-%s-%s" % (kind, fold))
        if kind == "single":  # frame 5 alone
            scan_bin = os.path.join(g[kind][1], "scan.bin")
            run([args.bin, "classify", scan_bin, "--model", model, "--backend", "cpu", "--out",
                 out])
            return np.load(os.path.join(out, "labels.npy")), g
        # frame 5 after frame 0, as the temporal run classifies it (the same fused input as
        # --fused-out gave the training, and --extra's label carry, if any)
        files = [os.path.join(g["seq"], "velodyne", "%06d.bin" % k) for k in (0, 5)]
        run([args.bin, "classify", *files, "--model", model, "--backend", "cpu", "--temporal",
             "--out", out] + args.extra.split() +
            own_flags(own, fold_model("single", [], fold)))
        return np.load(os.path.join(out, "000005", "labels.npy")), g

    def pooled(kind, flags, own="none"):
        sc = Score()
        for fold in groups:
            labels, g = fold_scores(kind, flags, fold, own)
            truth = np.load(os.path.join(g["fused"][1], "truth.npy"))
            pts, lab = scan(g["seq"], 5)
            score_frame(sc, truth, labels, pts, lab, args)
        r = sc.figures()
        r["ground_f1"] = f1(sc)
        return r

    rows = {"single": pooled("single", [])}
    owns = ["none"] + [o for o in args.own_models.split(",") if o]
    for v in args.choose_band_offset.split(","):
        for own in owns:
            key = v if own == "none" else "%s/%s" % (v, own)
            rows[key] = pooled("fused", args.train_fused.split() +
                               ["--band-offset", "obstacle:%s,0,0" % v], own)
            r = rows[key]
            print("band offset %s, own cells %s (leave-one-sequence-out on the training "
                  "sequences): obstacle precision %.3f, recall %.3f, drivable recall %.3f, "
                  "ground F1 %.4f" % (v, own, r["obstacle_precision"], r["obstacle_recall"],
                                      r["drivable_recall"], r["ground_f1"]), flush=True)
    single = rows["single"]
    floor = single["obstacle_precision"] - 0.02
    cands = [v for v in rows if v != "single"]
    ok = [v for v in cands if rows[v]["obstacle_precision"] >= floor]
    f1_ok = [v for v in ok if rows[v]["ground_f1"] >= single["ground_f1"]]
    if args.own_models and f1_ok:
        chosen = max(f1_ok, key=lambda v: rows[v]["obstacle_recall"])
    elif args.own_models and ok:
        chosen = max(ok, key=lambda v: rows[v]["ground_f1"])
    else:
        chosen = (max(ok, key=lambda v: rows[v]["obstacle_recall"]) if ok else
                  max(cands, key=lambda v: rows[v]["obstacle_precision"]))
    print("single-scan model on the folds: obstacle precision %.3f, recall %.3f, ground F1 %.4f"
          % (single["obstacle_precision"], single["obstacle_recall"], single["ground_f1"]))
    offset, _, own = chosen.partition("/")
    print("chosen: obstacle:%s,0,0, own cells %s" % (offset, own or "none"))
    return {"rows": rows, "chosen": offset, "own": own or "none"}


def within(n, cell, radius):
    half = n * cell / 2
    c = half - (np.arange(n) + 0.5) * cell
    return np.hypot(c[:, None], c[None, :]) <= radius


def point_cells(pts, n, cell):
    half = np.float32(n * cell / 2)
    row = np.floor((half - pts[:, 0]) * np.float32(1 / cell)).astype(np.int64)
    col = np.floor((half - pts[:, 1]) * np.float32(1 / cell)).astype(np.int64)
    ok = (row >= 0) & (row < n) & (col >= 0) & (col < n)
    return row, col, ok


class Score:
    def __init__(self):
        self.c = {}

    def add(self, name, num, den):
        a, b = self.c.get(name, (0, 0))
        self.c[name] = (a + int(num), b + int(den))

    def figures(self):
        return {k: (a / b if b else float("nan")) for k, (a, b) in self.c.items()}


def score_frame(s, truth, labels, pts, lab, args):
    n = truth.shape[0]
    near = within(n, args.cell, 40.0)
    known = near & (truth <= 2)
    row, col, ok = point_cells(pts, n, args.cell)
    own = np.zeros((n, n), np.int64)
    np.add.at(own, (row[ok], col[ok]), 1)
    for name, band in (("0", own == 0), ("1-3", (own >= 1) & (own <= 3)), ("4+", own >= 4)):
        pred = known & band & (labels == 2)
        s.add("obstacle_precision_own_" + name, np.sum(pred & (truth == 2)), np.sum(pred))
    s.add("coverage", np.sum(known & (labels != 3)), np.sum(known))
    for name, t in (("obstacle_recall", [2]), ("drivable_recall", [0, 1]), ("rough_recall", [1]),
                    ("road_recall", [0])):
        tm = near & np.isin(truth, t)
        s.add(name, np.sum(tm & np.isin(labels, t)), np.sum(tm))
    pred_obst = known & (labels == 2)
    s.add("obstacle_precision", np.sum(pred_obst & (truth == 2)), np.sum(pred_obst))
    ok &= ~np.isin(lab, list(UNLABELLED))
    pred = np.isin(labels[row[ok], col[ok]], [0, 1])
    true = np.isin(lab[ok], list(GROUND))
    tp, fp, fn = np.sum(pred & true), np.sum(pred & ~true), np.sum(~pred & true)
    s.add("ground_precision", tp, tp + fp)
    s.add("ground_recall", tp, tp + fn)
    s.add("_tp", tp, 1), s.add("_fp", fp, 1), s.add("_fn", fn, 1)


def f1(s):
    tp, fp, fn = (s.c[k][0] for k in ("_tp", "_fp", "_fn"))
    return 2 * tp / (2 * tp + fp + fn)


def bench(args, files, temporal, backend, models):
    model = ["--model", models["temporal" if temporal else "single"]] if models else []
    cmd = [args.bin, "bench", "scans", *files, "--repeat", str(args.repeat), "--backend", backend,
           "--json"] + args.common.split() + model + (
               ["--temporal"] + getattr(args, "temporal_flags", args.extra.split())
               if temporal else [])
    j = json.loads(run(cmd))
    return j["per_scan_ms"]["median"], j.get("fusion_ms", {}).get("median")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("seq")
    ap.add_argument("--frames", default="0-9")
    ap.add_argument("--score", default="5-9")
    ap.add_argument("--out", required=True)
    ap.add_argument("--bin", default="build/bin/vkterrain")
    ap.add_argument("--cell", type=float, default=0.5)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--backends", default="cpu,vulkan")
    ap.add_argument("--speed-rounds", type=int, default=1,
                    help="single-scan and temporal bench runs back to back this many times; the "
                         "medians and the median of the rounds' ratios are reported")
    ap.add_argument("--extra", default="", help="more flags for classify --temporal, one string")
    ap.add_argument("--common", default="", help="flags for both runs (e.g. '--model sim')")
    ap.add_argument("--heldout", action="store_true",
                    help="train the single-scan and fused models on the sequences beside SEQ")
    ap.add_argument("--train", default="", help="more flags for `vkterrain train`, one string")
    ap.add_argument("--train-fused", default="", help="more flags for the fused model's training")
    ap.add_argument("--both-directions", action="store_true",
                    help="with --heldout: the fused model also learns frame 0 with frame 5 fused "
                         "(each training sequence driven backwards)")
    ap.add_argument("--own-models", default="",
                    help="with --choose-band-offset: own-cell choices to try on the folds "
                         "(comma-separated N or N+own: cells of N own returns or more scored by "
                         "the single-scan model, on the fused or the own features)")
    ap.add_argument("--choose-band-offset", default="",
                    help="with --heldout: candidate obstacle offsets (comma-separated) for the fused "
                         "model's sparse cells, chosen on the training sequences only")
    args = ap.parse_args()
    frames, scored = frame_range(args.frames), frame_range(args.score)
    files = [os.path.join(args.seq, "velodyne", "%06d.bin" % k) for k in frames]
    os.makedirs(args.out, exist_ok=True)
    outs = {"single": os.path.join(args.out, "single"), "temporal": os.path.join(args.out, "temporal")}
    common = args.common.split()
    models = None
    if args.heldout:
        trained, cv = train_heldout(args, os.path.join(args.out, "train"))
        models = {"single": trained["single"], "temporal": trained["fused"]}
        outs["temporal_single_model"] = os.path.join(args.out, "temporal_single_model")

    def model_of(m):
        return ["--model", models[m if m in models else "single"]] if models else []

    two = cv.get("own_flags", []) if args.heldout and cv else []
    args.temporal_flags = args.extra.split() + two
    if two:
        outs["temporal_one_model"] = os.path.join(args.out, "temporal_one_model")

    run([args.bin, "classify", *files, "--out", outs["single"], "--backend", "cpu"] + common +
        model_of("single"))
    for m in [m for m in outs if m != "single"]:
        model = "temporal" if m == "temporal_one_model" else m
        run([args.bin, "classify", *files, "--out", outs[m], "--backend", "cpu"] + common +
            model_of(model) + ["--temporal", "--map-out", os.path.join(args.out, "map_" + m)] +
            (args.temporal_flags if m == "temporal" else args.extra.split()))
    poses = poses_of(args.seq)
    scores = {m: Score() for m in outs}
    for k in scored:
        truth = truth_of(args, args.seq, poses, frames, k, args.out)
        pts, lab = scan(args.seq, k)
        for m, d in outs.items():
            labels = np.load(os.path.join(d, "%06d" % k, "labels.npy"))
            score_frame(scores[m], truth, labels, pts, lab, args)
    result = {"band_offset_cv": cv} if args.heldout else {}
    for m, s in scores.items():
        fig = {k: v for k, v in s.figures().items() if not k.startswith("_")}
        fig["ground_f1"] = f1(s)
        result[m] = fig
    for backend in filter(None, args.backends.split(",")):
        runs = []  # single-scan and temporal back to back, --speed-rounds times: a shared machine
        for _ in range(args.speed_rounds):
            one, _ = bench(args, files, False, backend, models)
            fused, fusion = bench(args, files, True, backend, models)
            runs.append((one, fused, fusion, fused / one))
        med = [float(np.median([r[i] for r in runs])) for i in range(4)]
        result["speed_" + backend] = {"single_ms": med[0], "temporal_ms": med[1],
                                      "fusion_ms": med[2], "ratio": med[3], "rounds": runs}
    s, t = result["single"], result["temporal"]
    print("| figure | single-scan | temporal | ratio / difference |\n|---|---|---|---|")
    print("| coverage (<= 40 m) | %.3f | %.3f | %.2fx |" % (s["coverage"], t["coverage"],
                                                           t["coverage"] / s["coverage"]))
    for k in ("obstacle_recall", "drivable_recall", "rough_recall", "road_recall",
              "obstacle_precision", "obstacle_precision_own_0", "obstacle_precision_own_1-3",
              "obstacle_precision_own_4+", "ground_f1"):
        print("| %s | %.3f | %.3f | %+.3f |" % (k, s[k], t[k], t[k] - s[k]))
    for m in ("temporal_single_model", "temporal_one_model"):
        if m in result:
            print("%s: " % m + ", ".join("%s %.3f" % (k, v) for k, v in result[m].items()))
    for backend in filter(None, args.backends.split(",")):
        v = result["speed_" + backend]
        print("| per-frame ms, %s (median of rounds) | %.1f | %.1f (fusion %.1f) | %.2fx |" %
              (backend, v["single_ms"], v["temporal_ms"], v["fusion_ms"], v["ratio"]))
    with open(os.path.join(args.out, "result.json"), "w") as f:
        json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
