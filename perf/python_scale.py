# SPDX-License-Identifier: Apache-2.0
"""Issue 18's figures, side by side in one run, written to perf/results/python-scale.md.

    PYTHONPATH=build/python /usr/bin/python3 perf/python_scale.py [--scans 100] [--out FILE]

1. `vkterrain classify DIR` on 100 scans in one process against 100 x its warmed per-scan time
   plus one set-up (target <= 1.3x), and against single-scan processes (10 of them, scaled).
2. Python's classify() overhead over C++ at 120k points or more: the call's wall time minus the
   C++ classifier's own total (ScanResult.timings["classify"]), median of repeats (target 1 ms),
   on the first simulated scan or on real ones (--overhead-scan, e.g. KITTI raw: 121-125k).
3. Dask on the CPU backend: throughput of 2 local workers against 1 (target >= 1.6x), runs
   alternated, medians.
Every figure records the device, the tree and the load (uptime) around it. A run that skips
figures (--skip) keeps the other sections of --out as they were, each with its own provenance.

    PYTHONPATH=build/python /usr/bin/python3 perf/python_scale.py --skip stream,dask \
        --overhead-scan ../shared/data/real/kitti_raw_10/000000.bin
"""
import argparse
import glob
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
# VKT_CLI / PYTHONPATH name another build's binaries (default: build/).
CLI = os.environ.get("VKT_CLI", os.path.join(ROOT, "build", "bin", "vkterrain"))


def sh(*args, **kw):
    return subprocess.run([str(a) for a in args], check=True, capture_output=True, text=True, **kw)


def load():
    return open("/proc/loadavg").read().split()[0]


def make_scans(d, distinct, total, azimuth_steps):
    """`distinct` simulated scans, linked under `total` names (the same work, more files)."""
    src = os.path.join(d, "src")
    scenes = ("rural", "urban", "forest")
    for k in range(distinct):
        out = os.path.join(src, str(k))
        sh(CLI, "simulate", "scan", "--scene", scenes[k % 3], "--seed", 100 + k,
           "--azimuth-steps", azimuth_steps, "--out", out)
    many = os.path.join(d, f"scans{total}")
    os.makedirs(many)
    for k in range(total):
        os.symlink(os.path.join(src, str(k % distinct), "scan.bin"),
                   os.path.join(many, f"{k:06d}.bin"))
    return many


def figure_stream(d, scans, backend):
    load0 = load()
    t0 = time.perf_counter()
    r = sh(CLI, "classify", scans, "--backend", backend, "--json", "--out", os.path.join(d, "o"))
    wall = time.perf_counter() - t0
    j = json.loads(r.stdout)
    n = j["classified"]
    bound = n * j["per_scan_ms"]["median"] + j["setup_ms"]
    files = sorted(glob.glob(os.path.join(scans, "*.bin")))[:10]
    singles = []
    for f in files:
        t = time.perf_counter()
        sh(CLI, "classify", f, "--backend", backend, "--out", os.path.join(d, "single"))
        singles.append(time.perf_counter() - t)
    return {"backend": backend, "device": j["device"], "scans": n, "total_ms": j["total_ms"],
            "process_wall_s": wall, "setup_ms": j["setup_ms"],
            "per_scan_median_ms": j["per_scan_ms"]["median"],
            "per_scan_max_ms": j["per_scan_ms"]["max"], "bound_ms": bound,
            "ratio": (j["total_ms"] - j["setup_ms"]) / (n * j["per_scan_ms"]["median"]),
            "single_process_median_s": statistics.median(singles),
            "load": f"{load0} -> {load()}"}


def figure_overhead(scan, backend, repeats, model):
    import numpy as np
    import vkterrain
    p4 = vkterrain.read_points(scan)
    p3 = np.ascontiguousarray(p4[:, :3])
    clf = vkterrain.TerrainClassifier(model=model, backend=backend)
    out = {"backend": clf.backend, "device": clf.device, "points": len(p4), "scan": scan,
           "model": clf.model, "load0": load()}
    for name, pts in (("n4_zero_copy", p4), ("n3_one_copy", p3)):
        for _ in range(3):
            clf.classify(pts)
        over, inner = [], []
        for _ in range(repeats):
            t = time.perf_counter()
            r = clf.classify(pts)
            wall = 1000 * (time.perf_counter() - t)
            over.append(wall - r.timings["classify"])
            inner.append(r.timings["classify"])
        out[name] = {"overhead_median_ms": statistics.median(over), "overhead_max_ms": max(over),
                     "classify_median_ms": statistics.median(inner)}
    out["load"] = f"{out.pop('load0')} -> {load()}"
    return out


