# SPDX-License-Identifier: Apache-2.0
"""The README's offline install route ("Installing"), run as written with ~ in a temporary folder:
a venv with --system-site-packages from /usr/bin/python3, `pip install --no-build-isolation
--no-index .`, then `import vkterrain` from the venv, whose labels must equal this build's module.

A manual check, not part of every ctest run: pip builds the whole library again for the venv's
interpreter in build-pip/ (about 20 minutes of a loaded 2-core machine, several on a quiet one;
README says so). Run it with

    VKT_PIP_INSTALL_CHECK=1 PYTHONPATH=build/python /usr/bin/python3 -m pytest -q \\
        tests/python/test_pip_install.py
"""
import os
import re
import subprocess

import numpy as np
import pytest

from conftest import SMALL_KW, SOURCE_DIR, python_env

MARK = "<!-- manual check: tests/python/test_pip_install.py runs this block -->"

pytestmark = pytest.mark.skipif(
    os.environ.get("VKT_PIP_INSTALL_CHECK") != "1",
    reason="the pip route rebuilds the library (minutes): set VKT_PIP_INSTALL_CHECK=1")


def install_block():
    text = open(os.path.join(SOURCE_DIR, "README.md")).read()
    blocks = re.findall(re.escape(MARK) + r"\s*```sh\n(.*?)```", text, re.S)
    assert len(blocks) == 1, "README's install block lost its marker"
    return blocks[0]


def test_readme_install_route(scans, tmp_path):
    home = tmp_path / "home"
    home.mkdir()
    env = dict(os.environ, HOME=str(home))
    env.pop("PYTHONPATH", None)  # the venv must find its own installed copy
    for line in install_block().splitlines():
        cmd = line.split("#")[0].strip()
        if not cmd:
            continue
        r = subprocess.run(["bash", "-c", cmd], cwd=SOURCE_DIR, env=env, capture_output=True,
                           text=True, timeout=3600)
        assert r.returncode == 0, f"{cmd}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
    venv_python = str(home / "venvs" / "vkt" / "bin" / "python")
    # argv: output .npy, then "installed" where the module must come from the venv itself.
    code = ("import sys, numpy as np, vkterrain\n"
            "if sys.argv[2:] == ['installed']:\n"
            "    assert vkterrain.__file__.startswith(sys.prefix), vkterrain.__file__\n"
            f"r = vkterrain.TerrainClassifier(model='sim', backend='cpu', **{SMALL_KW!r})"
            f".classify(vkterrain.read_points({scans[0]!r}))\n"
            "np.save(sys.argv[1], r.labels)\n")
    runs = {"venv": ([venv_python, "-c", code, tmp_path / "venv.npy", "installed"], env),
            "build": (["/usr/bin/python3", "-c", code, tmp_path / "build.npy"], python_env())}
    for name, (argv, run_env) in runs.items():
        r = subprocess.run([str(a) for a in argv], env=run_env, capture_output=True, text=True,
                           timeout=600)
        assert r.returncode == 0, f"{name}: {r.stderr}"
    np.testing.assert_array_equal(np.load(tmp_path / "venv.npy"), np.load(tmp_path / "build.npy"))
