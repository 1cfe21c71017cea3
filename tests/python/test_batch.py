# SPDX-License-Identifier: Apache-2.0
"""Many scans: `vkterrain classify SCAN... --out DIR` (one classifier) equals one process per
scan, reports a bad file by name and skips it; `python3 -m vkterrain.batch` on a local Dask
cluster of 2 workers equals the CLI byte for byte, also with a worker killed mid-run."""
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import vkterrain
from conftest import SMALL_FLAGS, SMALL_KW, python_env, run_cli

OUTPUTS = ("labels.npy", "labels.png", "map.pgm", "map.yaml")


def stems(d):
    return sorted(e for e in os.listdir(d) if not e.startswith("."))


def assert_same_outputs(a, b, names):
    for stem in names:
        for f in OUTPUTS:
            assert (a / stem / f).read_bytes() == (b / stem / f).read_bytes(), (stem, f)
        assert not [e for e in os.listdir(b / stem) if e.startswith(".tmp-")], stem


@pytest.fixture(scope="module")
def one_by_one(scans, tmp_path_factory):
    """The CLI on each scan alone (one process each): DIR/<stem>/..."""
    root = tmp_path_factory.mktemp("one_by_one")
    for s in scans:
        run_cli("classify", s, *SMALL_FLAGS, "--backend", "cpu", "--out",
                root / os.path.splitext(os.path.basename(s))[0])
    return root


def test_cli_many_scans_equal_one_by_one(scans, one_by_one, tmp_path):
    r = run_cli("classify", os.path.dirname(scans[0]), *SMALL_FLAGS, "--backend", "cpu",
                "--out", tmp_path, "--json")
    import json
    j = json.loads(r.stdout)
    assert j["scans"] == 3 and j["classified"] == 3 and j["failed"] == []
    assert j["per_scan_ms"]["median"] > 0 and j["scans_per_s"] > 0
    assert stems(tmp_path) == ["s1", "s2", "s3"]
    assert_same_outputs(one_by_one, tmp_path, ["s1", "s2", "s3"])
    # Vulkan through one classifier == the CPU reference
    run_cli("classify", *scans, *SMALL_FLAGS, "--backend", "vulkan", "--out", tmp_path / "vk")
    assert_same_outputs(one_by_one, tmp_path / "vk", ["s1", "s2", "s3"])


def test_cli_many_scans_summary_line(scans, tmp_path):
    r = run_cli("classify", *scans, *SMALL_FLAGS, "--backend", "cpu", "--out", tmp_path)
    lines = r.stdout.strip().splitlines()
    assert len(lines) == 1 and "classified 3 of 3 scans" in lines[0] and "scans/s" in lines[0]
    assert r.stderr == ""


def test_cli_bad_scan_among_many_is_reported_and_skipped(scans, one_by_one, tmp_path):
    bad = tmp_path / "in"
    bad.mkdir()
    for s in scans:
        shutil.copy(s, bad)
    (bad / "s0_trunc.bin").write_bytes(b"\0" * 10)
    np.save(bad / "s9_nan.npy", np.array([[1, 2, np.nan]], np.float32))
    r = run_cli("classify", bad, *SMALL_FLAGS, "--backend", "cpu", "--out", tmp_path / "o",
                check=False)
    assert r.returncode == 1, r.stderr
    err = r.stderr.strip().splitlines()
    assert len(err) == 3, r.stderr
    assert err[0].startswith("vkterrain: error: ") and "s0_trunc.bin" in err[0]
    assert "s9_nan.npy" in err[1]
    assert err[2].startswith("vkterrain: error: 2 of 5 scans failed")
    assert stems(tmp_path / "o") == ["s1", "s2", "s3"]  # nothing for the bad ones
    assert_same_outputs(one_by_one, tmp_path / "o", ["s1", "s2", "s3"])


def test_cli_bad_command_lines(scans, tmp_path):
    for args in ([str(tmp_path / "missing.bin"), scans[0]], [scans[0], scans[0]]):
        r = run_cli("classify", *args, "--out", tmp_path / "o", check=False)
        assert r.returncode == 2, r.stderr
        assert len(r.stderr.strip().splitlines()) == 1 and "vkterrain: error: " in r.stderr


def run_batch(*args, check=True):
    r = subprocess.run([sys.executable, "-m", "vkterrain.batch", *map(str, args)],
                       capture_output=True, text=True, env=python_env(), timeout=600)
    if check:
        assert r.returncode == 0, r.stdout + r.stderr
    return r


