#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""vkterrain_node's latency per cloud (issue 31 item 4), written to perf/results/ros.md.

For each backend (cpu, vulkan: lavapipe here): roscore on the loopback address, vkterrain_node
with _latency_csv, `rosbag play -l` of the ten kitti_raw_10 scans (as a bag from `vkterrain
convert`, 10 Hz) for --seconds, then the node's CSV summarised: from the cloud's receipt by
roscpp (arrival) and from the callback's start, each to the grid's publication, and the
classifier's own time (classify_ms) inside it; p50 / p99 / max. Then `vkterrain bench scans`
on the same ten scans and backend (one warmed classifier, --repeat, --point-labels: the node
labels points too) for the overhead.
  /usr/bin/python3 perf/ros_latency.py [--seconds 60] [--backends cpu,vulkan] [--rate 1]
      [--queue 20] [--out FILE.json]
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


def run_node(backend, bag, seconds, tmp, rate, queue):
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
               ROS_HOME=os.path.join(tmp, "ros_home"))
    core = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    csv_path = os.path.join(tmp, f"latency-{backend}.csv")
    node = play = None
    try:
        time.sleep(3)
        node = subprocess.Popen([os.path.join(BIN, "vkterrain_node"), f"cloud:={TOPIC}",
                                 "__name:=vkterrain", f"_backend:={backend}", f"_queue_size:={queue}",
                                 f"_latency_csv:={csv_path}"], env=env,
                                stdout=open(os.path.join(tmp, f"node-{backend}.log"), "w"),
                                stderr=subprocess.STDOUT)
        wait_for_topic(env, "/vkterrain/grid", node)
        play = subprocess.Popen(["rosbag", "play", "-q", "-l", "-r", str(rate), bag], env=env,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(seconds)
        stop(play)
        time.sleep(2)  # the last clouds through
    finally:
        for p in (play, node, core):
            if p is not None:
                stop(p)
    return list(csv.DictReader(open(csv_path)))


def bench(backend, repeat):
    scans = sorted(os.path.join(SCANS, f) for f in os.listdir(SCANS) if f.endswith(".bin"))
    out = subprocess.run([os.path.join(BIN, "vkterrain"), "bench", "scans", *scans, "--repeat",
                          str(repeat), "--backend", backend, "--point-labels", "--json"], capture_output=True,
                         text=True, check=True)
    return json.loads(out.stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=60)
    ap.add_argument("--backends", default="cpu,vulkan")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--rate", type=float, default=1.0, help="rosbag play -r (1: the bag's 10 Hz)")
    ap.add_argument("--queue", type=int, default=20, help="the node's _queue_size")
    ap.add_argument("--out", default="")
    a = ap.parse_args()
    for tool in ("roscore", "rosbag", "rostopic"):
        if not shutil.which(tool):
            sys.exit(f"ros_latency: {tool} not found (bash tools/setup.sh --ros)")
    if not os.path.isdir(SCANS):
        sys.exit(f"ros_latency: {SCANS} not found")
    tmp = tempfile.mkdtemp(prefix="vkt-ros-latency-")
    bag = os.path.join(tmp, "kitti_raw_10.bag")
    subprocess.run([os.path.join(BIN, "vkterrain"), "convert", SCANS, bag, "--topic", TOPIC],
                   check=True, stdout=subprocess.DEVNULL)
    load0 = os.getloadavg()
    lines = []
    results = {}
    for backend in a.backends.split(","):
        rows = run_node(backend, bag, a.seconds, tmp, a.rate, a.queue)
        received = len(rows)
        rows = rows[10:] if len(rows) > 20 else rows  # the first loop warms (auto settles)
        arrival = [float(r["arrival_ms"]) for r in rows]
        callback = [float(r["callback_ms"]) for r in rows]
        classify = [float(r["classify_ms"]) for r in rows]
        over = [c - k for c, k in zip(callback, classify)]
        b = bench(backend, a.repeat)
        results[backend] = {"arrival": stats(arrival), "callback": stats(callback),
                            "classify": stats(classify), "overhead": stats(over),
                            "bench": b.get("per_scan_ms", b), "classified": received,
                            "sent_about": int(a.seconds * 10 * a.rate)}
        print(json.dumps({backend: results[backend]}), flush=True)
    load1 = os.getloadavg()
    results["load"] = [load0, load1]
    results["rate_factor"], results["queue"] = a.rate, a.queue
    text = json.dumps(results, indent=1)
    if a.out:
        open(a.out, "w").write(text + "\n")
    print(text)
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
