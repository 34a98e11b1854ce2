#!/usr/bin/env bash
# Builds the Blender add-on: OUT/io_mesh_qz.zip, to install in Blender from
# Edit > Preferences > Add-ons > Install... (or bpy.ops.preferences.addon_install).
# It bundles the quadzip Python module, built for Debian's Python 3.11 (Debian's blender uses it).
set -euo pipefail
out=${1:?usage: build_blender_addon.sh OUT}
src=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
out=$(cd "$out" && pwd)
bash "$src/scripts/build_python.sh" "$out/python" >/dev/null
stage="$out/stage"
rm -rf "$stage" "$out/io_mesh_qz.zip"
mkdir -p "$stage/io_mesh_qz"
cp "$src"/blender/io_mesh_qz/*.py "$stage/io_mesh_qz/"
cp -r "$out/python/quadzip" "$stage/io_mesh_qz/quadzip"
rm -rf "$stage/io_mesh_qz/quadzip/__pycache__"
(cd "$stage" && /usr/bin/python3 -m zipfile -c "$out/io_mesh_qz.zip" io_mesh_qz)
rm -rf "$stage"
echo "built $out/io_mesh_qz.zip ($(stat -c %s "$out/io_mesh_qz.zip") bytes)"
