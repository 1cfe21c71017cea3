# SPDX-License-Identifier: Apache-2.0
"""Every bad-input class gets the exception users expect, never a crash: a wrong dtype, shape or
NaN is a ValueError naming the argument, a missing file FileNotFoundError, a device failure a
RuntimeError carrying the Vulkan error."""
import subprocess
import sys

import numpy as np
import pytest

import vkterrain
from conftest import python_env


@pytest.fixture(scope="module")
def clf():
    return vkterrain.TerrainClassifier(backend="cpu", grid_size=20.0, sweeps=5)


GOOD = np.array([[1, 2, -1.5, 0], [3, 1, -1.6, 0]], np.float32)


@pytest.mark.parametrize("points, needle", [
    (GOOD.astype(np.float64), "dtype float64"),
    (GOOD.astype(np.int32), "dtype int32"),
    (GOOD[:, :2].copy(), "(N, 3) or (N, 4)"),
    (GOOD.ravel(), "2 dimensions"),
    (np.zeros((0, 4), np.float32), "empty"),
    (np.array([[1, 2, np.nan, 0]], np.float32), "NaN"),
    (np.array([[1, np.inf, 0]], np.float32), "Inf"),
    ([[1.0, 2.0, 3.0]], "NumPy array"),
])
def test_bad_points_raise_value_error_naming_points(clf, points, needle):
    with pytest.raises(ValueError, match="^points: ") as e:
        clf.classify(points)
    assert needle in str(e.value)
    with pytest.raises(ValueError, match="^points: "):
        vkterrain.features.cells(points, backend="cpu")


@pytest.mark.parametrize("kwargs, arg", [
    ({"cell": 0.0}, "cell"), ({"grid_size": 1e6}, "grid_size"), ({"alpha": float("nan")}, "alpha"),
    ({"neighbourhood": 6}, "neighbourhood"), ({"schedule": "random"}, "schedule"),
    ({"rate": 1.5}, "rate"), ({"backend": "gpu"}, "backend"), ({"max_points": 0}, "max_points"),
    ({"stop_every": 0}, "stop_every"), ({"sweep_kernel": "fast"}, "sweep_kernel"),
    ({"sweeps": 1.5}, "sweeps"), ({"seed": -1}, "seed"), ({"schedule": 4}, "schedule"),
])
def test_bad_options_raise_value_error_naming_them(kwargs, arg):
    with pytest.raises(ValueError, match=arg):
        vkterrain.TerrainClassifier(**dict({"backend": "cpu"}, **kwargs))


def test_missing_files_raise_file_not_found(tmp_path):
    with pytest.raises(FileNotFoundError) as e:
        vkterrain.read_points(str(tmp_path / "missing.bin"))
    assert e.value.filename.endswith("missing.bin")
    with pytest.raises(FileNotFoundError):
        vkterrain.TerrainClassifier(model=str(tmp_path / "missing.json"), backend="cpu")


def test_bad_files_raise_value_error_naming_them(tmp_path):
    (tmp_path / "trunc.bin").write_bytes(b"\0" * 10)
    (tmp_path / "model.json").write_text('{"format": "vkterrain-class-model", "version": 1')
    with pytest.raises(ValueError, match="trunc.bin"):
        vkterrain.read_points(str(tmp_path / "trunc.bin"))
    with pytest.raises(ValueError, match="model.json"):
        vkterrain.TerrainClassifier(model=str(tmp_path / "model.json"), backend="cpu")


def test_feature_arguments():
    with pytest.raises(ValueError, match="^profiles: dtype float64"):
        vkterrain.features.psd(np.zeros((2, 16)), dx=0.1, backend="cpu")
    with pytest.raises(ValueError, match="^dx: "):
        vkterrain.features.psd(np.ones((2, 16), np.float32), dx=-1, backend="cpu")
    with pytest.raises(ValueError, match="^detrend: "):
        vkterrain.features.psd(np.ones((2, 16), np.float32), dx=0.1, detrend="cubic",
                               backend="cpu")
    with pytest.raises(ValueError, match="^images: "):
        vkterrain.features.glcm(np.full((8, 8), 2.0, np.float32), levels=8, backend="cpu")
    with pytest.raises(ValueError, match="^levels: "):
        vkterrain.features.glcm(np.zeros((8, 8), np.uint8), levels=1, backend="cpu")
    with pytest.raises(ValueError, match="^x: "):
        vkterrain.classify.Pnn(backend="cpu").fit(np.zeros((4, 2)), np.array([0, 1, 0, 1],
                                                                             np.int32))
    with pytest.raises(ValueError, match="^y: "):
        vkterrain.classify.Pnn(backend="cpu").fit(np.zeros((4, 2), np.float32),
                                                  np.zeros(4, np.int32))
    with pytest.raises(RuntimeError, match="not fitted"):
        vkterrain.classify.Svm(backend="cpu").predict(np.zeros((1, 2), np.float32))
    with pytest.raises(ValueError, match="^eta: "):
        vkterrain.update_rule(np.zeros(5, np.int32), 3, 1.5)


def run_child(code, **env):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=dict(python_env(), **env), timeout=120)


def test_device_failures_raise_runtime_error_with_the_vulkan_error():
    code = """
import vkterrain
try:
    vkterrain.TerrainClassifier(backend="vulkan", device=99)
except RuntimeError as e:
    print("RuntimeError:", e)
"""
    r = run_child(code)
    assert r.returncode == 0, r.stderr
    assert "RuntimeError:" in r.stdout and "99" in r.stdout, r.stdout
    # No Vulkan loader at all: "vulkan" raises naming the Debian package, "auto" falls back to
    # the CPU with a RuntimeWarning.
    code = """
import warnings, vkterrain
try:
    vkterrain.TerrainClassifier(backend="vulkan")
except RuntimeError as e:
    print("RuntimeError:", e)
with warnings.catch_warnings(record=True) as w:
    warnings.simplefilter("always")
    c = vkterrain.TerrainClassifier(backend="auto")
    print("fell back to", c.backend, [str(x.message) for x in w])
"""
    r = run_child(code, VKTERRAIN_VULKAN_LOADER="/nonexistent/libvulkan.so.1")
    assert r.returncode == 0, r.stderr
    assert "RuntimeError:" in r.stdout and "libvulkan1" in r.stdout, r.stdout
    assert "fell back to cpu" in r.stdout, r.stdout
