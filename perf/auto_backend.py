# SPDX-License-Identifier: Apache-2.0
"""What `--backend auto` picks on this device, against both paths (issue 30 item 1), written to
perf/results/auto-backend.md.

    /usr/bin/python3 perf/auto_backend.py [--reps 3] [--only classify,psd] [--out FILE]
    /usr/bin/python3 perf/auto_backend.py --python [--reps 3]   # -> auto-backend-python.md

Every command that takes --backend, on a small representative input made here: its wall time end
to end (process start to exit, as a user waits for it) with --backend cpu, --backend vulkan and
--backend auto, the runs of one command interleaved (cpu, vulkan, auto, cpu, ...), medians of
--reps. Auto is right when its choice is the faster path's by median (or within 10 %: the
machine's noise). Pipeline A's commands decide on their first scan (host/mrf/auto_path.h), so
each model (real: a short schedule; sim: 100 sweeps) has its rows; the rest follow the table of
tools/vkterrain/auto_backend.cpp. Run on the device in question: lavapipe unless VK_ICD_FILENAMES
says otherwise. The tree, the device and the load (before -> after each row) go into the table.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
BIN = os.environ.get("VKT_BIN_DIR", os.path.join(ROOT, "build", "bin"))
CLI = os.path.join(BIN, "vkterrain")
RAW = os.path.join(ROOT, "..", "shared", "data", "real", "kitti_raw_10")
# lavapipe alone, as perf/run.sh and ctest: without it the loader opens every installed driver in
# each process (a few hundred ms on these machines), which would swamp the shorter commands.
os.environ.setdefault("VK_ICD_FILENAMES", "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json")


def load():
    return open("/proc/loadavg").read().split()[0]


def run(args, env=None):
    """Wall seconds of one `vkterrain ARGS --json` and its JSON."""
    t = time.perf_counter()
    r = subprocess.run([CLI, *args, "--json"], capture_output=True, text=True,
                       env=dict(os.environ, VKTERRAIN_PROGRESS="0", **(env or {})))
    wall = time.perf_counter() - t
    if r.returncode != 0:
        raise SystemExit(f"vkterrain {' '.join(args)} -> {r.returncode}\n{r.stderr}")
    return wall, json.loads(r.stdout)


def inputs(tmp):
    """The small inputs every command gets: (name, args without --backend) in the table's order."""
    rng = np.random.default_rng(1)
    scans = sorted(os.path.join(RAW, f) for f in os.listdir(RAW) if f.endswith(".bin"))
    sim = os.path.join(tmp, "sim")
    subprocess.run([CLI, "simulate", "scan", "--scene", "rural", "--seed", "1", "--out", sim],
                   check=True, capture_output=True)
    np.save(os.path.join(tmp, "img.npy"), rng.integers(0, 256, (480, 640), dtype=np.uint8))
    np.save(os.path.join(tmp, "psd.npy"), rng.standard_normal((4096, 512)).astype(np.float32))
    np.save(os.path.join(tmp, "iri.npy"),
            np.cumsum(rng.standard_normal((2000, 2000)) * 1e-3, axis=1).astype(np.float32))
    x = rng.standard_normal((2000, 20)).astype(np.float32)
    y = rng.integers(0, 4, 2000).astype(np.int32)
    x += y[:, None].astype(np.float32)
    np.save(os.path.join(tmp, "x.npy"), x)
    np.save(os.path.join(tmp, "y.npy"), y)
    np.save(os.path.join(tmp, "xt.npy"), rng.standard_normal((5000, 20)).astype(np.float32))
    subprocess.run([CLI, "classifier", "fit", "--kind", "pnn", "--train", f"{tmp}/x.npy",
                    "--labels", f"{tmp}/y.npy", "--out", f"{tmp}/pnn", "--backend", "cpu"],
                   check=True, capture_output=True)
    subprocess.run([CLI, "simulate", "drive", "--seed", "1", "--minutes", "1", "--no-png",
                    "--out", f"{tmp}/drive"], check=True, capture_output=True)
    subprocess.run([CLI, "simulate", "striper", "--samples", "20", "--out", f"{tmp}/striper"],
                   check=True, capture_output=True)
    o = f"{tmp}/o"
    rows = []
    for model in ("real", "sim"):
        rows += [
            (f"classify 1 raw scan, --model {model}",
             ["classify", scans[0], "--model", model, "--out", o]),
            (f"classify 10 raw scans, --model {model}",
             ["classify", *scans, "--model", model, "--out", o]),
            (f"bench scans 10 raw x 3, --model {model}",
             ["bench", "scans", *scans, "--repeat", "3", "--model", model]),
        ]
    rows += [
        ("demo (sim model, 100 sweeps)", ["demo", "--out", o]),
        ("features cells (1 raw scan, 200 x 200)", ["features", "cells", scans[0], "--out",
                                                    f"{o}.npy"]),
        ("train (1 simulated scan)", ["train", "--scans", sim, "--out", f"{o}.json"]),
        ("features glcm 640 x 480, 256 levels", ["features", "glcm", "--input", f"{tmp}/img.npy",
                                                 "--levels", "256", "--out", f"{o}.npy"]),
        ("features glcm 640 x 480, 32 levels", ["features", "glcm", "--input", f"{tmp}/img.npy",
                                                "--levels", "32", "--out", f"{o}.npy"]),
        ("features psd 4096 x 512", ["features", "psd", "--input", f"{tmp}/psd.npy", "--dx",
                                     "0.05", "--out", f"{o}.npy"]),
        ("features iri --batch 2000 x 2000", ["features", "iri", "--batch", f"{tmp}/iri.npy",
                                              "--dx", "0.25", "--out", f"{o}.npy"]),
        ("classifier predict (PNN, 2000 train, 5000 x 20)",
         ["classifier", "predict", "--model", f"{tmp}/pnn", "--input", f"{tmp}/xt.npy", "--out",
          f"{o}.npy"]),
        ("fuse (1-minute drive, fixed SVM)", ["fuse", "--drive", f"{tmp}/drive", "--no-svm-search",
                                              "--sensor-weights", "probability",
                                              "--out", f"{o}-fuse"]),
        ("striper (20 samples)", ["striper", "--data", f"{tmp}/striper", "--latency-images", "5",
                                  "--out", f"{o}-striper"]),
    ]
    return rows


