#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""vkterrain_node in a real ROS 1 graph (issue 31 item 3), run by ctest as ros.graph.

Starts roscore on the loopback address (a free port, its own ROS_HOME), makes a bag of ten
scans with `vkterrain convert` (../shared/data/real/kitti_raw_10, or ten simulated scans where
that folder is absent), classifies the bag with the CLI (`vkterrain classify BAG --topic`),
runs vkterrain_node, sends it malformed clouds (each kind twice), plays the bag at its 10 Hz
with `rosbag play`, and checks:
  - every grid equals the CLI's labels.npy for that scan byte for byte as occupancy values
    (road 0, rough 50, obstacle 100, unknown -1; the test's own orientation transform), the
    labelled cloud's labels equal the CLI's point_labels.npy, and the three layer images
    (_layers:=true) equal the CLI's --layers .npy files byte for byte;
  - stamps and frames are the clouds'; no cloud dropped (ten grids, one per cloud);
  - each malformed kind was logged once, and the node kept running;
  - a bad parameter (_backend:=gpu) or an unknown one (_backnd:=cpu) stops a node at start
    with one line naming it;
  - the bag's labels equal those of the sequence folder itself (bag input == file input).
Every process it starts is stopped at the end. Exit 77 (ctest: skipped) with one line where
ROS 1 or the node is not installed.
"""
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

SKIP = 77


def skip(why):
    print(f"SKIPPED: {why}")
    sys.exit(SKIP)


BIN = os.environ.get("VKT_BIN_DIR", "build/bin")
SOURCE = os.environ.get("VKT_SOURCE_DIR", ".")
REAL = os.path.join(SOURCE, "..", "shared", "data", "real", "kitti_raw_10")
TOPIC = "/velodyne_points"
FRAME = "velodyne"
START_S = 1000000000.0  # convert's default first stamp
RATE = 10.0

for tool in ("roscore", "rosbag"):
    if not shutil.which(tool):
        skip(f"ROS 1 is not installed ({tool} not found: bash tools/setup.sh --ros)")
try:
    import numpy as np
    import rospy
    from nav_msgs.msg import OccupancyGrid
    from sensor_msgs.msg import Image, PointCloud2, PointField
except ImportError as e:
    skip(f"ROS 1's Python modules are not installed ({e}: bash tools/setup.sh --ros)")
NODE = os.path.join(BIN, "vkterrain_node")
CLI = os.path.join(BIN, "vkterrain")
if not os.path.exists(NODE):
    skip(f"{NODE} was not built (no ROS 1 at configure time: bash tools/setup.sh --ros)")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run(cmd, **kw):
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True, **kw)


def occupancy_of(labels):
    """labels.npy (row 0 ahead, col 0 left) as OccupancyGrid data (x along a row, from the
    lower-left corner): cell (i along x, j along y) is label (n-1-i, n-1-j)."""
    value = np.array([0, 50, 100, -1], dtype=np.int8)
    return value[labels[::-1, ::-1].T].reshape(-1)


def make_scans(tmp):
    if os.path.isdir(REAL):
        print(f"scans: {REAL}")
        return REAL
    print("scans: ../shared/data/real/kitti_raw_10 absent: ten simulated scans")
    folder = os.path.join(tmp, "sim")
    os.makedirs(folder)
    for k in range(10):
        out = os.path.join(tmp, f"sim{k}")
        run([CLI, "simulate", "scan", "--seed", str(k + 1), "--out", out], stdout=subprocess.DEVNULL)
        shutil.copy(os.path.join(out, "scan.bin"), os.path.join(folder, f"{k:06d}.bin"))
    return folder


def malformed_clouds():
    """The three faults of the issue, each as a driver might send it."""
    f = lambda name, off: PointField(name=name, offset=off, datatype=PointField.FLOAT32, count=1)
    data = bytes(16 * 4)
    no_z = PointCloud2(height=1, width=4, fields=[f("x", 0), f("y", 4), f("intensity", 12)],
                       point_step=16, row_step=64, data=data)
    small_step = PointCloud2(height=1, width=4, fields=[f("x", 0), f("y", 4), f("z", 8),
                                                         f("intensity", 12)],
                             point_step=12, row_step=48, data=bytes(48))
    wrong_size = PointCloud2(height=2, width=4, fields=[f("x", 0), f("y", 4), f("z", 8)],
                             point_step=16, row_step=64, data=data)
    return {"missing field": no_z, "point step too small": small_step, "size mismatch": wrong_size}


def stop(p, name):
    if p.poll() is None:
        p.send_signal(signal.SIGINT)
        try:
            p.wait(timeout=15)
        except subprocess.TimeoutExpired:
            print(f"{name} ignored SIGINT: killed")
            p.kill()
            p.wait()


def main():
    tmp = tempfile.mkdtemp(prefix="vkt-ros-graph-")
    procs = []
    failures = []
    try:
        scans = make_scans(tmp)
        bag = os.path.join(tmp, "scans.bag")
        run([CLI, "convert", scans, bag, "--topic", TOPIC, "--frame", FRAME, "--rate", str(RATE)])
        cli_bag, cli_dir = os.path.join(tmp, "cli-bag"), os.path.join(tmp, "cli-dir")
        run([CLI, "classify", bag, "--topic", TOPIC, "--out", cli_bag, "--backend", "cpu",
             "--point-labels", "--layers"], stdout=subprocess.DEVNULL)
        run([CLI, "classify", scans, "--out", cli_dir, "--backend", "cpu"],
            stdout=subprocess.DEVNULL)
        stems = sorted(os.listdir(cli_bag))
        files = sorted(os.path.splitext(f)[0] for f in os.listdir(scans) if f.endswith(".bin"))
        want = [np.load(os.path.join(cli_bag, s, "labels.npy")) for s in stems]
        for s, f, w in zip(stems, files, want):
            if not np.array_equal(w, np.load(os.path.join(cli_dir, f, "labels.npy"))):
                failures.append(f"bag message {s}: labels differ from {f}'s")
        print(f"bag input: {len(stems)} clouds, labels equal to the folder's: "
              f"{not failures}", flush=True)

        port = free_port()
        env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
                   ROS_HOME=os.path.join(tmp, "ros_home"), ROSCONSOLE_STDOUT_LINE_BUFFERED="1")
        os.environ.update(env)
        core_log = open(os.path.join(tmp, "roscore.log"), "w")
        procs.append(("roscore", subprocess.Popen(["roscore", "-p", str(port)], env=env,
                                                  stdout=core_log, stderr=subprocess.STDOUT)))
        rospy.init_node("vkt_graph_test", anonymous=True, disable_signals=True)  # waits for it
        grids, points = [], []
        rospy.Subscriber("/vkterrain/grid", OccupancyGrid, grids.append, queue_size=100)
        rospy.Subscriber("/vkterrain/points", PointCloud2, points.append, queue_size=100)
        layers = {name: [] for name in ("ground_height", "max_height", "point_count")}
        for name, got in layers.items():
            rospy.Subscriber(f"/vkterrain/{name}", Image, got.append, queue_size=100)
        node_log_path = os.path.join(tmp, "node.log")
        node_log = open(node_log_path, "w")
        node = subprocess.Popen([NODE, f"cloud:={TOPIC}", "__name:=vkterrain", "_backend:=cpu",
                                 "_queue_size:=20", "_layers:=true"], env=env, stdout=node_log,
                                stderr=subprocess.STDOUT)
        procs.append(("vkterrain_node", node))
        pub = rospy.Publisher(TOPIC, PointCloud2, queue_size=10)
        deadline = time.time() + 120
        while pub.get_num_connections() == 0 or len(rospy.get_published_topics()) == 0 or \
                "/vkterrain/grid" not in [t for t, _ in rospy.get_published_topics()]:
            if node.poll() is not None or time.time() > deadline:
                raise RuntimeError("vkterrain_node did not come up: " + open(node_log_path).read())
            time.sleep(0.2)
        time.sleep(1.0)  # the grid subscription's connection
        for kind, cloud in malformed_clouds().items():
            for _ in range(2):
                cloud.header.stamp = rospy.Time.now()
                cloud.header.frame_id = FRAME
                pub.publish(cloud)
                time.sleep(0.1)
        t0 = time.time()
        run(["rosbag", "play", "-q", bag], env=env)
        play_s = time.time() - t0
        deadline = time.time() + 120
        while len(grids) < len(want) and time.time() < deadline and node.poll() is None:
            time.sleep(0.1)
        time.sleep(1.0)  # anything more would be a duplicate
        if node.poll() is not None:
            failures.append(f"vkterrain_node exited ({node.returncode})")
        print(f"played {len(want)} clouds in {play_s:.2f} s; {len(grids)} grids, "
              f"{len(points)} labelled clouds back", flush=True)
        if len(grids) != len(want):
            failures.append(f"{len(grids)} grids for {len(want)} clouds (dropped or extra)")
        for k, g in enumerate(grids[: len(want)]):
            stamp = START_S + k / RATE
            if abs(g.header.stamp.to_sec() - stamp) > 1e-6:
                failures.append(f"grid {k}: stamp {g.header.stamp.to_sec()} != {stamp}")
            if g.header.frame_id != FRAME:
                failures.append(f"grid {k}: frame {g.header.frame_id!r}")
            w = want[k]
            if (g.info.width, g.info.height) != (w.shape[1], w.shape[0]):
                failures.append(f"grid {k}: {g.info.width} x {g.info.height}")
                continue
            got = np.frombuffer(bytes(np.array(g.data, dtype=np.int8).tobytes()), dtype=np.int8)
            if not np.array_equal(got, occupancy_of(w)):
                failures.append(f"grid {k}: {int((got != occupancy_of(w)).sum())} cells differ "
                                f"from the CLI's {stems[k]}/labels.npy")
        for k, pc in enumerate(points[: len(want)]):
            labels = np.frombuffer(pc.data, dtype=np.uint8).reshape(-1, pc.point_step)[:, 16]
            cli = np.load(os.path.join(cli_bag, stems[k], "point_labels.npy"))
            if not np.array_equal(labels, cli):
                failures.append(f"labelled cloud {k}: labels differ from point_labels.npy")
            if pc.header.frame_id != FRAME or pc.header.stamp != grids[k].header.stamp:
                failures.append(f"labelled cloud {k}: header differs from its grid's")
        # A bad parameter stops a second node at start, in one line naming it.
        bad = subprocess.run([NODE, "__name:=vkterrain_bad", "_backend:=gpu"], env=env,
                             capture_output=True, text=True, timeout=60)
        if bad.returncode != 1 or "backend: must be one of auto, vulkan, cpu" not in bad.stderr:
            failures.append(f"_backend:=gpu: exit {bad.returncode}, {bad.stderr.strip()!r}")
        bad = subprocess.run([NODE, "__name:=vkterrain_typo", "_backnd:=cpu"], env=env,
                             capture_output=True, text=True, timeout=60)
        if bad.returncode != 1 or "~backnd: no such parameter" not in bad.stderr:
            failures.append(f"_backnd:=cpu: exit {bad.returncode}, {bad.stderr.strip()!r}")
        for name, got in layers.items():
            if len(got) != len(want):
                failures.append(f"{len(got)} {name} layers for {len(want)} clouds")
            for k, img in enumerate(got[: len(want)]):
                cli = np.load(os.path.join(cli_bag, stems[k], f"{name}.npy"))
                if img.header.stamp != grids[k].header.stamp or bytes(img.data) != cli.tobytes():
                    failures.append(f"{name} layer {k}: differs from the CLI's {name}.npy")
        stop(node, "vkterrain_node")
        node_log.close()
        log = open(node_log_path).read()
        for kind in malformed_clouds():
            n = log.count(f"skipped a malformed cloud (seq")
            c = log.count(f", {kind}): ")
            if c != 1:
                failures.append(f"malformed kind {kind!r} logged {c} times (want 1; {n} in all)")
        print("node log:\n" + log, flush=True)
    finally:
        for name, p in reversed(procs):
            stop(p, name)
        try:
            rospy.signal_shutdown("test over")
        except Exception:
            pass
        left = [name for name, p in procs if p.poll() is None]
        if left:
            failures.append(f"still running: {left}")
        shutil.rmtree(tmp, ignore_errors=True)
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures))
        return 1
    print("ros.graph: passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
