#!/usr/bin/env bash
# Builds the browser decoder with Debian's emscripten: OUT/quadzip.mjs (the ES module to import;
# default export: async createQuadzip()), OUT/quadzip_wasm.mjs (emscripten's loader) and
# OUT/quadzip.wasm beside them.
#   bash scripts/build_wasm.sh OUT
# Decoder only: the linker drops the encoder, as nothing here calls it. -O3, not -Oz: -Oz
# leaves even vector::operator[] a call and decodes 5-6x slower for 35 % less gzipped size
# (docs/JOURNAL.md, 2026-12-21).
set -euo pipefail
out=${1:?usage: build_wasm.sh OUT}
src=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
out=$(cd "$out" && pwd)
# Debian's emcc runs its JS optimiser under Debian's node, which finds acorn only here
export NODE_PATH=${NODE_PATH:-/usr/share/nodejs}
mapfile -t sources < <(cd "$src" && find src -name '*.cpp' | sort)
exports=_qz_decode,_qz_inspect,_qz_free,_qz_error,_qz_info_json,_qz_vertex_count,_qz_positions,_qz_face_count
exports+=,_qz_face_offsets,_qz_corner_count,_qz_corners,_qz_has_uvs,_qz_uv_count,_qz_uvs,_qz_uv_indices
exports+=,_qz_has_normals,_qz_normal_count,_qz_normals,_qz_normal_indices,_qz_has_colors,_qz_colors
exports+=,_qz_version,_malloc,_free
cd "$src"
em++ -std=c++20 -O3 -flto -fno-exceptions -fno-rtti -DNDEBUG -Iinclude -Isrc -Iio/include \
  "${sources[@]}" io/json.cpp io/stream_json.cpp web/src/decoder_api.cpp \
  -o "$out/quadzip_wasm.mjs" \
  -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createQuadzipWasm -sENVIRONMENT=web,worker \
  -sALLOW_MEMORY_GROWTH=1 -sINITIAL_MEMORY=16MB -sMAXIMUM_MEMORY=2GB -sFILESYSTEM=0 \
  -sEXPORTED_FUNCTIONS="$exports" -sEXPORTED_RUNTIME_METHODS=[HEAPU8,HEAPU32,HEAPF32] -sINCOMING_MODULE_JS_API=[wasmBinary,instantiateWasm] \
  -sDYNAMIC_EXECUTION=0 -sTEXTDECODER=2 -sABORTING_MALLOC=0 -sASSERTIONS=0 -sMALLOC=emmalloc \
  -Wl,--gc-sections
cp "$src/web/quadzip.mjs" "$out/quadzip.mjs"
gz() { gzip -9c "$1" | wc -c; }
echo "built $out/quadzip.mjs: wasm $(stat -c %s "$out/quadzip_wasm.wasm") B ($(gz "$out/quadzip_wasm.wasm") gzipped)," \
  "glue $(( $(stat -c %s "$out/quadzip_wasm.mjs") + $(stat -c %s "$out/quadzip.mjs") )) B" \
  "($(( $(gz "$out/quadzip_wasm.mjs") + $(gz "$out/quadzip.mjs") )) gzipped)"
