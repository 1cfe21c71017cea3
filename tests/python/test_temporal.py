# SPDX-License-Identifier: Apache-2.0
"""TerrainClassifier(temporal=True) and classify(points, pose=T) (host/temporal): the labels of a
simulated drive are `vkterrain classify --temporal`'s byte for byte; bad poses raise ValueError."""
import os
import subprocess
import sys

import numpy as np
import pytest

import vkterrain
from conftest import python_env, run_cli


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    d = tmp_path_factory.mktemp("drive")
    run_cli("simulate", "scans", "--scene", "urban", "--frames", "3", "--azimuth-steps", "512",
            "--out", str(d))
    return d


def test_temporal_labels_are_the_clis(drive, tmp_path):
    run_cli("classify", str(drive), "--temporal", "--sweeps", "10", "--backend", "cpu", "--out",
            str(tmp_path))
    poses = np.loadtxt(drive / "sensor_poses.txt").reshape(-1, 3, 4)
    clf = vkterrain.TerrainClassifier(sweeps=10, backend="cpu", temporal=True)
    for k, p in enumerate(poses):
        pts = np.fromfile(drive / "velodyne" / ("%06d.bin" % k), np.float32).reshape(-1, 4)
        pose = np.vstack([p, [0, 0, 0, 1]])
        r = clf.classify(pts, pose=pose, point_labels=True)
        want = np.load(tmp_path / ("%06d" % k) / "labels.npy")
        assert np.array_equal(r.labels, want), k
        assert r.point_labels.shape == (len(pts),)  # the scan's own points only


def test_carry_labels_are_the_clis(drive, tmp_path):
    """carry_labels=True and `batch --temporal --carry-labels` give `classify --temporal
    --carry-labels`'s labels byte for byte."""
    run_cli("classify", str(drive), "--temporal", "--carry-labels", "--sweeps", "5", "--backend",
            "cpu", "--out", str(tmp_path / "cli"))
    poses = np.loadtxt(drive / "sensor_poses.txt").reshape(-1, 3, 4)
    clf = vkterrain.TerrainClassifier(sweeps=5, backend="cpu", temporal=True, carry_labels=True)
    plain = vkterrain.TerrainClassifier(sweeps=5, backend="cpu", temporal=True)
    changed = 0
    for k, p in enumerate(poses):
        pts = np.fromfile(drive / "velodyne" / ("%06d.bin" % k), np.float32).reshape(-1, 4)
        pose = np.vstack([p, [0, 0, 0, 1]])
        r = clf.classify(pts, pose=pose)
        want = np.load(tmp_path / "cli" / ("%06d" % k) / "labels.npy")
        assert np.array_equal(r.labels, want), k
        assert r.cells["obstacle"] == np.sum(r.labels == 2), k
        changed += np.sum(r.labels != plain.classify(pts, pose=pose).labels)
    assert changed > 0
    r = subprocess.run([sys.executable, "-m", "vkterrain.batch", str(drive), "--temporal",
                        "--carry-labels", "--sweeps", "5", "--backend", "cpu", "--scheduler",
                        "local:1", "--out", str(tmp_path / "batch")],
                       capture_output=True, text=True, env=python_env(), timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    for k in range(len(poses)):
        name = os.path.join("%06d" % k, "labels.npy")
        assert (tmp_path / "batch" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    with pytest.raises(ValueError, match="carry_labels: needs temporal=True"):
        vkterrain.TerrainClassifier(backend="cpu", carry_labels=True)


def test_bad_poses(drive):
    pts = np.fromfile(drive / "velodyne" / "000000.bin", np.float32).reshape(-1, 4)
    single = vkterrain.TerrainClassifier(backend="cpu", sweeps=5)
    with pytest.raises(ValueError, match="pose: needs TerrainClassifier\\(temporal=True\\)"):
        single.classify(pts, pose=np.eye(4))
    clf = vkterrain.TerrainClassifier(backend="cpu", sweeps=5, temporal=True)
    with pytest.raises(ValueError, match="needs each scan's pose"):
        clf.classify(pts)
    with pytest.raises(ValueError, match="pose: must be a 4 x 4 array"):
        clf.classify(pts, pose=np.eye(3))
    with pytest.raises(ValueError, match="pose: not rigid"):
        clf.classify(pts, pose=np.diag([2.0, 1, 1, 1]))
    with pytest.raises(ValueError, match="bottom row"):
        clf.classify(pts, pose=np.ones((4, 4)))
