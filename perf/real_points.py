# SPDX-License-Identifier: Apache-2.0
"""Per-point labels on real scans (issue 26 item 5): leave one sequence out over the labelled
SemanticKITTI scans of ../shared/data/real/semantickitti (train on every other sequence as
perf/real_terrain.py does, classify the held-out scans with `--point-labels`), per-point
ground precision / recall / F1 per sequence and pooled, beside Patchwork++'s ground masks of
the same scans on the same points (built from ../shared/peers; skipped where absent).

  python3 perf/real_points.py [--build build] [--backend cpu] [--rule v2] [--sequences ...]
      [--pwpp DRIVER] [--picture SEQ_FRAME --picture-out F.png] [--json-out F]

Every score comes from `vkterrain eval --json` (--predicted-points for ours, --ground-mask for
Patchwork++'s); this script sums the point counts.
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile


sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from real_terrain import DATA, ROOT, run, scans_of  # noqa: E402

PEERS = os.path.join(os.path.dirname(ROOT), "shared", "peers")
KEYS = ("true_positive", "false_positive", "false_negative")


def scores(acc):
    tp, fp, fn = (acc[k] for k in KEYS)
    p = tp / (tp + fp) if tp + fp else float("nan")
    r = tp / (tp + fn) if tp + fn else float("nan")
    return p, r, (2 * tp / (2 * tp + fp + fn) if tp else float("nan"))


def add(acc, e):
    for k in KEYS:
        acc[k] = acc.get(k, 0) + e["points"][k]


def patchwork(a, work):
    if a.pwpp:
        return a.pwpp
    script = os.path.join(PEERS, "build-patchworkpp.sh")
    if not os.path.exists(script):
        return None
    return run(["bash", script, os.path.join(work, "pwpp")]).strip().splitlines()[-1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--backend", default="cpu")
    ap.add_argument("--rule", default="v2")
    ap.add_argument("--train", default="", help="extra `vkterrain train` arguments")
    ap.add_argument("--classify", default="", help="extra `vkterrain classify` arguments")
    ap.add_argument("--fold-classify", help="JSON {sequence: extra classify arguments}: per "
                    "held-out sequence (thresholds chosen without it, perf/point_thresholds.py)")
    ap.add_argument("--sequences", nargs="*")
    ap.add_argument("--pwpp", help="a built Patchwork++ driver (default: build one)")
    ap.add_argument("--no-pwpp", action="store_true")
    ap.add_argument("--keep", help="work directory to keep (models, truth and outputs reused)")
    ap.add_argument("--tag", default="", help="outputs in out-TAG/ (variants of --classify)")
    ap.add_argument("--picture", help="SEQ_FRAME whose point labels to keep (perf/point_picture.py)")
    ap.add_argument("--json-out")
    a = ap.parse_args()
    if not os.path.isdir(DATA):
        print("real_points: skipped: %s is absent" % DATA)
        return 0
    vkt = os.path.join(a.build, "bin", "vkterrain")
    work = a.keep or tempfile.mkdtemp(prefix="vkt-real-points-")
    os.makedirs(work, exist_ok=True)
    pwpp = None if a.no_pwpp else patchwork(a, work)
    seqs = sorted(os.listdir(DATA))
    dirs = {}
    for s in seqs:
        for fr in scans_of(s):
            d = os.path.join(work, "scans", "%s_%s" % (s, fr))
            os.makedirs(d, exist_ok=True)
            scan = os.path.join(DATA, s, "velodyne", fr + ".bin")
            if not os.path.exists(os.path.join(d, "scan.bin")):
                os.symlink(scan, os.path.join(d, "scan.bin"))
                run([vkt, "truth", "--points", scan, "--point-labels",
                     os.path.join(DATA, s, "labels", fr + ".label"), "--out",
                     os.path.join(d, "truth.npy"), "--json", "--rule", a.rule])
            dirs.setdefault(s, []).append((fr, d))
    rows, pooled = {}, {"cell": {}, "point": {}, "pwpp": {}}
    fold = json.load(open(a.fold_classify)) if a.fold_classify else {}
    for s in a.sequences or seqs:
        model = os.path.join(work, "model-%s.json" % s)
        if not os.path.exists(model):
            run([vkt, "train", "--scans"] + [d for t in seqs if t != s for _, d in dirs[t]]
                + ["--backend", "cpu", "--out", model, "--json"] + a.train.split())
        acc = {"cell": {}, "point": {}, "pwpp": {}}
        scans = [os.path.join(DATA, s, "velodyne", fr + ".bin") for fr, _ in dirs[s]]
        if pwpp and not os.path.isdir(os.path.join(work, "pw", s)):
            os.makedirs(os.path.join(work, "pw", s), exist_ok=True)
            run([pwpp, "--reps", "1", "--out", os.path.join(work, "pw", s)] + scans)
        for fr, d in dirs[s]:
            out = os.path.join(work, "out" + ("-" + a.tag if a.tag else ""), "%s_%s" % (s, fr))
            scan = os.path.join(d, "scan.bin")
            labels = os.path.join(DATA, s, "labels", fr + ".label")
            if not os.path.exists(os.path.join(out, "point_labels.npy")):  # kept work: reused
                run([vkt, "classify", scan, "--model", model, "--backend", a.backend, "--out",
                     out, "--point-labels", "--json"] + a.classify.split()
                    + fold.get(s, "").split())
            pts = ["--points", scan, "--point-labels", labels, "--json"]
            ours = json.loads(run([vkt, "eval", "--predicted-points",
                                   os.path.join(out, "point_labels.npy")] + pts))
            cell = json.loads(run([vkt, "eval", "--labels", os.path.join(out, "labels.npy"),
                                   "--rule", a.rule] + pts))
            for k in (acc, pooled):
                add(k["point"], ours)
                add(k["cell"], cell)
            if pwpp:
                mask = os.path.join(work, "pw", s, "%s_first.npy" % fr)
                pw = json.loads(run([vkt, "eval", "--ground-mask", mask] + pts))
                for k in (acc, pooled):
                    add(k["pwpp"], pw)
        rows[s] = acc
    rows["pooled"] = pooled
    print("| sequence | scans | ours (per point): precision | recall | F1 | cell labels only: F1 "
          "| Patchwork++: precision | recall | F1 | ours - Patchwork++ F1 |")
    print("|---" * 10 + "|")
    for s, acc in rows.items():
        n = len(dirs[s]) if s in dirs else sum(len(v) for v in dirs.values())
        p, r, f = scores(acc["point"])
        cf = scores(acc["cell"])[2]
        pp, pr, pf = scores(acc["pwpp"]) if acc["pwpp"] else (float("nan"),) * 3
        print("| %s | %d | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %+.4f |"
              % (s, n, p, r, f, cf, pp, pr, pf, f - pf))
    if a.json_out:
        with open(a.json_out, "w") as fh:
            json.dump({"backend": a.backend, "rule": a.rule, "rows": rows}, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
