# SPDX-License-Identifier: Apache-2.0
"""The classify options are one table (host/mrf/classify_options.h, vkterrain.classify_options()):
`vkterrain classify`, `vkterrain bench scans`, TerrainClassifier and `python3 -m vkterrain.batch`
take the same options with the same defaults, and fail here when one of them lacks one; the scan
list is the CLI's own expansion; sweep_kernel and stop_every give the CLI's labels."""
import os
import re

import numpy as np
import pytest

import vkterrain
from vkterrain import batch
from conftest import SMALL_FLAGS, SMALL_KW, run_cli

COMMON = {"--help", "--backend", "--device", "--profile", "--trace", "--json"}
# Which outputs to write (per call, not classifier options: Python's classify(point_labels=True)).
# The lidar and its mounting (tools/vkterrain/sensor_flags.h: not rows of the table, whose
# numbers have no "estimated per scan"; TerrainClassifier takes them as sensor, sensor_height,
# sensor_tilt, the Dask runner as the same three flags).
SENSOR = {"--sensor", "--sensor-height", "--sensor-tilt"}
# A ROS bag input's topic and, with --temporal, its fixed frame (ros/bag/bag_io.h): which input
# to read, not classifier options.
# Terrain over a drive (tools/vkterrain/temporal_flags.h; Python: temporal=True, pose=T).
TEMPORAL = {"--temporal", "--poses", "--temporal-max-age", "--temporal-fill-below",
            "--temporal-fill-in", "--temporal-points", "--no-carve", "--carry-labels",
            "--carry-strong", "--carry-max-age", "--carry-rule", "--temporal-range", "--own-model",
            "--own-min", "--own-features"}
OWN = {"classify": {"--out", "--point-labels", "--layers", "--posterior-sweeps",
                    "--posterior-temperature", "--point-picture", "--map-out", "--topic",
                    "--odom-frame", "--resume", "--fused-out"} | SENSOR | TEMPORAL,
       "bench scans": {"--repeat", "--interval-ms", "--point-labels"} | SENSOR | TEMPORAL}
BATCH_OWN = {"--help", "--out", "--scheduler", "--backend", "--device", "--json",
             "--point-labels", "--resume", "--temporal", "--poses", "--carry-labels"} | SENSOR
TABLE = vkterrain.classify_options()


def cli_flags(command):
    """The long flags `vkterrain COMMAND --help` lists."""
    r = run_cli(*command.split(), "--help")
    return set(re.findall(r"^\s+(?:-\w,)?(--[a-z][a-z0-9-]*)", r.stdout, re.M))


def batch_actions():
    return {s: a for a in batch.parser()._actions for s in a.option_strings if s.startswith("--")}


def test_the_table():
    names = [o["name"] for o in TABLE]
    assert len(names) == len(set(names))
    assert {"model", "grid_size", "alpha", "sweeps", "sweep_kernel", "stop_every", "seed"} <= set(
        names)
    for o in TABLE:
        assert o["flag"] == "--" + o["name"].replace("_", "-")
        assert type(o["default"]).__name__ == o["type"], o
        assert o["help"], o
        assert all(type(c).__name__ == o["type"] for c in o["choices"]), o
    assert [o["name"] for o in TABLE if o["schedule"]] == ["t0", "rate", "tmin", "stop_fraction"]


def test_every_front_end_takes_every_option_and_no_other():
    flags = {o["flag"] for o in TABLE}
    for command, own in OWN.items():
        assert cli_flags(command) - COMMON - own == flags, command
    assert set(batch_actions()) - BATCH_OWN == flags
    doc = vkterrain.TerrainClassifier.__doc__
    for o in TABLE:
        assert re.search(rf"^  {o['name']} ", doc, re.M), o["name"]
    # every option is a keyword of TerrainClassifier (defaults given explicitly); others are not
    vkterrain.TerrainClassifier(**{o["name"]: o["default"] for o in TABLE}, backend="cpu")
    with pytest.raises(TypeError, match="unexpected keyword argument 'sweep_kernels'"):
        vkterrain.TerrainClassifier(backend="cpu", sweep_kernels="tiled")


def test_defaults_and_choices_agree():
    actions = batch_actions()
    help_text = run_cli("classify", "--help").stdout
    for o in TABLE:
        a = actions[o["flag"]]
        # the Dask runner's workers are one a core: one thread a classifier there
        batch_default = 1 if o["name"] == "cpu_threads" else o["default"]
        assert a.default == (None if o["schedule"] else batch_default), o["name"]
        assert list(a.choices or []) == o["choices"], o["name"]
        line = next(l for l in help_text.splitlines() if re.match(rf"\s+{o['flag']} ", l))
        shown = f"{o['default']:g}" if o["type"] == "float" else str(o["default"])
        assert f"={shown}" in line, (o["name"], line)


def test_batch_passes_every_option_on():
    ns = batch.parser().parse_args(["s.bin", "--out", "o", "--sweep-kernel", "tiled",
                                    "--stop-every", "2", "--neighbourhood", "4", "--rate", "0.9"])
    options = batch.options_from(ns)
    assert set(options) == {o["name"] for o in TABLE} | {"backend", "device", "sensor",
                                                          "sensor_height", "sensor_tilt"}
    assert options["sensor"] == "auto" and options["sensor_height"] is None
    assert options["sensor_tilt"] is None
    assert options["sweep_kernel"] == "tiled" and options["stop_every"] == 2
    assert options["neighbourhood"] == 4 and options["rate"] == 0.9 and options["t0"] is None


@pytest.mark.parametrize("kernel", ["chromatic", "tiled"])
def test_sweep_kernel_and_stop_every_give_the_clis_labels(scans, tmp_path, kernel):
    run_cli("classify", scans[0], *SMALL_FLAGS, "--model", "sim", "--stop-fraction", "0.02",
            "--stop-every", "2", "--sweep-kernel", kernel, "--backend", "vulkan", "--out",
            tmp_path)
    clf = vkterrain.TerrainClassifier(model="sim", backend="vulkan", stop_fraction=0.02,
                                      stop_every=2, sweep_kernel=kernel, **SMALL_KW)
    assert clf.sweep_kernel == "gibbs_" + kernel
    r = clf.classify(vkterrain.read_points(scans[0]))
    assert np.array_equal(r.labels, np.load(tmp_path / "labels.npy"))
    cpu = vkterrain.TerrainClassifier(model="sim", backend="cpu", stop_fraction=0.02,
                                      stop_every=2, sweep_kernel=kernel, **SMALL_KW)
    assert np.array_equal(cpu.classify(vkterrain.read_points(scans[0])).labels, r.labels)


def test_expand_scans_is_the_clis(scans, tmp_path):
    folder = os.path.dirname(scans[0])
    assert vkterrain.expand_scans([folder]) == [(s, os.path.basename(s)[:-4]) for s in scans]
    seq = tmp_path / "seq"
    (seq / "velodyne").mkdir(parents=True)
    (seq / "velodyne" / "000001.BIN").write_bytes(b"")
    (seq / "velodyne" / "notes.txt").write_text("")
    assert vkterrain.expand_scans([seq]) == [(str(seq / "velodyne" / "000001.BIN"), "000001")]
    with pytest.raises(FileNotFoundError):
        vkterrain.expand_scans([str(tmp_path / "missing")])
    with pytest.raises(ValueError, match="would both write s1/"):
        vkterrain.expand_scans([scans[0], scans[0]])
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="no .bin, .pcd or .npy scans"):
        vkterrain.expand_scans([tmp_path / "empty"])
