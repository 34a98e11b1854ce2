#!/usr/bin/env bash
# Extremes of degree, valence and repetition (a 100k-triangle fan, a quad pole, a 100k-gon, one
# triangle 100k times, a 100k-face non-manifold edge, a vertex of 100k fans), each at N and 2N:
# compress and decompress times must grow linearly. Writes docs/BENCHMARKS_EXTREMES.md.
# Usage: bash bench/run_extremes.sh [N]
set -euo pipefail
cd "$(dirname "$0")/.."
cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DQZ_BUILD_BENCH=ON -DQZ_BUILD_TESTS=OFF >/dev/null
cmake --build build-bench -j"$(nproc)" --target quadzip_cli >/dev/null
/usr/bin/python3 bench/extreme_meshes.py build-bench/quadzip docs/BENCHMARKS_EXTREMES.md "${1:-100000}"
