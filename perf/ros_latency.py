#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""vkterrain_node's latency per cloud (issue 31 item 4), written to perf/results/ros.md.

For each backend (cpu, vulkan: lavapipe here): roscore on the loopback address, vkterrain_node
with _latency_csv and `rosbag play -l` of the ten kitti_raw_10 scans (a bag from `vkterrain
convert`, 10 Hz) all run for the whole measurement. Side by side under that same background,
in alternating blocks: the node classifies for --block seconds, then it is stopped (SIGSTOP:
rosbag play keeps serialising and sending at 10 Hz) while `vkterrain bench scans` runs on the
same ten scans and backend (--repeat, --point-labels: the node labels points too), then the node
resumes (SIGCONT); until the node has run --seconds in all. The node's rows of its running
blocks (the first two after each resume left out: clouds that waited in the socket while it was
stopped) are summarised: from roscpp's receipt (arrival) and from the callback's start, each to
the grid's publication, and the parts inside the callback (tf lookup, PointCloud2 reader,
fusion, classify, outputs, publish); p50 / p99 / max. The overhead: the callback's p50 against
the median of the bench blocks' per-scan medians, both measured in this one run.
  /usr/bin/python3 perf/ros_latency.py [--seconds 60] [--block 10] [--backends cpu,vulkan]
      [--node PATH] [--rate 1] [--queue 20] [--temporal] [--out FILE.json]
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


def bench(backend, repeat, temporal):
    scans = [DRIVE, "--temporal"] if temporal else sorted(
        os.path.join(SCANS, f) for f in os.listdir(SCANS) if f.endswith(".bin"))
    out = subprocess.run([os.path.join(BIN, "vkterrain"), "bench", "scans", *scans, "--repeat",
                          str(repeat), "--backend", backend, "--point-labels", "--json"],
                         capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def run_side_by_side(node_bin, backend, bag, a, tmp):
    """The node's rows of its running blocks, and the bench blocks' results."""
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
               ROS_HOME=os.path.join(tmp, "ros_home"))
    core = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    csv_path = os.path.join(tmp, f"latency-{backend}.csv")
    node = play = None
    windows, benches = [], []
    try:
        time.sleep(3)
        node = subprocess.Popen([node_bin, f"cloud:={TOPIC}", "__name:=vkterrain",
                                 f"_backend:={backend}", f"_queue_size:={a.queue}",
                                 f"_latency_csv:={csv_path}",
                                 f"_temporal:={'true' if a.temporal else 'false'}"], env=env,
                                stdout=open(os.path.join(tmp, f"node-{backend}.log"), "w"),
                                stderr=subprocess.STDOUT)
        wait_for_topic(env, "/vkterrain/grid", node)
        play = subprocess.Popen(["rosbag", "play", "-q", "-l", "-r", str(a.rate), bag], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(3)  # the first loop: auto settles, the classifier warms
        ran = 0.0
        while ran < a.seconds:
            first = csv_lines(csv_path)
            block = min(a.block, a.seconds - ran)
            time.sleep(block)
            ran += block
            windows.append((first + 2, csv_lines(csv_path)))
            node.send_signal(signal.SIGSTOP)
            time.sleep(0.5)  # the node's last callback is done or frozen
            try:
                benches.append(bench(backend, a.repeat, a.temporal))
            finally:
                node.send_signal(signal.SIGCONT)
        stop(play)
        time.sleep(2)
    finally:
        for p in (play, node, core):
            if p is not None:
                if p is node:
                    p.send_signal(signal.SIGCONT)
                stop(p)
    rows = list(csv.DictReader(open(csv_path)))
    kept = [r for lo, hi in windows for r in rows[lo:hi]]
    return kept, len(rows), benches


def median(v):
    v = sorted(v)
    n = len(v)
    return (v[n // 2] + v[(n - 1) // 2]) / 2


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=60, help="the node's running time in all")
    ap.add_argument("--block", type=float, default=10, help="seconds a node block runs")
    ap.add_argument("--backends", default="cpu,vulkan")
    ap.add_argument("--repeat", type=int, default=3, help="bench scans --repeat a block")
    ap.add_argument("--node", default=os.path.join(BIN, "vkterrain_node"))
    ap.add_argument("--rate", type=float, default=1.0, help="rosbag play -r (1: the bag's 10 Hz)")
    ap.add_argument("--queue", type=int, default=20, help="the node's _queue_size")
    ap.add_argument("--temporal", action="store_true",
                    help="the node with _temporal:=true on sequence 00 with its /tf; bench scans "
                         "SEQ --temporal")
    ap.add_argument("--out", default="")
    a = ap.parse_args()
    for tool in ("roscore", "rosbag", "rostopic"):
        if not shutil.which(tool):
            sys.exit(f"ros_latency: {tool} not found (bash tools/setup.sh --ros)")
    if not os.path.isdir(SCANS):
        sys.exit(f"ros_latency: {SCANS} not found")
    tmp = tempfile.mkdtemp(prefix="vkt-ros-latency-")
    bag = os.path.join(tmp, "scans.bag")
    subprocess.run([os.path.join(BIN, "vkterrain"), "convert", DRIVE if a.temporal else SCANS,
                    bag, "--topic", TOPIC], check=True, stdout=subprocess.DEVNULL)
    results = {"node": a.node, "temporal": a.temporal, "load_before": os.getloadavg()}
    parts = ["tf_ms", "convert_ms", "fuse_ms", "classify_ms", "output_ms", "publish_ms"]
    for backend in a.backends.split(","):
        rows, received, benches = run_side_by_side(a.node, backend, bag, a, tmp)
        col = lambda name: [float(r[name]) for r in rows if name in r]
        callback, classify = col("callback_ms"), col("classify_ms")
        own = [c - k for c, k in zip(callback, classify)]
        bench_p50 = median([b["per_scan_ms"]["median"] for b in benches])
        res = {"clouds": len(rows), "received": received, "arrival": stats(col("arrival_ms")),
               "callback": stats(callback), "own": stats(own),
               "parts_p50": {p: pct(col(p), 0.5) for p in parts if col(p)},
               "bench_blocks": [b["per_scan_ms"] for b in benches], "bench_p50": bench_p50,
               "overhead_p50": pct(callback, 0.5) - bench_p50,
               "classify_over_bench_p50": pct(classify, 0.5) - bench_p50}
        results[backend] = res
        print(json.dumps({backend: res}), flush=True)
    results["load_after"] = os.getloadavg()
    results["rate_factor"], results["queue"], results["block_s"] = a.rate, a.queue, a.block
    text = json.dumps(results, indent=1)
    if a.out:
        open(a.out, "w").write(text + "\n")
    print(text)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
