# SPDX-License-Identifier: Apache-2.0
"""How well posterior.npy is calibrated (issue 26 item 3): leave one sequence out over the
labelled SemanticKITTI scans (a class model trained on the other sequences, `vkterrain train`
on rule v2 truth, as perf/real_points.py does), the held-out scans classified with `--layers`;
per cell with a truth label (road, rough, obstacle) and a sampled label, each class's posterior
p against whether the truth is that class, in ten bins of p (a reliability table), the same for
the largest p (the label's confidence), the expected calibration error and the Brier score.

  python3 perf/point_posterior.py [--build build] [--keep WORK] [--posterior-sweeps K]
      [--posterior-temperature T] [--classify "..."] [--tag TAG]

Prints Markdown. The models and truth of a kept work directory (perf/real_points.py --keep)
are reused.
"""
import argparse
import json
import os
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from real_terrain import DATA, ROOT, run, scans_of  # noqa: E402

BINS = 10


def table(p, hit):
    """Rows (bin, cells, mean p, observed frequency) of the reliability table, and the ECE."""
    edges = np.linspace(0.0, 1.0, BINS + 1)
    which = np.minimum((p * BINS).astype(int), BINS - 1)
    rows, ece = [], 0.0
    for b in range(BINS):
        m = which == b
        n = int(m.sum())
        if n == 0:
            rows.append((edges[b], edges[b + 1], 0, float("nan"), float("nan")))
            continue
        mp, fr = float(p[m].mean()), float(hit[m].mean())
        ece += n / len(p) * abs(mp - fr)
        rows.append((edges[b], edges[b + 1], n, mp, fr))
    return rows, ece


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--backend", default="cpu")
    ap.add_argument("--rule", default="v2")
    ap.add_argument("--keep", help="work directory (perf/real_points.py's: models, truth reused)")
    ap.add_argument("--posterior-sweeps", type=int, default=32)
    ap.add_argument("--posterior-temperature", type=float, default=0.0,
                    help="0: the schedule's final temperature")
    ap.add_argument("--classify", default="", help="extra `vkterrain classify` arguments")
    ap.add_argument("--tag", default="posterior")
    a = ap.parse_args()
    if not os.path.isdir(DATA):
        print("point_posterior: skipped: %s is absent" % DATA)
        return 0
    vkt = os.path.join(a.build, "bin", "vkterrain")
    work = a.keep or tempfile.mkdtemp(prefix="vkt-point-posterior-")
    seqs = sorted(os.listdir(DATA))
    dirs = {}
    for s in seqs:
        for fr in scans_of(s):
            d = os.path.join(work, "scans", "%s_%s" % (s, fr))
            os.makedirs(d, exist_ok=True)
            scan = os.path.join(DATA, s, "velodyne", fr + ".bin")
            if not os.path.exists(os.path.join(d, "truth.npy")):
                if not os.path.exists(os.path.join(d, "scan.bin")):
                    os.symlink(scan, os.path.join(d, "scan.bin"))
                run([vkt, "truth", "--points", scan, "--point-labels",
                     os.path.join(DATA, s, "labels", fr + ".label"), "--out",
                     os.path.join(d, "truth.npy"), "--json", "--rule", a.rule])
            dirs.setdefault(s, []).append((fr, d))
    probs, hits, conf, right, brier, ms = [], [], [], [], [], []
    per_seq = {}
    for s in seqs:
        model = os.path.join(work, "model-%s.json" % s)
        if not os.path.exists(model):
            run([vkt, "train", "--scans"] + [d for t in seqs if t != s for _, d in dirs[t]]
                + ["--backend", "cpu", "--out", model, "--json"])
        ok = n = 0
        for fr, d in dirs[s]:
            out = os.path.join(work, "out-" + a.tag, "%s_%s" % (s, fr))
            if not os.path.exists(os.path.join(out, "posterior.npy")):
                j = json.loads(run([vkt, "classify", os.path.join(d, "scan.bin"), "--model", model,
                                    "--backend", a.backend, "--out", out, "--layers",
                                    "--posterior-sweeps", str(a.posterior_sweeps),
                                    "--posterior-temperature", str(a.posterior_temperature),
                                    "--json"]
                                   + a.classify.split()))
                ms.append((j["timings_ms"]["gibbs_sweeps"], j["timings_ms"]["gibbs_posterior"]))
            lab = np.load(os.path.join(out, "labels.npy")).ravel()
            post = np.load(os.path.join(out, "posterior.npy")).reshape(-1, 3)
            truth = np.load(os.path.join(d, "truth.npy")).ravel()
            m = (lab < 3) & (truth < 3)
            p, t = post[m], truth[m]
            onehot = np.eye(3)[t]
            probs.append(p.ravel())
            hits.append(onehot.ravel())
            conf.append(p.max(axis=1))
            right.append(p.argmax(axis=1) == t)
            brier.append(((p - onehot) ** 2).sum(axis=1))
            ok += int((lab[m] == t).sum())
            n += int(m.sum())
        per_seq[s] = (n, ok / n if n else float("nan"))
    p, h = np.concatenate(probs), np.concatenate(hits)
    c, r = np.concatenate(conf), np.concatenate(right).astype(float)
    rows, ece = table(p, h)
    crow, cece = table(c, r)
    print("Cells with a truth label (road, rough, obstacle) and a sampled label: %d over %d scans; "
          "K = %d posterior sweeps at %s; Brier score %.4f (sum over the 3 classes, mean per "
          "cell)." % (len(c), sum(len(v) for v in dirs.values()), a.posterior_sweeps,
             "T = %g" % a.posterior_temperature if a.posterior_temperature > 0
             else "the final temperature",
             float(np.concatenate(brier).mean())))
    print()
    print("| p bin | every class: (cell, class) pairs | mean p | observed frequency "
          "| largest p (the label): cells | mean p | observed accuracy |")
    print("|---|---|---|---|---|---|---|")
    for (lo, hi, n, mp, fr), (_, _, cn, cmp_, cfr) in zip(rows, crow):
        print("| [%.1f, %.1f%s | %d | %.3f | %.3f | %d | %.3f | %.3f |"
              % (lo, hi, "]" if hi == 1.0 else ")", n, mp, fr, cn, cmp_, cfr))
    print()
    print("Expected calibration error: every class %.4f, the label's confidence %.4f." % (ece, cece))
    print()
    print("| held-out sequence | cells | label accuracy |")
    print("|---|---|---|")
    for s, (n, acc) in per_seq.items():
        print("| %s | %d | %.4f |" % (s, n, acc))
    if ms:
        sw = float(np.median([x for x, _ in ms]))
        po = float(np.median([y for _, y in ms]))
        print()
        print("Cost (%s, median over the %d classify calls of this run): sweeps %.2f ms, "
              "posterior sweeps %.2f ms (%.2fx the schedule's)." % (a.backend, len(ms), sw, po,
                                                                   po / sw if sw else float("nan")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