def figure_dask(scans, d, rounds):
    runs = {1: [], 2: []}
    load0 = load()
    env = dict(os.environ)
    env.setdefault("PYTHONPATH", os.path.join(ROOT, "build", "python"))
    for k in range(rounds):
        for n in (1, 2):
            r = sh(sys.executable, "-m", "vkterrain.batch", scans, "--backend", "cpu",
                   "--scheduler", f"local:{n}", "--json", "--out", os.path.join(d, f"dask{n}"),
                   env=env)
            runs[n].append(json.loads(r.stdout)["scans_per_s"])
    one, two = statistics.median(runs[1]), statistics.median(runs[2])
    return {"one_worker_scans_per_s": one, "two_workers_scans_per_s": two, "ratio": two / one,
            "runs": runs, "load": f"{load0} -> {load()}"}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scans", type=int, default=100)
    ap.add_argument("--distinct", type=int, default=10)
    ap.add_argument("--dask-scans", type=int, default=40)
    ap.add_argument("--dask-rounds", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=30)
    ap.add_argument("--out", default=os.path.join(HERE, "results", "python-scale.md"))
    ap.add_argument("--skip", default="", help="comma-separated: stream, overhead, dask")
    ap.add_argument("--overhead-scan", action="append", default=[],
                    help="real scan(s) for the overhead figure (default: the first simulated one)")
    ap.add_argument("--overhead-model", default=None,
                    help="model of the overhead figure: sim for simulated scans (the default "
                    "there); the CLI's default model for --overhead-scan")
    a = ap.parse_args()
    skip = set(filter(None, a.skip.split(",")))
    tree = os.environ.get("VKT_TREE") or sh("git", "-C", ROOT, "rev-parse", "--short",
                                           "HEAD").stdout.strip()
    date = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    res = {"tree": tree, "date": date, "nproc": os.cpu_count()}
    with tempfile.TemporaryDirectory() as d:
        # 120k points a scan: HDL-64E at 2000 shots per laser and turn (KITTI's scans: 121-125k)
        need = "stream" not in skip or "dask" not in skip or ("overhead" not in skip and
                                                             not a.overhead_scan)
        scans = make_scans(d, a.distinct, a.scans, 2000) if need else None
        if "stream" not in skip:
            res["stream"] = [figure_stream(d, scans, b) for b in ("vulkan", "cpu")]
        if "overhead" not in skip:
            real = list(a.overhead_scan)
            picked = real or sorted(glob.glob(os.path.join(scans, "*.bin")))[:1]
            model = a.overhead_model or (None if real else "sim")
            res["overhead"] = [figure_overhead(f, b, a.repeats, model) for f in picked
                               for b in ("vulkan", "cpu")]
        if "dask" not in skip:
            few = os.path.join(d, "dask_in")
            os.makedirs(few)
            for f in sorted(glob.glob(os.path.join(scans, "*.bin")))[: a.dask_scans]:
                os.symlink(os.path.realpath(f), os.path.join(few, os.path.basename(f)))
            res["dask"] = figure_dask(few, d, a.dask_rounds)
    print(json.dumps(res, indent=2))
    write_markdown(res, a)


TITLE = "# Python and scale (issue 18)"
PROVENANCE = re.compile(r"^Measured at tree (\S+), (\d{4}-\d\d-\d\d \d\d:\d\d UTC)")


def sections_of(text):
    """The '## ' sections of a python-scale.md, by heading, each with its lines."""
    out, cur = {}, None
    for line in text.splitlines():
        if line.startswith("## "):
            cur = line
            out[cur] = []
        elif cur is not None:
            out[cur].append(line)
    return out


