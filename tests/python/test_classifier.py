# SPDX-License-Identifier: Apache-2.0
"""TerrainClassifier against the CLI: the same scan and seed give the same labels, byte for byte;
one classifier over many scans equals a fresh one per scan; the GIL is released while it works."""
import json
import os
import threading
import time

import numpy as np
import pytest

import vkterrain
from conftest import SMALL_FLAGS, SMALL_KW, run_cli


@pytest.mark.parametrize("backend", ["vulkan", "cpu"])
def test_labels_equal_the_cli(scans, tmp_path, backend):
    scan = scans[0]
    run_cli("classify", scan, *SMALL_FLAGS, "--model", "sim", "--backend", backend, "--out",
            tmp_path)
    cli = np.load(tmp_path / "labels.npy")
    clf = vkterrain.TerrainClassifier(model="sim", backend=backend, **SMALL_KW)
    assert clf.backend == backend
    r = clf.classify(vkterrain.read_points(scan))
    assert r.labels.dtype == np.uint8 and r.labels.shape == (80, 80)
    assert np.array_equal(r.labels, cli)
    assert sum(r.cells.values()) == 80 * 80
    assert r.cells["road"] == int((r.labels == 0).sum())
    assert r.sweeps == 30
    assert set(r.timings) == {"upload", "cell_features", "feature_energy", "gibbs_sweeps",
                              "download", "sensor", "ground_plane", "classify"}
    # write_outputs writes the CLI's bytes
    vkterrain.write_outputs(str(tmp_path / "py"), r.labels, 0.5)
    for f in ("labels.npy", "labels.png", "map.pgm", "map.yaml"):
        assert (tmp_path / "py" / f).read_bytes() == (tmp_path / f).read_bytes(), f


def test_sensor_keywords_are_the_clis_flags(scans, tmp_path):
    """sensor, sensor_height, sensor_tilt: the CLI's --sensor flags (the same labels), what was
    used in ScanResult.frame, and one ValueError naming the keyword for a bad value."""
    run_cli("classify", scans[0], *SMALL_FLAGS, "--backend", "cpu", "--sensor", "hdl64e-s2",
            "--sensor-height", "1.9", "--sensor-tilt", "0.5,-0.5", "--out", tmp_path)
    clf = vkterrain.TerrainClassifier(backend="cpu", sensor="hdl64e-s2", sensor_height=1.9,
                                      sensor_tilt=(0.5, -0.5), **SMALL_KW)
    r = clf.classify(vkterrain.read_points(scans[0]))
    assert np.array_equal(r.labels, np.load(tmp_path / "labels.npy"))
    assert r.frame["sensor"] == "hdl64e-s2" and r.frame["height_m"] == 1.9
    assert (r.frame["roll_deg"], r.frame["pitch_deg"]) == (0.5, -0.5)
    auto = vkterrain.TerrainClassifier(backend="cpu", **SMALL_KW)
    f = auto.classify(vkterrain.read_points(scans[0])).frame
    assert f["sensor"] == "hdl64e-s2" and 1.5 < f["height_m"] < 2.5 and not f["fallback"]
    for bad, name in (({"sensor": "vlp99"}, "sensor"), ({"sensor_height": 0.0}, "sensor_height"),
                      ({"sensor_tilt": (1.0,)}, "sensor_tilt"),
                      ({"sensor_tilt": (0.0, 90.0)}, "sensor_tilt")):
        with pytest.raises(ValueError, match=name):
            vkterrain.TerrainClassifier(backend="cpu", **bad, **SMALL_KW)


def test_default_model_is_the_clis(scans, tmp_path):
    run_cli("classify", scans[1], *SMALL_FLAGS, "--backend", "cpu", "--out", tmp_path)
    r = vkterrain.TerrainClassifier(backend="cpu", **SMALL_KW).classify(
        vkterrain.read_points(scans[1]))
    assert np.array_equal(r.labels, np.load(tmp_path / "labels.npy"))


def test_one_classifier_for_many_scans_equals_one_each(scans):
    clf = vkterrain.TerrainClassifier(model="sim", backend="vulkan", **SMALL_KW)
    reused = [clf.classify(vkterrain.read_points(s)).labels for s in scans + scans[:1]]
    for s, labels in zip(scans + scans[:1], reused):
        fresh = vkterrain.TerrainClassifier(model="sim", backend="vulkan", **SMALL_KW)
        assert np.array_equal(fresh.classify(vkterrain.read_points(s)).labels, labels)