def test_dask_batch_equals_the_cli(scans, one_by_one, tmp_path):
    r = run_batch(*scans, *SMALL_FLAGS, "--backend", "cpu", "--scheduler", "local:2",
                  "--out", tmp_path)
    assert "classified 3 of 3 scans on 2 workers" in r.stdout, r.stdout
    assert stems(tmp_path) == ["s1", "s2", "s3"]
    assert_same_outputs(one_by_one, tmp_path, ["s1", "s2", "s3"])


def test_dask_batch_writes_the_clis_point_labels(scans, tmp_path):
    r = run_batch(*scans[:2], *SMALL_FLAGS, "--backend", "cpu", "--scheduler", "local:2",
                  "--out", tmp_path / "dask", "--point-labels")
    assert "classified 2 of 2 scans" in r.stdout, r.stdout
    for s in scans[:2]:
        stem = os.path.splitext(os.path.basename(s))[0]
        run_cli("classify", s, *SMALL_FLAGS, "--backend", "cpu", "--out", tmp_path / stem,
                "--point-labels")
        want = np.load(tmp_path / stem / "point_labels.npy")
        got = np.load(tmp_path / "dask" / stem / "point_labels.npy")
        assert got.dtype == np.uint8 and np.array_equal(got, want), stem
        assert not [e for e in os.listdir(tmp_path / "dask" / stem) if e.startswith(".tmp-")]


def test_dask_reports_bad_scans(scans, tmp_path):
    (tmp_path / "trunc.bin").write_bytes(b"\0" * 10)
    r = run_batch(scans[0], tmp_path / "trunc.bin", *SMALL_FLAGS, "--backend", "cpu",
                  "--scheduler", "local:1", "--out", tmp_path / "o", check=False)
    assert r.returncode == 1
    assert "vkterrain: error: " in r.stderr and "trunc.bin" in r.stderr
    assert stems(tmp_path / "o") == ["s1"]


def test_dask_survives_a_worker_killed_mid_run(scans, one_by_one, tmp_path):
    """Twelve tasks (the three scans four times over) on two workers; once the first results
    are in, the worker processing a task is killed. Dask's nanny restarts it, the scheduler
    reruns its task elsewhere, and every output is complete, once, and equal to the CLI's."""
    from distributed import Client, LocalCluster, as_completed
    from vkterrain import batch
    jobs = [(s, f"{os.path.splitext(os.path.basename(s))[0]}_{k}") for k in range(4)
            for s in scans]
    options = dict(SMALL_KW, backend="cpu")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        futures = [client.submit(batch.classify_one, p, stem, str(tmp_path), options,
                                 pure=False) for p, stem in jobs]
        done = 0
        killed = None
        for f in as_completed(futures):
            assert "error" not in f.result()
            done += 1
            if killed is None and done >= 2:
                busy = [w for w, tasks in client.processing().items() if tasks]
                if busy:
                    pids = client.run(os.getpid, workers=[busy[0]])
                    killed = pids[busy[0]]
                    os.kill(killed, signal.SIGKILL)
        for _, stem in jobs:  # the runner's clean-up of what the killed worker left, as run()
            batch._remove_temporaries(str(tmp_path / stem))
        results = [f.result() for f in futures]
    assert killed is not None, "no worker was busy to kill"
    assert len({r["stem"] for r in results}) == len(jobs)
    assert stems(tmp_path) == sorted(stem for _, stem in jobs)
    for p, stem in jobs:
        base = os.path.splitext(os.path.basename(p))[0]
        for f in OUTPUTS:
            assert (tmp_path / stem / f).read_bytes() == (one_by_one / base / f).read_bytes()


def _complete(d):
    return sum(all((d / e / f).is_file() for f in OUTPUTS) for e in stems(d)) if d.is_dir() else 0


