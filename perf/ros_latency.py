#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""vkterrain_node's latency per cloud (issue 31 item 4), written to perf/results/ros.md.

The target: the node's callback p50 (the cloud's arrival in the callback -> the grid's
publication) at most 2 ms over the median of plain, back-to-back `vkterrain bench scans` on the
same scans and backend. The summary's TARGET line states that comparison for the first --variant
(the node as users run it) against the plain bench, and says so where the plain bench's own
block medians spread more than the target (a loaded machine: no figure to quote).

For each backend (cpu, vulkan: lavapipe here): roscore on the loopback address, one
vkterrain_node a --variant (its extra private parameters) with _latency_csv, and `rosbag play
-l` of the ten kitti_raw_10 scans (a bag from `vkterrain convert`, 10 Hz) all run for the whole
measurement. Side by side under that same background, in alternating blocks: one node
classifies for --block seconds while the others are stopped (SIGSTOP: rosbag play keeps
serialising and sending at 10 Hz); then it is stopped too while `vkterrain bench scans` runs once
a bench variant (the same ten scans and backend, --repeat, --point-labels: the node labels points
too; a variant's own bench arguments, and those of --bench-variant), then the next node resumes
(SIGCONT); until each node has run --seconds in all. A node's rows of its running blocks (those
that started in the first --settle seconds after a resume left out: clouds that waited in the
socket while it was stopped, classified back to back) are summarised: from roscpp's receipt
(arrival) and from the callback's start, each to the grid's publication, and the parts inside the
callback (tf lookup, PointCloud2 reader, fusion, classify, outputs, publish) and inside classify
(sensor frame, features, energies, sweeps, point labels) next to the bench's; p50 / p99 / max.
The overhead: the callback's p50 against the median of the bench blocks' per-scan medians, all
measured in this one run.
  /usr/bin/python3 perf/ros_latency.py [--seconds 60] [--block 10] [--backends cpu,vulkan]
      [--variant 'NAME|NODE PARAMS|BENCH ARGS[|ENV=VALUE ...]']... [--bench-variant 'NAME|BENCH ARGS']...
      [--node PATH] [--rate 1] [--queue 20] [--temporal] [--out FILE.json]
