# SPDX-License-Identifier: Apache-2.0
"""How long the Dask runner takes to stop on SIGINT / SIGTERM (issue 30 item 3: within 1 s).

  PYTHONPATH=build/python /usr/bin/python3 perf/batch_stop.py [REPS] [SCAN...]

Each rep starts `python3 -m vkterrain.batch IN --model sim --backend cpu --scheduler local:1`
over 30 links cycling SCAN... (default: the first three of ../shared/data/real/kitti_raw_10),
sends SIGINT (even reps) or SIGTERM (odd) once 2 scans are complete, and times signal -> exit.
Prints one line a rep and the median and max per signal.
"""
import glob
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def complete(out):
    return len(glob.glob(os.path.join(out, "*", "labels.npy")))


def main(reps, scans):
    tmp = tempfile.mkdtemp(prefix="vkt-batch-stop.")
    os.mkdir(os.path.join(tmp, "in"))
    for k in range(30):
        os.symlink(os.path.abspath(scans[k % len(scans)]), os.path.join(tmp, "in", f"s{k:02d}.bin"))
    env = dict(os.environ, VKTERRAIN_PROGRESS="0")
    env.setdefault("PYTHONPATH", os.path.join(ROOT, "build", "python"))
    took = {"SIGINT": [], "SIGTERM": []}
    for rep in range(reps):
        out = os.path.join(tmp, f"out{rep}")
        p = subprocess.Popen([sys.executable, "-m", "vkterrain.batch", os.path.join(tmp, "in"),
                              "--model", "sim", "--backend", "cpu", "--scheduler", "local:1",
                              "--out", out], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True, env=env)
        while complete(out) < 2 and p.poll() is None:
            time.sleep(0.01)
        sig = signal.SIGINT if rep % 2 == 0 else signal.SIGTERM
        p.send_signal(sig)
        t = time.monotonic()
        _, err = p.communicate(timeout=120)
        s = time.monotonic() - t
        took[sig.name].append(s)
        lines = err.strip().splitlines()
        print(f"{sig.name}: exit {p.returncode} after {s:.3f} s; stderr {len(lines)} line(s): "
              f"{lines[-1][:90] if lines else ''}", flush=True)
    for name, v in took.items():
        if v:
            print(f"{name}: median {statistics.median(v):.3f} s, max {max(v):.3f} s over {len(v)}")


if __name__ == "__main__":
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    files = sys.argv[2:] or sorted(glob.glob(os.path.join(ROOT, "..", "shared", "data", "real",
                                                          "kitti_raw_10", "*.bin")))[:3]
    if not files:
        sys.exit("batch_stop: no scans (give SCAN... or ../shared/data/real/kitti_raw_10)")
    main(n, files)