def _stop_batch(args, out, after, sig):
    """Starts the runner (SIGINT and SIGTERM at their defaults, whatever pytest inherited), sends
    `sig` once `after` more scans than now are complete; returns (exit code, s to stop, stderr)."""

    start = _complete(out)
    p = subprocess.Popen([sys.executable, "-m", "vkterrain.batch", *map(str, args)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=python_env(), preexec_fn=lambda: (
                             signal.signal(signal.SIGINT, signal.SIG_DFL),
                             signal.signal(signal.SIGTERM, signal.SIG_DFL)))
    deadline = time.monotonic() + 300
    while _complete(out) < start + after and p.poll() is None and time.monotonic() < deadline:
        time.sleep(0.02)
    assert p.poll() is None, "the run ended before the signal: " + p.stderr.read()
    p.send_signal(sig)
    t = time.monotonic()
    _, err = p.communicate(timeout=120)
    return p.returncode, time.monotonic() - t, err


def test_dask_interrupted_then_resumed_equals_the_cli(scans, tmp_path):
    """SIGINT, then SIGTERM on the resumed run, then --resume to the end: exit 130 and 143 with
    one line each saying what was done, no temporary left, and the outputs byte for byte those
    of one uninterrupted CLI run (issue 30 item 3)."""
    (tmp_path / "in").mkdir()
    for k in range(30):  # the three scans ten times over: long enough to stop midway
        os.symlink(scans[k % 3], tmp_path / "in" / f"s{k:02d}.bin")
    out = tmp_path / "out"
    args = [tmp_path / "in", "--model", "sim", "--backend", "cpu", "--scheduler", "local:1",
            "--out", out]
    code, stop_s, err = _stop_batch(args, out, 2, signal.SIGINT)
    assert code == 130, err
    print(f"SIGINT: stopped {stop_s:.2f} s after the signal, {_complete(out)} of 30 done")
    assert stop_s < 30, stop_s  # a hang guard; the figure measured is in perf/results/soak.md
    assert f"interrupted by SIGINT: {_complete(out)} of 30 scans classified" in err, err
    code, stop_s, err = _stop_batch(args + ["--resume"], out, 1, signal.SIGTERM)
    assert code == 143, err
    print(f"SIGTERM: stopped {stop_s:.2f} s after the signal, {_complete(out)} of 30 done")
    done = _complete(out)
    assert done < 30 and "interrupted by SIGTERM" in err, err
    for d in stems(out):
        assert sorted(os.listdir(out / d)) == sorted(OUTPUTS), d  # nothing half-written
    r = run_batch(*args, "--resume", "--json")
    summary = json.loads(r.stdout)
    assert summary["skipped"] == done and summary["classified"] == 30 - done, summary
    run_cli("classify", tmp_path / "in", "--model", "sim", "--backend", "cpu", "--out",
            tmp_path / "cli")
    assert stems(out) == stems(tmp_path / "cli")
    assert_same_outputs(tmp_path / "cli", out, stems(out))


def test_dask_sensor_flags_equal_the_cli(scans, tmp_path):
    """--sensor, --sensor-height and --sensor-tilt reach every worker's classifier: the outputs
    equal the CLI's with the same flags, and differ from the estimated frame's where the given
    frame differs (a model trained in the ground frame levels the scan by it)."""
    model = tmp_path / "ground.json"
    run_cli("simulate", "scan", "--scene", "rural", "--seed", 5, "--grid-size", 40,
            "--azimuth-steps", 300, "--out", tmp_path / "train")
    run_cli("train", "--scans", tmp_path / "train", "--backend", "cpu", "--grid-size", 40,
            "--recipe", "relative", "--out", model)
    assert json.loads(model.read_text())["heights"] == "ground"
    flags = ["--sensor", "hdl64e-s2", "--sensor-height", "1.2", "--sensor-tilt", "3,-2"]
    for s in scans[:2]:
        stem = os.path.splitext(os.path.basename(s))[0]
        run_cli("classify", s, *SMALL_FLAGS, "--model", model, "--backend", "cpu", *flags,
                "--out", tmp_path / "cli" / stem)
        run_cli("classify", s, *SMALL_FLAGS, "--model", model, "--backend", "cpu",
                "--out", tmp_path / "est" / stem)
    r = run_batch(*scans[:2], *SMALL_FLAGS, "--model", model, "--backend", "cpu", *flags,
                  "--scheduler", "local:2", "--out", tmp_path / "dask")
    assert "classified 2 of 2 scans" in r.stdout, r.stdout
    assert_same_outputs(tmp_path / "cli", tmp_path / "dask", ["s1", "s2"])
    assert any((tmp_path / "est" / s / "labels.npy").read_bytes() !=
               (tmp_path / "dask" / s / "labels.npy").read_bytes() for s in ["s1", "s2"])


@pytest.mark.parametrize("flags,what", [
    (["--sensor", "hdl65"], "sensor"),
    (["--sensor-height", "0"], "sensor_height"),
    (["--sensor-height", "nan"], "--sensor-height"),
    (["--sensor-height", "high"], "--sensor-height"),
    (["--sensor-tilt", "1"], "--sensor-tilt"),
    (["--sensor-tilt", "1,2,3"], "--sensor-tilt"),
    (["--sensor-tilt", "1,inf"], "--sensor-tilt"),
    (["--sensor-tilt", "50,0"], "sensor_tilt"),
])
def test_dask_bad_sensor_flags_fail_once(scans, tmp_path, flags, what):
    r = run_batch(scans[0], *flags, "--backend", "cpu", "--scheduler", "local:1",
                  "--out", tmp_path / "o", check=False)
    assert r.returncode == 2, r.stdout + r.stderr
    err = r.stderr.strip().splitlines()
    assert what in err[-1] and "error" in err[-1], r.stderr
    assert not (tmp_path / "o").exists()
