"""pip install --no-build-isolation ./python: builds quadzip._quadzip with CMake from this
repository (the same build as scripts/build_python.sh) and installs the quadzip package.

Needs cmake, a C++20 compiler and pybind11 (Debian: cmake g++ pybind11-dev python3-pybind11),
and numpy at run time; no package index is used."""

import os
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def version():
    parts = {}
    with open(os.path.join(ROOT, "include", "quadzip", "version.h")) as f:
        for line in f:
            for key in ("MAJOR", "MINOR", "PATCH"):
                prefix = f"#define QUADZIP_VERSION_{key} "
                if line.startswith(prefix):
                    parts[key] = line[len(prefix):].strip()
    return f'{parts["MAJOR"]}.{parts["MINOR"]}.{parts["PATCH"]}'


class CMakeExtension(Extension):
    def __init__(self, name):
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        target_dir = os.path.dirname(os.path.abspath(self.get_ext_fullpath(ext.name)))
        build = os.path.abspath(os.path.join(self.build_temp, "cmake"))
        os.makedirs(build, exist_ok=True)
        subprocess.check_call(["cmake", "-S", ROOT, "-B", build, "-DCMAKE_BUILD_TYPE=Release", "-DQZ_BUILD_PYTHON=ON",
                               "-DQZ_BUILD_TESTS=OFF", "-DQZ_BUILD_TOOLS=OFF", "-DQZ_INSTALL=OFF",
                               f"-DPYTHON_EXECUTABLE={sys.executable}",
                               f"-DCMAKE_LIBRARY_OUTPUT_DIRECTORY={target_dir}"])
        subprocess.check_call(["cmake", "--build", build, "--target", "_quadzip", f"-j{os.cpu_count() or 1}"])


setup(
    name="quadzip",
    version=version(),
    description="Lossless compression of quad-dominant polygon meshes",
    packages=["quadzip"],
    ext_modules=[CMakeExtension("quadzip._quadzip")],
    cmdclass={"build_ext": CMakeBuild},
    python_requires=">=3.9",
    install_requires=["numpy"],
    zip_safe=False,
)