# One process: a TerrainClassifier(backend=B, model=M) over the scans FRAMES times; prints the
# path taken and auto's reason (PYTHONPATH: build/python).
PYTHON_STREAM = """
import json, sys, vkterrain
backend, model, frames, scans = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4:]
points = [vkterrain.read_points(p) for p in scans]
clf = vkterrain.TerrainClassifier(backend=backend, model=model)
for k in range(frames):
    clf.classify(points[k % len(points)])
print(json.dumps({"backend": clf.backend, "auto": clf.auto or {}}))
"""


def run_python(backend, model, frames, scans):
    """Wall seconds of one Python stream and its JSON."""
    env = dict(os.environ, PYTHONPATH=os.path.join(os.path.dirname(BIN), "python"))
    t = time.perf_counter()
    r = subprocess.run(["/usr/bin/python3", "-c", PYTHON_STREAM, backend, model, str(frames),
                        *scans], capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t
    if r.returncode != 0:
        raise SystemExit(f"python stream {backend} {model} -> {r.returncode}\n{r.stderr}")
    return wall, json.loads(r.stdout)


def python_rows():
    """(name, model, frames): TerrainClassifier streams over the ten raw scans."""
    return [(f"TerrainClassifier, {n} frames of the raw scans, model {m}", m, n)
            for m in ("real", "sim") for n in (10, 100)]


def measure(args, reps):
    wall = {"cpu": [], "vulkan": [], "auto": []}
    chosen, reason = None, ""
    for _ in range(reps):
        for b in ("cpu", "vulkan", "auto"):
            w, j = run([*args, "--backend", b])
            wall[b].append(w)
            if b == "auto":
                chosen = j["backend"]
                reason = j.get("auto", {}).get("reason", "")
    med = {b: statistics.median(v) for b, v in wall.items()}
    return med, chosen, reason


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--only", default="", help="comma-separated substrings of the rows to run")
    ap.add_argument("--out", default=os.path.join(HERE, "results", "auto-backend.md"))
    ap.add_argument("--python", action="store_true",
                    help="the Python classifier's rows instead (auto-backend-python.md)")
    a = ap.parse_args()
    if a.python:
        return main_python(a)
    device = json.loads(subprocess.run([CLI, "devices", "--json"], capture_output=True,
                                       text=True).stdout)
    dev = next(d for d in device["devices"] if d["chosen"])
    tree = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
    lines = []
    with tempfile.TemporaryDirectory(prefix="vkt-auto-") as tmp:
        for name, args in inputs(tmp):
            if a.only and not any(s in name for s in a.only.split(",")):
                continue
            before = load()
            med, chosen, reason = measure(args, a.reps)
            faster = "cpu" if med["cpu"] <= med["vulkan"] else "vulkan"
            other = "vulkan" if chosen == "cpu" else "cpu"
            right = chosen == faster or med[chosen] <= 1.1 * med[other]
            lines.append(f"| {name} | {1000 * med['cpu']:.0f} | {1000 * med['vulkan']:.0f} | "
                         f"{1000 * med['auto']:.0f} | {chosen} | {'yes' if right else 'NO'} | "
                         f"{reason} | {before} -> {load()} |")
            print(lines[-1], file=sys.stderr)
    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    with open(a.out, "w") as f:
        f.write(f"""# What `--backend auto` picks, against both paths (issue 30 item 1)

- command: `/usr/bin/python3 perf/auto_backend.py --reps {a.reps}`
- device: {dev['name']} ({dev['type']}), {os.cpu_count()} cores shared with other work
- date: {stamp}
- tree: {tree}
- load: per row, the 1-minute average before -> after it
- each figure: the wall time of the whole command (process start to exit), median of {a.reps},
  the three backends' runs interleaved; auto is right when it took the faster path by median or
  one within 10 % of it; auto's own time includes its measurement where it measures

| command and input | cpu ms | vulkan ms | auto ms | auto took | right | auto's reason | load before -> after |
| --- | --- | --- | --- | --- | --- | --- | --- |
""" + "\n".join(lines) + "\n")


def main_python(a):
    """TerrainClassifier(backend=...) on streams of the raw scans: the three backends
    interleaved, medians of --reps, into perf/results/auto-backend-python.md."""
    scans = sorted(os.path.join(RAW, f) for f in os.listdir(RAW) if f.endswith(".bin"))
    device = json.loads(subprocess.run([CLI, "devices", "--json"], capture_output=True,
                                       text=True).stdout)
    dev = next(d for d in device["devices"] if d["chosen"])
    tree = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
    lines = []
    for name, model, frames in python_rows():
        if a.only and not any(s in name for s in a.only.split(",")):
            continue
        before = load()
        wall = {"cpu": [], "vulkan": [], "auto": []}
        for _ in range(a.reps):
            for b in ("cpu", "vulkan", "auto"):
                w, j = run_python(b, model, frames, scans)
                wall[b].append(w)
                if b == "auto":
                    chosen, reason = j["backend"], j["auto"].get("reason", "")
        med = {b: statistics.median(v) for b, v in wall.items()}
        faster = "cpu" if med["cpu"] <= med["vulkan"] else "vulkan"
        other = "vulkan" if chosen == "cpu" else "cpu"
        right = chosen == faster or med[chosen] <= 1.1 * med[other]
        lines.append(f"| {name} | {1000 * med['cpu']:.0f} | {1000 * med['vulkan']:.0f} | "
                     f"{1000 * med['auto']:.0f} | {chosen} | {'yes' if right else 'NO'} | "
                     f"{reason} | {before} -> {load()} |")
        print(lines[-1], file=sys.stderr)
    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    out = os.path.join(HERE, "results", "auto-backend-python.md")
    with open(out, "w") as f:
        f.write(f"""# What `TerrainClassifier(backend="auto")` picks, against both paths (issue 30 item 1)

- command: `/usr/bin/python3 perf/auto_backend.py --python --reps {a.reps}`
- device: {dev['name']} ({dev['type']}), {os.cpu_count()} cores shared with other work
- date: {stamp}
- tree: {tree}
- load: per row, the 1-minute average before -> after it
- each figure: the wall time of one Python process (start, read the ten raw scans, build the
  classifier, classify the frames cycling them, exit), median of {a.reps}, the three backends'
  runs interleaved; auto is right when it took the faster path by median or one within 10 % of
  it; auto's time includes its measurement (host/mrf/auto_path.h: a stream, so always measured
  on a CPU-type device)

| stream | cpu ms | vulkan ms | auto ms | auto took | right | auto's reason | load before -> after |
| --- | --- | --- | --- | --- | --- | --- | --- |
""" + "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
