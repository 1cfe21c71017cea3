# SPDX-License-Identifier: Apache-2.0
"""Shared fixtures of the Python tests: the CLI's path and a few small simulated scans.

ctest runs these with Debian's /usr/bin/python3 -m pytest (tests/CMakeLists.txt) and sets
PYTHONPATH to build/python, VKT_BIN_DIR to build/bin, lavapipe and the validation layer.
Scans are small (300 shots per laser and turn, a 40 m grid) so that the suite stays short on
two cores.
"""
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE_DIR = os.environ.get("VKT_SOURCE_DIR", os.path.abspath(os.path.join(HERE, "..", "..")))
BIN_DIR = os.environ.get("VKT_BIN_DIR", os.path.join(SOURCE_DIR, "build", "bin"))
CLI = os.path.join(BIN_DIR, "vkterrain")
PYTHON_DIR = os.path.join(os.path.dirname(BIN_DIR), "python")
if PYTHON_DIR not in sys.path:
    sys.path.insert(0, PYTHON_DIR)

# The options every small test run uses, as CLI flags and as TerrainClassifier arguments.
SMALL_FLAGS = ["--grid-size", "40", "--sweeps", "30", "--seed", "7"]
SMALL_KW = {"grid_size": 40.0, "sweeps": 30, "seed": 7}


def run_cli(*args, check=True, env=None):
    """Runs bin/vkterrain; returns the CompletedProcess (stdout, stderr as text)."""
    r = subprocess.run([CLI, *map(str, args)], capture_output=True, text=True,
                       env=dict(os.environ, **(env or {})))
    if check and r.returncode != 0:
        raise AssertionError(f"vkterrain {' '.join(map(str, args))} -> {r.returncode}\n{r.stderr}")
    return r


def python_env():
    """The environment a child /usr/bin/python3 needs to import the module."""
    path = os.pathsep.join(p for p in [PYTHON_DIR, os.environ.get("PYTHONPATH", "")] if p)
    return dict(os.environ, PYTHONPATH=path)


@pytest.fixture(scope="session")
def scans(tmp_path_factory):
    """Three small simulated scans: [scan.bin paths] in one directory (stems s1, s2, s3)."""
    root = tmp_path_factory.mktemp("scans")
    paths = []
    for seed, scene in ((1, "rural"), (2, "urban"), (3, "forest")):
        d = root / f"sim{seed}"
        run_cli("simulate", "scan", "--scene", scene, "--seed", seed, "--grid-size", 40,
                "--azimuth-steps", 300, "--out", d)
        target = root / "all" / f"s{seed}.bin"
        target.parent.mkdir(exist_ok=True)
        os.replace(d / "scan.bin", target)
        paths.append(str(target))
    return paths


@pytest.fixture(scope="session", autouse=True)
def no_validation_messages():
    """As the C++ tests: a validation-layer message anywhere in the run fails it."""
    import vkterrain
    yield
    assert vkterrain._core._validation_message_count() == 0