def write_markdown(res, a):
    cmd = "PYTHONPATH=build/python /usr/bin/python3 perf/python_scale.py " + " ".join(
        sys.argv[1:])
    made = f"Measured at tree {res['tree']}, {res['date']}, {res['nproc']} cores: `{cmd.strip()}`."
    new = {}
    if "stream" in res:
        head = ("## Many scans in one `vkterrain classify` process (target: total <= 1.3 x "
                "(N x warmed per-scan) + one set-up)")
        lines = ["", made + f" Scans: simulated HDL-64E (2000 shots per laser and turn, about "
                 f"120k points), {a.distinct} distinct ones linked under {a.scans} names.", "",
                 "| backend | device | scans | total s | set-up ms | per scan median ms (read, "
                 "classify, write) | max ms | (total - set-up) / (N x median) | one scan in its "
                 "own process, median s | load |", "|" + " --- |" * 10]
        for s in res["stream"]:
            lines.append(f"| {s['backend']} | {s['device']} | {s['scans']} | "
                         f"{s['total_ms'] / 1000:.2f} | {s['setup_ms']:.0f} | "
                         f"{s['per_scan_median_ms']:.1f} | {s['per_scan_max_ms']:.1f} | "
                         f"{s['ratio']:.3f} | {s['single_process_median_s']:.3f} | {s['load']} |")
        new[head] = lines + [""]
    if "overhead" in res:
        head = "## Python classify() overhead over C++ (target <= 1 ms a scan at 120k points)"
        lines = ["", made + f" Wall time of the Python call minus the C++ classifier's own "
                 f"total, median and max of {a.repeats} calls after 3 warm-ups.", "",
                 "| backend | device | scan | model | points | input | overhead median ms | max "
                 "ms | C++ classify median ms | load |", "|" + " --- |" * 10]
        for o in res["overhead"]:
            scan = "simulated" if o["scan"].startswith(tempfile.gettempdir()) else o["scan"]
            for name in ("n4_zero_copy", "n3_one_copy"):
                v = o[name]
                label = "(N, 4) float32, zero-copy" if name[1] == "4" else "(N, 3), one copy"
                lines.append(f"| {o['backend']} | {o['device']} | {scan} | {o['model']} | "
                             f"{o['points']} | {label} | {v['overhead_median_ms']:.3f} | "
                             f"{v['overhead_max_ms']:.3f} | {v['classify_median_ms']:.1f} | "
                             f"{o['load']} |")
        meds = [o[n]["overhead_median_ms"] for o in res["overhead"]
                for n in ("n4_zero_copy", "n3_one_copy")]
        worst = max(o[n]["overhead_max_ms"] for o in res["overhead"]
                    for n in ("n4_zero_copy", "n3_one_copy"))
        lines += ["", f"Median overhead {min(meds):.3f}-{max(meds):.3f} ms: the 1 ms target is "
                  f"{'met' if max(meds) <= 1 else 'missed'} by the median; the slowest single "
                  f"call's overhead was {worst:.3f} ms (at the load of its row)."]
        new[head] = lines + [""]
    if "dask" in res:
        k = res["dask"]
        head = "## Dask, CPU backend: 2 local workers against 1 (target >= 1.6x)"
        new[head] = [
            "", made + f" `python3 -m vkterrain.batch` on {a.dask_scans} scans, `--backend cpu`,"
            f" runs alternated 1, 2, 1, 2, ... ({a.dask_rounds} each); scans/s over the run "
            "without the cluster's start (each worker's classifier set-up included).", "",
            "| workers | scans/s (median) | runs | load |", "| --- | --- | --- | --- |",
            f"| 1 | {k['one_worker_scans_per_s']:.2f} | "
            f"{', '.join(f'{x:.2f}' for x in k['runs'][1])} | {k['load']} |",
            f"| 2 | {k['two_workers_scans_per_s']:.2f} | "
            f"{', '.join(f'{x:.2f}' for x in k['runs'][2])} | |",
            "", f"Ratio 2 / 1: **{k['ratio']:.2f}x**.", ""]
    # The sections this run skipped stay as the file had them.
    old = {}
    if os.path.exists(a.out):
        with open(a.out) as f:
            old = sections_of(f.read())
    merged = dict(old)
    merged.update(new)
    trees, dates = [], []
    for lines in merged.values():
        for line in lines:
            m = PROVENANCE.match(line)
            if m:
                trees.append(m.group(1))
                dates.append(m.group(2))
    loads = []  # every "a -> b" load of a table row
    for lines in merged.values():
        for line in lines:
            if line.startswith("|"):
                for pair in re.findall(r"(\d+\.\d+) -> (\d+\.\d+)", line):
                    loads += [float(x) for x in pair]
    uniq = lambda xs: ", ".join(dict.fromkeys(xs))
    out = [TITLE, "",
           "- command: `PYTHONPATH=build/python /usr/bin/python3 perf/python_scale.py` (each "
           "section names its arguments)",
           "- device: per row (llvmpipe, lavapipe's, for vulkan; the CPU reference for cpu)",
           f"- date: {uniq(sorted(dates))}", f"- tree: {uniq(trees)}",
           f"- load: {min(loads):.1f}-{max(loads):.1f} (per row: the 1-minute average before -> "
           "after each figure)" if loads else "- load: not recorded", ""]
    for head, lines in merged.items():
        out += [head] + lines
    with open(a.out, "w") as f:
        f.write("\n".join(out).rstrip("\n") + "\n")


if __name__ == "__main__":
    main()
