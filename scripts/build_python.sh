#!/usr/bin/env bash
# Builds the Python module and leaves OUT/quadzip/ importable:
#   bash scripts/build_python.sh OUT && PYTHONPATH=OUT /usr/bin/python3 -c "import quadzip"
# For Debian's /usr/bin/python3 with its python3-pybind11 and python3-numpy
# (scripts/install_deps.sh installs them). The pip way: see README ("From Python").
set -euo pipefail
out=${1:?usage: build_python.sh OUT}
src=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
out=$(cd "$out" && pwd)
cmake -S "$src" -B "$out/build" -DCMAKE_BUILD_TYPE=Release -DQZ_BUILD_PYTHON=ON -DQZ_BUILD_TESTS=OFF \
  -DQZ_BUILD_TOOLS=OFF -DQZ_INSTALL=OFF -DPYTHON_EXECUTABLE=/usr/bin/python3 ${QZ_CMAKE_FLAGS:-} >/dev/null
cmake --build "$out/build" -j"$(nproc)" --target _quadzip >/dev/null
mkdir -p "$out/quadzip"
cp "$src"/python/quadzip/*.py "$out/quadzip/"
cp "$out"/build/python/_quadzip*.so "$out/quadzip/"
echo "built $out/quadzip ($(ls "$out"/quadzip/_quadzip*.so | xargs -n1 basename))"
