#!/usr/bin/env bash
# Regenerates tests/golden/v13 with a build's CLI: each stream is encoded from its .obj twin
# (the previous generation's decoded mesh) with the options that give it the feature it pins,
# then the twin is rewritten from the new stream. Run after a format change (FORMAT.md 12), then
# review `git diff --stat tests/golden` and the modes that `quadzip info` names.
# Usage: bash tests/make_golden_v13.sh [path/to/quadzip]
set -euo pipefail
QZ=$(realpath "${1:-build/quadzip}")
cd "$(dirname "$0")/golden/v13"
q14attr="-q 14 --quantize-uv 12 --quantize-normal 10"
while read -r name opts; do
  [ -z "$name" ] && continue
  # shellcheck disable=SC2086  # options are words
  "$QZ" -q compress -f $opts "$name.obj" -o "$name.qz"
  "$QZ" -q decompress -f "$name.qz" -o "$name.obj"
  # The CLI writes a stream in parts part by part (each part's v lines, then its f lines); the
  # twin is write_obj's text (every v line, then every f line), the same mesh.
  case "$name" in parts_*) { grep -v '^f ' "$name.obj"; grep '^f ' "$name.obj"; } > "$name.tmp" && mv "$name.tmp" "$name.obj" ;; esac
done <<LIST
attr_sheet
attr_sheet_quantized $q14attr
attr_torus
attr_torus_quantized $q14attr
attr_repeats
attr_repeats_quantized $q14attr
capsule
capsule_q11 -q 11
capsule_q14 -q 14
chamfer
colors
colors_float
colors_decimals
colors_fractions
cube
float_torus --residuals tables
genus2
holes
messy --residuals tables
messy_quantized -q 12
meta_tags
mixed_uv --residuals tables
mixed_uv_quantized --residuals tables -q 14
parts_holes --part-faces 128
parts_q12 --part-faces 160 -q 12
randombits
scan
scan_q12 -q 12
soup_tets
soup_tets_q12 -q 12
split_genus2
split_genus2_q12 -q 12
isolated_q12 -q 12
sym_torus_q12 --residuals tables -q 12
torus3x4 --residuals tables
tri_torus
twocomp
LIST
