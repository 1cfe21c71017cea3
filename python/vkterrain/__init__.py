# SPDX-License-Identifier: Apache-2.0
"""vkterrain: terrain classification on the GPU through Vulkan compute, with a CPU reference.

Built for Debian's /usr/bin/python3 (where python3-numpy lives); run it with that interpreter
even where another python3 comes first on PATH:

    PYTHONPATH=build/python /usr/bin/python3 -c "import vkterrain"

    clf = vkterrain.TerrainClassifier(model="sim")          # once: pipelines, buffers
    for path in scans:
        r = clf.classify(vkterrain.read_points(path))       # (N, 4) float32 in
        r.labels                                            # (rows, cols) uint8 out

Public names: devices, read_points, write_outputs, expand_scans, TerrainClassifier, ScanResult,
classify_options, features (cells, psd, glcm), classify (Pnn, Svm), update_rule; vkterrain.batch
runs many scans on a Dask cluster.
"""
import sys as _sys

from ._core import (ScanResult, TerrainClassifier, classify, classify_options, devices,
                    drive_poses, expand_scans, features, read_points, update_rule, write_outputs)

# `import vkterrain.features` / `from vkterrain.classify import Pnn` work like submodules.
_sys.modules[__name__ + ".features"] = features
_sys.modules[__name__ + ".classify"] = classify

__all__ = ["devices", "read_points", "write_outputs", "expand_scans", "drive_poses",
           "TerrainClassifier",
           "ScanResult", "classify_options", "features", "classify", "update_rule"]
