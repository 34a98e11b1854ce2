#!/usr/bin/env bash
# The CMake package, tested as a user's project would use it:
#  1. `cmake --install` of this build into a fresh prefix, then a project with
#     find_package(quadzip 1.0 REQUIRED) built against it and run;
#  2. a project that add_subdirectory()s the source tree (tests and tools off by default);
#  3. find_package(quadzip 2.0) must fail (the version file says which majors are compatible).
# Usage: test_package.sh BUILD_DIR SOURCE_DIR [EXTRA_CXX_FLAGS]
set -euo pipefail
build=$1 src=$2 flags=${3:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
gen=(-DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS=$flags" "-DCMAKE_EXE_LINKER_FLAGS=$flags")

cmake --install "$build" --prefix "$work/prefix" >/dev/null
for f in include/quadzip/quadzip.h include/quadzip/types.h include/quadzip/analysis.h include/quadzip/version.h include/quadzip/io.h include/quadzip/io/obj.h \
         lib/cmake/quadzip/quadzipConfig.cmake lib/cmake/quadzip/quadzipConfigVersion.cmake; do
  [ -f "$work/prefix/$f" ] || { echo "FAIL: install has no $f"; exit 1; }
done
cmake -S "$src/tests/package/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" "${gen[@]}" >/dev/null
cmake --build "$work/consumer" >/dev/null
"$work/consumer/consumer"

mkdir "$work/v2"
cat > "$work/v2/CMakeLists.txt" <<'CM'
cmake_minimum_required(VERSION 3.20)
project(v2 LANGUAGES CXX)
find_package(quadzip 2.0 REQUIRED)
CM
if cmake -S "$work/v2" -B "$work/v2/build" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null 2>&1; then
  echo "FAIL: find_package(quadzip 2.0) accepted version 1"; exit 1
fi

cmake -S "$src/tests/package/subproject" -B "$work/sub" -DQUADZIP_SOURCE="$src" "${gen[@]}" >/dev/null
cmake --build "$work/sub" -j2 --target consumer >/dev/null
"$work/sub/consumer"
echo "package: ok"
