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
    labelled cloud's labels equal the CLI's point_labels.npy, and the four layer images
    (_layers:=true: ground_height, max_height, point_count and the posterior of 32 sweeps, as
    classify --layers) equal the CLI's --layers .npy files byte for byte;
  - stamps and frames are the clouds'; no cloud dropped (ten grids, one per cloud);
  - each malformed kind was logged once, and the node kept running;
  - a bad parameter (_backend:=gpu) or an unknown one (_backnd:=cpu) stops a node at start
    with one line naming it;
  - the bag's labels equal those of the sequence folder itself (bag input == file input);
  - temporal (_temporal:=true): a bag of a drive with its poses as /tf (`convert` of
    ../shared's semantickitti sequence 00, frames 0-9, or `simulate scans` where it is absent)
    played to a second node, whose every grid equals `vkterrain classify BAG --temporal`'s
    labels byte for byte (poses through tf2 on both sides); `classify BAG --temporal` against
    `classify SEQ --temporal` (the folder's own 3 x 4 poses) is reported cell for cell, equal
    where the folder's rotations are orthonormal to 1e-9, else within 0.1 % of the cells (a
    quaternion cannot carry a rotation that is not one: KITTI's poses.txt holds 6 digits); a
    cloud in a frame without a transform is classified alone, logged once, and published.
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
DRIVE = os.path.join(SOURCE, "..", "shared", "data", "real", "semantickitti", "sequences", "00")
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


def make_drive(tmp):
    if os.path.isdir(DRIVE):
        print(f"drive: {DRIVE}")
        return DRIVE
    print("drive: ../shared's semantickitti sequence 00 absent: a simulated drive of ten scans")
    out = os.path.join(tmp, "drive")
    run([CLI, "simulate", "scans", "--frames", "10", "--out", out], stdout=subprocess.DEVNULL)
    return out


def rotations_orthonormal(seq):
    poses = np.loadtxt(os.path.join(seq, "poses.txt")).reshape(-1, 3, 4)
    return max(np.abs(p[:, :3].T @ p[:, :3] - np.eye(3)).max() for p in poses) < 1e-9


def grid_cells(g):
    return np.frombuffer(bytes(np.array(g.data, dtype=np.int8).tobytes()), dtype=np.int8)


def temporal_phase(tmp, env, failures):
    """A second node with _temporal:=true against classify BAG --temporal (module docstring)."""
    import rosbag
    seq = make_drive(tmp)
    bag = os.path.join(tmp, "drive.bag")
    run([CLI, "convert", seq, bag, "--topic", TOPIC, "--frame", FRAME, "--rate", str(RATE)])
    cli_bag, cli_seq = os.path.join(tmp, "cli-tbag"), os.path.join(tmp, "cli-tseq")
    run([CLI, "classify", bag, "--topic", TOPIC, "--temporal", "--out", cli_bag, "--backend",
         "cpu"], stdout=subprocess.DEVNULL)
    run([CLI, "classify", seq, "--temporal", "--out", cli_seq, "--backend", "cpu"],
        stdout=subprocess.DEVNULL)
    stems = sorted(os.listdir(cli_bag))
    want = [np.load(os.path.join(cli_bag, s, "labels.npy")) for s in stems]
    differ = sum(int((w != np.load(os.path.join(cli_seq, s, "labels.npy"))).sum())
                 for s, w in zip(stems, want))
    cells = sum(w.size for w in want)
    exact = rotations_orthonormal(seq)
    print(f"temporal: classify BAG --temporal against classify SEQ --temporal: {differ} of "
          f"{cells} cells differ (rotations orthonormal to 1e-9: {exact})", flush=True)
    if (exact and differ) or differ > cells // 1000:
        failures.append(f"temporal: {differ} of {cells} cells differ between the bag's /tf poses "
                        "and the folder's")
    grids = []
    rospy.Subscriber("/vkterrain_t/grid", OccupancyGrid, grids.append, queue_size=100)
    log_path = os.path.join(tmp, "node-temporal.log")
    log = open(log_path, "w")
    node = subprocess.Popen([NODE, f"cloud:={TOPIC}", "__name:=vkterrain_t", "_backend:=cpu",
                             "_queue_size:=20", "_temporal:=true", "_point_labels:=false"],
                            env=env, stdout=log, stderr=subprocess.STDOUT)
    try:
        deadline = time.time() + 120
        while "/vkterrain_t/grid" not in [t for t, _ in rospy.get_published_topics()]:
            if node.poll() is not None or time.time() > deadline:
                raise RuntimeError("the temporal node did not come up: " + open(log_path).read())
            time.sleep(0.2)
        time.sleep(1.0)
        # A cloud in a frame no transform reaches: classified alone, logged once, published.
        first = next(m for _, m, _ in rosbag.Bag(bag).read_messages(topics=[TOPIC]))
        first.header.frame_id = "nowhere"
        pub = rospy.Publisher(TOPIC, PointCloud2, queue_size=10)
        while pub.get_num_connections() == 0 and time.time() < deadline:
            time.sleep(0.1)
        pub.publish(first)
        while not grids and time.time() < deadline and node.poll() is None:
            time.sleep(0.1)
        # -d 1: a second after advertising, so that the node's tf listener is connected before
        # the first /tf (a lost pose would leave frame 0 out of the store).
        run(["rosbag", "play", "-q", "-d", "1", bag], env=env)
        while len(grids) < len(want) + 1 and time.time() < deadline and node.poll() is None:
            time.sleep(0.1)
        time.sleep(1.0)
        if node.poll() is not None:
            failures.append(f"temporal node exited ({node.returncode})")
    finally:
        stop(node, "vkterrain_node (temporal)")
        log.close()
    text = open(log_path).read()
    alone = [g for g in grids if g.header.frame_id == "nowhere"]
    fused = [g for g in grids if g.header.frame_id == FRAME]
    print(f"temporal: {len(fused)} grids of the drive, {len(alone)} without a pose", flush=True)
    if len(alone) != 1 or text.count("vkterrain_node: no pose odom -> nowhere") != 1:
        failures.append(f"temporal: the cloud without a pose: {len(alone)} grids, log:\n{text}")
    if "no pose odom -> " + FRAME in text:
        failures.append("temporal: a cloud of the drive went without its pose")
    if len(fused) != len(want):
        failures.append(f"temporal: {len(fused)} grids for {len(want)} clouds")
    for k, g in enumerate(fused[: len(want)]):
        if abs(g.header.stamp.to_sec() - (START_S + k / RATE)) > 1e-6:
            failures.append(f"temporal grid {k}: stamp {g.header.stamp.to_sec()}")
        got = grid_cells(g)
        if got.size != want[k].size or not np.array_equal(got, occupancy_of(want[k])):
            failures.append(f"temporal grid {k}: differs from classify BAG --temporal's "
                            f"{stems[k]}/labels.npy")
    print("temporal node log:\n" + text, flush=True)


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
        layers = {name: [] for name in ("ground_height", "max_height", "point_count", "posterior")}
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
        temporal_phase(tmp, env, failures)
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