e.g. --variant 'warm||' --variant 'cold|_warm_threads:=false|' --variant 't1|_cpu_threads:=1|
--cpu-threads 1' --bench-variant 'paced|--interval-ms 85' (a variant's bench arguments and
environment name the bench it is compared with; the first variant is also compared with the
plain bench; ENV, e.g. LP_NUM_THREADS=1, is set for that node and its bench).
With --temporal: sequence 00's frames 0-9 (the same scans) with their poses as /tf, the node
with _temporal:=true (a pose a cloud from tf2), and `bench scans SEQ --temporal`.
"""
import argparse
import csv
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.environ.get("VKT_BIN_DIR", os.path.join(ROOT, "build", "bin"))
SCANS = os.path.join(ROOT, "..", "shared", "data", "real", "kitti_raw_10")
# --temporal: the same scans with their poses (sequence 00, frames 0-9), written as /tf.
DRIVE = os.path.join(ROOT, "..", "shared", "data", "real", "semantickitti", "sequences", "00")
TOPIC = "/velodyne_points"


def pct(v, q):
    v = sorted(v)
    return v[min(len(v) - 1, max(0, int(-(-q * len(v) // 1)) - 1))]  # nearest rank


def stats(v):
    return {"p50": pct(v, 0.50), "p99": pct(v, 0.99), "max": max(v), "n": len(v)}


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def stop(p):
    if p.poll() is None:
        p.send_signal(signal.SIGINT)
        try:
            p.wait(timeout=20)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def wait_for_topic(env, topic, node, timeout=120):
    end = time.time() + timeout
    while time.time() < end:
        if node.poll() is not None:
            raise RuntimeError("vkterrain_node exited")
        out = subprocess.run(["rostopic", "list"], env=env, capture_output=True, text=True)
        if topic in out.stdout.split():
            return
        time.sleep(0.5)
    raise RuntimeError(f"{topic} never appeared")


def csv_lines(path):
    try:
        with open(path) as f:
            return sum(1 for _ in f) - 1  # the header
    except FileNotFoundError:
        return 0


def bench(backend, repeat, temporal, extra, env):
    scans = [DRIVE, "--temporal"] if temporal else sorted(
        os.path.join(SCANS, f) for f in os.listdir(SCANS) if f.endswith(".bin"))
    out = subprocess.run([os.path.join(BIN, "vkterrain"), "bench", "scans", *scans, "--repeat",
                          str(repeat), "--backend", backend, "--point-labels", "--json", *extra],
                         capture_output=True, text=True, check=True, env=dict(os.environ, **env))
    return json.loads(out.stdout)


def parse_variants(a):
    """[(name, node params, bench args)], {bench name: bench args}: the plain bench first."""
    variants = []
    for spec in a.variant or ["default||"]:
        parts = spec.split("|")
        if len(parts) not in (3, 4) or not parts[0]:
            sys.exit(f"ros_latency: --variant {spec!r}: must be NAME|NODE PARAMS|BENCH ARGS"
                     "[|ENV=VALUE ...]")
        env = dict(e.split("=", 1) for e in (parts[3].split() if len(parts) == 4 else []))
        variants.append((parts[0], parts[1].split(), parts[2].split(), env))
    benches = {"plain": ([], {})}
    for name, _, args, env in variants:
        if args or env:
            benches.setdefault(name, (args, env))
    for spec in a.bench_variant or []:
        parts = spec.split("|")
        if len(parts) != 2 or not parts[0] or parts[0] in benches:
            sys.exit(f"ros_latency: --bench-variant {spec!r}: must be NAME|BENCH ARGS, a new name")
        benches[parts[0]] = (parts[1].split(), {})
    names = [v[0] for v in variants]
    if len(set(names)) != len(names):
        sys.exit("ros_latency: two --variant with one name")
    return variants, benches


def bench_of(variant, benches):
    """The bench a node variant is compared with: the one with its bench arguments."""
    name, _, args, env = variant
    return name if args or env else "plain"


def run_side_by_side(node_bin, backend, bag, a, tmp, variants, benches):
    """Per node variant its rows of its running blocks; per bench variant its results."""
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
               ROS_HOME=os.path.join(tmp, "ros_home"))
    core = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    nodes, play = {}, None
    windows = {v[0]: [] for v in variants}
    results = {b: [] for b in benches}
    loads = [os.getloadavg()[0]]
    csv_of = lambda name: os.path.join(tmp, f"latency-{backend}-{name}.csv")
    try:
        time.sleep(3)
        for name, params, _, node_env in variants:
            node = subprocess.Popen([node_bin, f"cloud:={TOPIC}", f"__name:=vkterrain_{name}",
                                     f"_backend:={backend}", f"_queue_size:={a.queue}",
                                     f"_latency_csv:={csv_of(name)}",
                                     f"_temporal:={'true' if a.temporal else 'false'}", *params],
                                    env=dict(env, **node_env), stderr=subprocess.STDOUT,
                                    stdout=open(os.path.join(tmp, f"node-{backend}-{name}.log"),
                                                "w"))
            nodes[name] = node
            wait_for_topic(env, f"/vkterrain_{name}/grid", node)
        play = subprocess.Popen(["rosbag", "play", "-q", "-l", "-r", str(a.rate), bag], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(3)  # the first loop: auto settles, the classifiers warm
        for node in nodes.values():
            node.send_signal(signal.SIGSTOP)
        ran = 0.0
        while ran < a.seconds:
            block = min(a.block, a.seconds - ran)
            for name, *_ in variants:
                node = nodes[name]
                node.send_signal(signal.SIGCONT)
                time.sleep(a.settle)  # the clouds that waited while it was stopped
                first = csv_lines(csv_of(name))
                time.sleep(block)
                windows[name].append((first, csv_lines(csv_of(name))))
                node.send_signal(signal.SIGSTOP)
                time.sleep(0.5)  # its last callback is done or frozen
                for b, (args, benv) in benches.items():
                    results[b].append(bench(backend, a.repeat, a.temporal, args, benv))
                loads.append(os.getloadavg()[0])
            ran += block
        stop(play)
        time.sleep(2)
    finally:
        for node in nodes.values():
            node.send_signal(signal.SIGCONT)
        for p in (play, *nodes.values(), core):
            if p is not None:
                stop(p)
    rows = {}
    for name in nodes:
        all_rows = list(csv.DictReader(open(csv_of(name))))
        rows[name] = ([r for lo, hi in windows[name] for r in all_rows[lo:hi]], len(all_rows))
    return rows, results, loads


def median(v):
    v = sorted(v)
    n = len(v)
    return (v[n // 2] + v[(n - 1) // 2]) / 2


NODE_PARTS = ["tf_ms", "convert_ms", "fuse_ms", "classify_ms", "output_ms", "publish_ms"]
# The classify call's parts: the node's CSV column and bench scans --json's key.
CLASSIFY_PARTS = [("frame_ms", "sensor_frame_ms"), ("features_ms", "cell_features_ms"),
                  ("energy_ms", "feature_energy_ms"), ("sweeps_ms", "gibbs_sweeps_ms"),
                  ("point_labels_ms", "point_labels_ms")]
TARGET_MS = 2.0


def summarise_node(rows, received):
    col = lambda name: [float(r[name]) for r in rows if r.get(name) not in (None, "")]
    callback, classify = col("callback_ms"), col("classify_ms")
    own = [c - k for c, k in zip(callback, classify)]
    return {"clouds": len(rows), "received": received, "arrival": stats(col("arrival_ms")),
            "callback": stats(callback), "classify": stats(classify), "own": stats(own),
            "parts_p50": {p: pct(col(p), 0.5) for p in NODE_PARTS if col(p)},
            "classify_parts_p50": {p: pct(col(p), 0.5) for p, _ in CLASSIFY_PARTS if col(p)}}


def summarise_bench(blocks):
    per = lambda key: median([b[key]["median"] for b in blocks if key in b])
    return {"blocks": [b["per_scan_ms"] for b in blocks], "p50": per("per_scan_ms"),
            "classify_parts_p50": {p: per(k) for p, k in CLASSIFY_PARTS
                                   if any(k in b for b in blocks)}}


def print_summary(backend, res, variants):
    print(f"\n== {backend}: milliseconds; node p50 over its clouds, bench median of its blocks' "
          "medians", flush=True)
    for name, node in res["nodes"].items():
        b = res["benches"][node["bench"]]
        parts = " ".join(f"{p[:-3]} {node['classify_parts_p50'].get(p, 0):.2f}/"
                         f"{b['classify_parts_p50'].get(p, 0):.2f}" for p, _ in CLASSIFY_PARTS)
        print(f"  node {name:10s} ({node['clouds']} clouds): callback p50 "
              f"{node['callback']['p50']:.2f}, classify p50 {node['classify']['p50']:.2f}, own "
              f"p50 {node['own']['p50']:.2f}; vs bench {node['bench']} {b['p50']:.2f}: callback "
              f"{node['overhead_p50']:+.2f}, classify {node['classify_over_bench_p50']:+.2f}; "
              f"parts node/bench: {parts}", flush=True)
    for name, b in res["benches"].items():
        blocks = ", ".join(f"{x['median']:.2f}" for x in b["blocks"])
        print(f"  bench {name:10s}: median {b['p50']:.2f} (blocks {blocks})", flush=True)
    t = res["target"]
    verdict = "MET" if t["met"] else "NOT MET"
    if t["bench_spread"] > TARGET_MS:  # the bench alone moves by more than the target
        verdict += (f" as measured, but the plain bench's blocks spread {t['bench_spread']:.2f} ms"
                    " (over the target): not a figure to quote; rerun quiet")
    print(f"  TARGET (issue 31 item 4, {backend}): node '{t['node']}' callback p50 "
          f"{t['callback_p50']:.2f} - plain back-to-back bench scans median {t['bench_p50']:.2f} "
          f"= {t['overhead_p50']:+.2f} ms (at most +{TARGET_MS:.0f}): {verdict}", flush=True)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=60,
                    help="each node variant's running time in all")
    ap.add_argument("--block", type=float, default=10, help="seconds a node block runs")
    ap.add_argument("--settle", type=float, default=1.5,
                    help="seconds after a resume whose clouds are left out (the backlog)")
    ap.add_argument("--backends", default="cpu,vulkan")
    ap.add_argument("--repeat", type=int, default=3, help="bench scans --repeat a block")
    ap.add_argument("--variant", action="append",
                    help="NAME|NODE PARAMS|BENCH ARGS: a node with these private parameters, "
                         "compared with bench scans with these arguments (repeatable; default "
                         "one node as users run it)")
    ap.add_argument("--bench-variant", action="append",
                    help="NAME|BENCH ARGS: another bench scans run each block (e.g. paced)")
    ap.add_argument("--node", default=os.path.join(BIN, "vkterrain_node"))
    ap.add_argument("--rate", type=float, default=1.0, help="rosbag play -r (1: the bag's 10 Hz)")
    ap.add_argument("--queue", type=int, default=20, help="the node's _queue_size")
    ap.add_argument("--temporal", action="store_true",
                    help="the node with _temporal:=true on sequence 00 with its /tf; bench scans "
                         "SEQ --temporal")
    ap.add_argument("--out", default="")
    a = ap.parse_args()
    variants, benches = parse_variants(a)
    for tool in ("roscore", "rosbag", "rostopic"):
        if not shutil.which(tool):
            sys.exit(f"ros_latency: {tool} not found (bash tools/setup.sh --ros)")
    if not os.path.isdir(SCANS):
        sys.exit(f"ros_latency: {SCANS} not found")
    tmp = tempfile.mkdtemp(prefix="vkt-ros-latency-")
    bag = os.path.join(tmp, "scans.bag")
    subprocess.run([os.path.join(BIN, "vkterrain"), "convert", DRIVE if a.temporal else SCANS,
                    bag, "--topic", TOPIC], check=True, stdout=subprocess.DEVNULL)
    results = {"node": a.node, "temporal": a.temporal, "load_before": os.getloadavg(),
               "started_utc": time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime()),
               "variants": [list(v) for v in variants], "benches": benches}
    for backend in a.backends.split(","):
        rows, bench_blocks, loads = run_side_by_side(a.node, backend, bag, a, tmp, variants,
                                                     benches)
        res = {"nodes": {}, "benches": {b: summarise_bench(v) for b, v in bench_blocks.items()},
               "load_1min": {"min": min(loads), "max": max(loads)}}
        for v in variants:
            node = summarise_node(*rows[v[0]])
            node["bench"] = bench_of(v, benches)
            b = res["benches"][node["bench"]]["p50"]
            node["overhead_p50"] = node["callback"]["p50"] - b
            node["classify_over_bench_p50"] = node["classify"]["p50"] - b
            res["nodes"][v[0]] = node
        first = res["nodes"][variants[0][0]]
        plain = res["benches"]["plain"]["p50"]
        blocks = [b["median"] for b in res["benches"]["plain"]["blocks"]]
        res["target"] = {"node": variants[0][0], "callback_p50": first["callback"]["p50"],
                         "bench_p50": plain, "overhead_p50": first["callback"]["p50"] - plain,
                         "met": first["callback"]["p50"] - plain <= TARGET_MS,
                         "bench_spread": max(blocks) - min(blocks)}
        results[backend] = res
        print_summary(backend, res, variants)
    results["load_after"] = os.getloadavg()
    results["finished_utc"] = time.strftime("%Y-%m-%d %H:%M:%S", time.gmtime())
    results["rate_factor"], results["queue"], results["block_s"] = a.rate, a.queue, a.block
    text = json.dumps(results, indent=1)
    if a.out:
        open(a.out, "w").write(text + "\n")
    else:
        print(text)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
