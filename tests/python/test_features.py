# SPDX-License-Identifier: Apache-2.0
"""vkterrain.features and vkterrain.classify equal their C++ counterparts (the CLI's
`features cells | psd | glcm`, `classifier fit | predict`, `update-rule`)."""
import numpy as np
import pytest

import vkterrain
from conftest import run_cli


@pytest.mark.parametrize("backend", ["vulkan", "cpu"])
def test_cells_equal_the_cli(scans, tmp_path, backend):
    out = tmp_path / "f.npy"
    run_cli("features", "cells", scans[2], "--grid-size", 40, "--backend", backend, "--out", out)
    got = vkterrain.features.cells(vkterrain.read_points(scans[2]), grid_size=40.0,
                                   backend=backend)
    assert got.shape == (80, 80, len(vkterrain.features.cell_feature_names))
    assert np.array_equal(got, np.load(out))  # bit for bit


@pytest.mark.parametrize("backend", ["vulkan", "cpu"])
def test_psd_equals_the_cli(tmp_path, backend):
    rng = np.random.default_rng(5)
    x = rng.standard_normal((7, 64)).astype(np.float32)
    np.save(tmp_path / "x.npy", x)
    for extra, kw in (([], {}), (["--window", "hann", "--bins", "0:4:0.5"],
                                 {"window": "hann", "bins": "0:4:0.5"})):
        run_cli("features", "psd", "--input", tmp_path / "x.npy", "--dx", 0.1, *extra,
                "--backend", backend, "--out", tmp_path / "p.npy")
        got = vkterrain.features.psd(x, dx=0.1, backend=backend, **kw)
        assert np.array_equal(got, np.load(tmp_path / "p.npy"))


@pytest.mark.parametrize("backend", ["vulkan", "cpu"])
def test_glcm_equals_the_cli(tmp_path, backend):
    rng = np.random.default_rng(6)
    images = rng.integers(0, 256, (3, 17, 23), dtype=np.uint8)
    np.save(tmp_path / "i.npy", images)
    run_cli("features", "glcm", "--input", tmp_path / "i.npy", "--levels", 16, "--backend",
            backend, "--out", tmp_path / "g.npy")
    got = vkterrain.features.glcm(images, levels=16, backend=backend)
    assert got.shape == (3, 4, 20)
    assert np.array_equal(got, np.load(tmp_path / "g.npy"))


def blobs(seed, n=60):
    rng = np.random.default_rng(seed)
    y = rng.integers(0, 3, n).astype(np.int32)
    x = (rng.standard_normal((n, 4)) + 2.5 * y[:, None]).astype(np.float32)
    return x, y * 10 + 1


@pytest.mark.parametrize("kind", ["pnn", "svm"])
def test_classifiers_equal_the_cli(tmp_path, kind):
    x, y = blobs(1)
    xt, yt = blobs(2, 25)
    np.save(tmp_path / "x.npy", x)
    np.save(tmp_path / "y.npy", y)
    np.save(tmp_path / "xt.npy", xt)
    if kind == "pnn":
        est, flags = vkterrain.classify.Pnn(sigma=[0.3], backend="cpu"), ["--sigma", "0.3"]
    else:
        est, flags = vkterrain.classify.Svm(C=4.0, gamma=0.5, backend="cpu"), [
            "--C", "4", "--gamma", "0.5"]
    est.fit(x, y)
    assert est.classes == [1, 11, 21]
    labels, proba = est.predict(xt), est.predict_proba(xt)
    assert proba.shape == (25, 3) and np.allclose(proba.sum(axis=1), 1, atol=1e-5)
    assert (labels == yt).mean() > 0.8
    # the CLI's model predicted in Python == the CLI's own prediction == Python's fit
    run_cli("classifier", "fit", "--kind", kind, "--train", tmp_path / "x.npy", "--labels",
            tmp_path / "y.npy", *flags, "--out", tmp_path / "m")
    run_cli("classifier", "predict", "--model", tmp_path / "m", "--input", tmp_path / "xt.npy",
            "--out", tmp_path / "p.npy", "--labels-out", tmp_path / "l.npy", "--backend", "cpu")
    loaded = vkterrain.classify.Pnn(backend="cpu") if kind == "pnn" else vkterrain.classify.Svm(
        backend="cpu")
    loaded.load(str(tmp_path / "m"))
    assert np.array_equal(loaded.predict(xt), np.load(tmp_path / "l.npy"))
    assert np.array_equal(loaded.predict_proba(xt), np.load(tmp_path / "p.npy"))
    assert np.array_equal(labels, np.load(tmp_path / "l.npy"))
    assert np.allclose(proba, np.load(tmp_path / "p.npy"), rtol=0, atol=1e-6)


def test_update_rule():
    predicted = np.array([0, 0, 0, 1, 0, 0, 1, 1, 1, 1], np.int32)
    modes = vkterrain.update_rule(predicted, 3, 0.6)
    no_mode = np.iinfo(np.int32).min
    assert modes.tolist() == [no_mode, no_mode, 0, 0, 0, 0, 0, 1, 1, 1]
