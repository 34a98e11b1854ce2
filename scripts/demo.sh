#!/usr/bin/env bash
# Installs, builds, and runs the main job on the bundled example: compress, decompress,
# verify, printing sizes and bits per vertex.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target quadzip_cli
out=$(mktemp -d)
./build/quadzip compress examples/fandisk_quads.obj -o "$out/fandisk.qz"
./build/quadzip decompress "$out/fandisk.qz" -o "$out/fandisk.obj"
./build/quadzip verify examples/fandisk_quads.obj
echo "outputs in $out"
