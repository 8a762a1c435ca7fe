"""Builds the compiled module `lspbd._lspbd` with the project's own CMake, for `pip install .`.

Nothing is downloaded: use `pip install --no-build-isolation .` with Debian's python3-setuptools, and the
packages of scripts/install-deps. The CMake build directory is build-python/ (kept, so a rebuild is quick).
"""
import os
import pathlib
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build = ROOT / "build-python"
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build), "-DCMAKE_BUILD_TYPE=Release",
                        f"-DPython3_EXECUTABLE={sys.executable}", "-DLSPBD_BUILD_TESTS=OFF", "-DLSPBD_BUILD_BENCH=OFF",
                        "-DLSPBD_BUILD_EXAMPLES=OFF", "-DLSPBD_BUILD_APPS=OFF"], check=True)
        subprocess.run(["cmake", "--build", str(build), "--target", "lspbd_python", "-j", str(os.cpu_count() or 2)],
                       check=True)
        built = next((build / "python" / "lspbd").glob("_lspbd*.so"))
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        self.copy_file(str(built), str(target))


setup(ext_modules=[Extension("lspbd._lspbd", sources=[])], cmdclass={"build_ext": CMakeBuild})
