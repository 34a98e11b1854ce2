#!/usr/bin/env bash
# Builds the browser decoder with Debian's emscripten: OUT/quadzip.mjs (the ES module to import;
# default export: async createQuadzip()), OUT/quadzip_wasm.mjs (emscripten's loader) and
# OUT/quadzip_wasm.wasm beside them; and the same with threads in OUT/threads/ (quadzip.mjs
# takes it where shared memory is allowed).
#   bash scripts/build_wasm.sh OUT
# Decoder only: the linker drops the encoder, as nothing here calls it. The decoding loops
# (connectivity, geometry, their topology and tables) are built for speed (-O3), the rest for
# size (-Oz): -Oz everywhere is 5-6x slower (it leaves even vector::operator[] a call), -O3
# everywhere 13 % larger (docs/JOURNAL.md, 2026-12-21). Linked with LTO (each function keeps
# its file's level): 4 % smaller gzipped and 7 % faster than without (JOURNAL, session 17).
set -euo pipefail
out=${1:?usage: build_wasm.sh OUT}
src=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$out"
out=$(cd "$out" && pwd)
# Debian's emcc runs its JS optimiser under Debian's node, which finds acorn only here
export NODE_PATH=${NODE_PATH:-/usr/share/nodejs}
cd "$src"
hot="src/connectivity/forward_decoder.cpp src/geometry/geometry_codec.cpp src/geometry/topology.cpp
     src/geometry/table_residuals.cpp src/chunks/chunked_decoder.cpp"
mapfile -t sources < <(find src -name '*.cpp' | sort; echo io/json.cpp; echo io/stream_json.cpp; echo web/src/decoder_api.cpp)
exports=_qz_decode,_qz_inspect,_qz_free,_qz_error,_qz_info_json,_qz_vertex_count,_qz_positions,_qz_face_count
exports+=,_qz_face_offsets,_qz_corner_count,_qz_corners,_qz_has_uvs,_qz_uv_count,_qz_uvs,_qz_uv_indices
exports+=,_qz_has_normals,_qz_normal_count,_qz_normals,_qz_normal_indices,_qz_has_colors,_qz_colors
exports+=,_qz_version,_malloc,_free
exports+=,_qz_stream_new,_qz_stream_feed,_qz_stream_finish,_qz_stream_error,_qz_stream_free,_qz_stream_ready
exports+=,_qz_stream_pop,_qz_part_index,_qz_part_count,_qz_part_first_vertex,_qz_part_first_face
exports+=,_qz_part_vertex_count,_qz_part_positions,_qz_part_face_count,_qz_part_face_sizes,_qz_part_corner_count
exports+=,_qz_part_corners

# build_module DIR COMPILE_FLAGS LINK_FLAGS: DIR/quadzip_wasm.mjs and .wasm (flags: words).
build_module() {
  local dir=$1 f o opt objects=() pids=()
  local -a cflags lflags
  read -r -a cflags <<< "$2"
  read -r -a lflags <<< "${3//$'\n'/ }"
  mkdir -p "$dir/obj"
  for f in "${sources[@]}"; do
    o="$dir/obj/$(echo "$f" | tr / _).o"
    opt=-Oz
    for h in $hot; do [ "$f" = "$h" ] && opt=-O3; done
    em++ -std=c++20 "$opt" -flto -DQZ_SMALL_DECODER -fno-exceptions -fno-rtti -DNDEBUG -Iinclude -Isrc -Iio/include \
      "${cflags[@]}" -c "$f" -o "$o" &
    objects+=("$o") pids+=($!)
    if [ "${#pids[@]}" -ge "$(nproc)" ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
  done
  for p in "${pids[@]}"; do wait "$p"; done
  em++ -O3 -flto "${objects[@]}" -o "$dir/quadzip_wasm.mjs" "${cflags[@]}" "${lflags[@]}" \
    -sMODULARIZE=1 -sEXPORT_ES6=1 -sEXPORT_NAME=createQuadzipWasm \
    -sALLOW_MEMORY_GROWTH=1 -sINITIAL_MEMORY=16MB -sMAXIMUM_MEMORY=2GB -sFILESYSTEM=0 \
    -sEXPORTED_FUNCTIONS="$exports" -sEXPORTED_RUNTIME_METHODS=[HEAPU8,HEAPU32,HEAPF32] \
    -sDYNAMIC_EXECUTION=0 -sTEXTDECODER=2 -sABORTING_MALLOC=0 -sASSERTIONS=0 -Wl,--gc-sections
  rm -rf "$dir/obj"
}

# The module every page can use: one thread.
build_module "$out" "" "-sENVIRONMENT=web,worker -sINCOMING_MODULE_JS_API=[wasmBinary,instantiateWasm]"
# The threaded one, for Node and cross-origin isolated pages (shared memory): a stream in parts
# decodes on a pool of workers, as many as Module.qzWorkers asks for. Its loader needs two
# things Emscripten 3.1.6 leaves out of an ES module for Node (require and __dirname, defined
# here from import.meta.url); its worker script is CommonJS, which the package.json beside it
# says (web/package.json makes .js files ES modules).
build_module "$out/threads" -pthread "-sENVIRONMENT=web,worker,node -sPTHREAD_POOL_SIZE=Module.qzWorkers
  -sINCOMING_MODULE_JS_API=[wasmBinary,instantiateWasm,qzWorkers] -sNODEJS_CATCH_EXIT=0 -sNODEJS_CATCH_REJECTION=0
  -Wno-pthreads-mem-growth"
{
  echo "const qzNode = typeof process === 'object' && process.versions != null && process.versions.node != null;"
  echo "const require = qzNode ? (await import('node:module')).createRequire(import.meta.url) : undefined;"
  echo "const __dirname = qzNode ? decodeURIComponent(new URL('.', import.meta.url).pathname) : undefined;"
  cat "$out/threads/quadzip_wasm.mjs"
} > "$out/threads/glue.mjs"
mv "$out/threads/glue.mjs" "$out/threads/quadzip_wasm.mjs"
echo '{ "type": "commonjs" }' > "$out/threads/package.json"
cp "$src/web/quadzip.mjs" "$out/quadzip.mjs"
gz() { gzip -9c "$1" | wc -c; }
echo "built $out/quadzip.mjs: wasm $(stat -c %s "$out/quadzip_wasm.wasm") B ($(gz "$out/quadzip_wasm.wasm") gzipped)," \
  "glue $(( $(stat -c %s "$out/quadzip_wasm.mjs") + $(stat -c %s "$out/quadzip.mjs") )) B" \
  "($(( $(gz "$out/quadzip_wasm.mjs") + $(gz "$out/quadzip.mjs") )) gzipped);" \
  "threaded: wasm $(gz "$out/threads/quadzip_wasm.wasm") B gzipped, glue" \
  "$(( $(gz "$out/threads/quadzip_wasm.mjs") + $(gz "$out/threads/quadzip_wasm.worker.js") )) B gzipped"
