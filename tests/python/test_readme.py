# SPDX-License-Identifier: Apache-2.0
"""The README's Python and Dask examples, run as written (in a folder holding scans/*.bin),
with build/python replaced by this build's module directory."""
import os
import re
import subprocess
import sys

import numpy as np

from conftest import PYTHON_DIR, SOURCE_DIR, python_env

MARK = "<!-- test: tests/python/test_readme.py runs this block -->"


def readme_blocks():
    text = open(os.path.join(SOURCE_DIR, "README.md")).read()
    blocks = re.findall(re.escape(MARK) + r"\s*```(\w+)\n(.*?)```", text, re.S)
    assert [lang for lang, _ in blocks] == ["python", "sh"], blocks
    return [code for _, code in blocks]


def folder_with_scans(tmp_path, scans):
    (tmp_path / "scans").mkdir()
    for s in scans[:2]:
        os.symlink(s, tmp_path / "scans" / os.path.basename(s))
    return tmp_path


def test_python_example(scans, tmp_path):
    d = folder_with_scans(tmp_path, scans)
    code = readme_blocks()[0]
    r = subprocess.run([sys.executable, "-c", code], cwd=d, capture_output=True, text=True,
                       env=python_env(), timeout=300)
    assert r.returncode == 0, r.stderr
    assert len(r.stdout.strip().splitlines()) == 2 and "(200, 200)" in r.stdout, r.stdout
    assert np.load(d / "out" / "s1" / "labels.npy").shape == (200, 200)


def test_dask_example(scans, tmp_path):
    d = folder_with_scans(tmp_path, scans)
    command = readme_blocks()[1].strip().replace("build/python", PYTHON_DIR)
    assert command.startswith(f"PYTHONPATH={PYTHON_DIR} /usr/bin/python3 -m vkterrain.batch")
    r = subprocess.run(command, shell=True, cwd=d, capture_output=True, text=True,
                       env=python_env(), timeout=600)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "classified 2 of 2 scans on 2 workers" in r.stdout, r.stdout
    for stem in ("s1", "s2"):
        assert np.load(d / "labels" / stem / "labels.npy").shape == (200, 200)