def test_layouts_xyz_strided_and_growing_buffers(scans):
    p = vkterrain.read_points(scans[0])
    clf = vkterrain.TerrainClassifier(backend="cpu", max_points=1000, **SMALL_KW)
    full = clf.classify(p)  # more points than max_points: the buffers are remade once
    assert clf.max_points >= len(p)
    xyz = np.ascontiguousarray(p[:, :3])
    xyz[:, :] = p[:, :3]
    wide = np.zeros((len(p), 8), np.float32)
    wide[:, :4] = p
    with_zero_i = p.copy()
    with_zero_i[:, 3] = 0
    ref = clf.classify(with_zero_i).labels
    assert np.array_equal(clf.classify(xyz).labels, ref)  # (N, 3): intensity 0
    assert np.array_equal(clf.classify(wide[:, :4]).labels, full.labels)  # strided: one copy
    assert full.labels.flags.owndata or full.labels.base is not None
    first = full.labels.copy()
    clf.classify(p[: len(p) // 2])
    assert np.array_equal(full.labels, first)  # results own their memory


def test_gil_is_released_during_classify(scans):
    clf = vkterrain.TerrainClassifier(backend="cpu", grid_size=40.0, sweeps=100)
    p = vkterrain.read_points(scans[0])
    clf.classify(p)
    t0 = time.perf_counter()
    clf.classify(p)
    one = time.perf_counter() - t0
    ticks = 0
    worker = threading.Thread(target=lambda: [clf.classify(p) for _ in range(3)])
    worker.start()
    while worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    # Holding the GIL for ~3 x `one` would leave this thread a handful of ticks at most.
    assert ticks >= max(8, int(one * 1000 * 3 * 0.1)), (ticks, one)


def test_docstrings_everywhere():
    for name in vkterrain.__all__:
        obj = getattr(vkterrain, name)
        assert obj.__doc__ and len(obj.__doc__) > 20, name
    for obj in (vkterrain.features.cells, vkterrain.features.psd, vkterrain.features.glcm,
                vkterrain.classify.Pnn, vkterrain.classify.Svm,
                vkterrain.TerrainClassifier.classify, vkterrain.ScanResult.labels):
        assert obj.__doc__, obj
    text = vkterrain.TerrainClassifier.__doc__
    for word in ("model", "grid_size", "backend", "seed", "ValueError", "GIL"):
        assert word in text, word


@pytest.mark.parametrize("backend", ["vulkan", "cpu"])
def test_point_labels_equal_the_cli(scans, tmp_path, backend):
    scan = scans[0]
    run_cli("classify", scan, *SMALL_FLAGS, "--model", "sim", "--backend", backend, "--out",
            tmp_path, "--point-labels")
    cli = np.load(tmp_path / "point_labels.npy")
    clf = vkterrain.TerrainClassifier(model="sim", backend=backend, **SMALL_KW)
    points = vkterrain.read_points(scan)
    assert clf.classify(points).point_labels is None
    r = clf.classify(points, point_labels=True)
    assert r.point_labels.dtype == np.uint8 and r.point_labels.shape == (len(points),)
    assert np.array_equal(r.point_labels, cli)
    assert "point_labels" in r.timings


@pytest.mark.parametrize("backend", ["vulkan", "cpu"])
def test_posterior_equals_the_cli(scans, tmp_path, backend):
    """Issue 26 item 3: classify(..., posterior=True) gives the CLI's posterior.npy (--layers),
    the labels are those without it, and other sweeps or a temperature remake the pass."""
    scan = scans[0]
    run_cli("classify", scan, *SMALL_FLAGS, "--model", "sim", "--backend", backend, "--out",
            tmp_path, "--layers", "--posterior-sweeps", "8", "--posterior-temperature", "3")
    cli = np.load(tmp_path / "posterior.npy")
    clf = vkterrain.TerrainClassifier(model="sim", backend=backend, **SMALL_KW)
    points = vkterrain.read_points(scan)
    plain = clf.classify(points)
    assert plain.posterior is None and "gibbs_posterior" not in plain.timings
    r = clf.classify(points, posterior=True, posterior_sweeps=8, posterior_temperature=3)
    assert r.posterior.dtype == np.float32 and r.posterior.shape == (80, 80, 3)
    assert np.array_equal(r.posterior, cli, equal_nan=True)
    assert np.array_equal(r.labels, plain.labels) and "gibbs_posterior" in r.timings
    sampled = r.labels != 3
    assert np.allclose(r.posterior[sampled].sum(axis=1), 1.0)
    assert np.isnan(r.posterior[~sampled]).all()
    # every count is a multiple of 1/8; the default 32 sweeps: of 1/32
    assert np.array_equal(r.posterior[sampled] * 8, np.round(r.posterior[sampled] * 8))
    default = clf.classify(points, posterior=True).posterior
    assert np.array_equal(default[sampled] * 32, np.round(default[sampled] * 32))


@pytest.mark.parametrize("kwargs, arg", [
    ({"posterior_sweeps": 8}, "posterior_sweeps: is for posterior=True"),
    ({"posterior_temperature": 3.0}, "posterior_temperature: is for posterior=True"),
    ({"posterior": True, "posterior_sweeps": 0}, "posterior_sweeps: must be in 1..10000"),
    ({"posterior": True, "posterior_sweeps": 2.5}, "posterior_sweeps: must be an int"),
    ({"posterior": True, "posterior_sweeps": True}, "posterior_sweeps: must be an int"),
    ({"posterior": True, "posterior_temperature": -1.0}, "posterior_temperature: must be in"),
    ({"posterior": True, "posterior_temperature": float("nan")}, "posterior_temperature: must"),
    ({"posterior": True, "posterior_temperature": "3"}, "posterior_temperature: must be a "),
])
def test_bad_posterior_keywords_raise_value_error(scans, kwargs, arg):
    clf = vkterrain.TerrainClassifier(model="sim", backend="cpu", **SMALL_KW)
    with pytest.raises(ValueError, match="^" + arg):
        clf.classify(vkterrain.read_points(scans[0]), **kwargs)


def test_result_arrays_own_their_memory_without_a_copy(scans):
    """The label arrays are NumPy views of the vectors the classifier filled (a capsule frees
    them): no second copy, and they outlive the result, the classifier and later scans."""
    points = vkterrain.read_points(scans[0])
    clf = vkterrain.TerrainClassifier(model="sim", backend="cpu", **SMALL_KW)
    r = clf.classify(points, point_labels=True)
    labels, per_point = r.labels, r.point_labels
    for a in (labels, per_point):
        assert not a.flags.owndata and type(a.base).__name__ == "PyCapsule"
        assert a.flags.writeable and a.flags.c_contiguous
    want = labels.copy(), per_point.copy()
    again = clf.classify(points[: len(points) // 2], point_labels=True)
    assert again.point_labels.shape == (len(points) // 2,)
    del r, again, clf
    assert np.array_equal(labels, want[0]) and np.array_equal(per_point, want[1])


def test_devices_listed_while_two_classifiers_live(scans):
    """Issue 30 item 5: vkterrain.devices() (a throw-away Vulkan instance) between two live
    classifiers, each with its own context; both keep working and are freed in either order."""
    points = vkterrain.read_points(scans[0])
    listed = len(vkterrain.devices())
    first = vkterrain.TerrainClassifier(model="sim", backend="vulkan", **SMALL_KW)
    assert len(vkterrain.devices()) == listed
    second = vkterrain.TerrainClassifier(model="sim", backend="vulkan", **SMALL_KW)
    assert len(vkterrain.devices()) == listed
    expected = first.classify(points).labels.copy()
    assert np.array_equal(second.classify(points).labels, expected)
    del first
    assert len(vkterrain.devices()) == listed
    assert np.array_equal(second.classify(points).labels, expected)
    del second
    assert len(vkterrain.devices()) == listed


def test_auto_measures_the_first_scan_like_the_cli(scans, tmp_path):
    """backend="auto" on a CPU-type device: the CLI's measured choice for a stream of scans
    (host/mrf/auto_path.h), the reason in .auto; the labels are the CPU reference's."""
    chosen = [d for d in vkterrain.devices() if d["chosen"]]
    if not chosen or chosen[0]["type"] != "cpu":
        pytest.skip("not a CPU-type Vulkan device: auto takes Vulkan unmeasured")
    clf = vkterrain.TerrainClassifier(model="sim", backend="auto", **SMALL_KW)
    assert clf.backend == "undecided" and clf.auto["choice"] == "undecided"
    points = [vkterrain.read_points(s) for s in scans]
    labels = [clf.classify(p).labels for p in points]
    a = clf.auto
    assert a["measured"] and a["choice"] in ("cpu", "vulkan") and clf.backend == a["choice"], a
    assert a["cpu_ms"] > 0 and a["vulkan_ms"] > 0 and a["vulkan_setup_ms"] > 0, a
    assert a["reason"].startswith("measured on the first scan (best of 2 each): CPU path"), a
    assert (clf.device == "cpu") == (a["choice"] == "cpu")
    ref = vkterrain.TerrainClassifier(model="sim", backend="cpu", **SMALL_KW)
    for p, got in zip(points, labels):
        assert np.array_equal(got, ref.classify(p).labels)
    # The CLI on a stream (VKTERRAIN_AUTO_MEASURE_MS=0: measure however short) says the same.
    r = run_cli("classify", os.path.dirname(scans[0]), *SMALL_FLAGS, "--model", "sim",
                "--json", "--out", tmp_path, env={"VKTERRAIN_AUTO_MEASURE_MS": "0"})
    cli = json.loads(r.stdout)["auto"]
    assert cli["measured"] and cli["reason"].split(":")[0] == a["reason"].split(":")[0], cli
    # Forced backends are not auto's.
    assert ref.auto is None
    assert vkterrain.TerrainClassifier(backend="vulkan", **SMALL_KW).auto is None
