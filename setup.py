# SPDX-License-Identifier: Apache-2.0
"""`pip install --no-build-isolation --no-index .`: builds the CMake target vkterrain_python for
the interpreter running pip (the venv's, created with --system-site-packages so that Debian's
numpy, pybind11 and dask are seen) in build-pip/, and installs python/vkterrain with it."""
import glob
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = os.path.join(ROOT, "build-pip", "cmake")
        subprocess.check_call(["cmake", "-S", ROOT, "-B", build, "-DCMAKE_BUILD_TYPE=Release",
                               f"-DVKT_PYTHON={sys.executable}", "-DVKT_BUILD_TESTS=OFF",
                               "-DVKT_BUILD_PERF=OFF"])
        subprocess.check_call(["cmake", "--build", build, "--target", "vkterrain_python",
                               "-j", str(os.cpu_count() or 2)])
        built = glob.glob(os.path.join(build, "python", "vkterrain", "_core*.so"))
        if not built:
            raise RuntimeError("the CMake build made no vkterrain/_core module (see its "
                               "'left out' message: numpy or pybind11 missing?)")
        dest = self.get_ext_fullpath(ext.name)
        os.makedirs(os.path.dirname(dest), exist_ok=True)
        shutil.copy(built[0], dest)


setup(packages=["vkterrain"], package_dir={"": "python"},
      ext_modules=[Extension("vkterrain._core", sources=[])],
      cmdclass={"build_ext": CMakeBuild},
      options={"build": {"build_base": "build-pip"}})
