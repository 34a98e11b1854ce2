#!/usr/bin/env bash
# Builds and runs every test twice: an optimised build with -Werror, then the same suite under
# AddressSanitizer + UndefinedBehaviorSanitizer; between them the Python module's pytest suite,
# the Blender add-on's (inside headless Blender) and the web decoder's (Node and Chromium);
# then runs each libFuzzer target for 20 s.
# Ends with one line "N passed, M failed" over all stages.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
log=$(mktemp)
count() {  # adds ctest's "x% tests passed, F tests failed out of T" to the totals
  local line; line=$(grep -E "tests passed, [0-9]+ tests failed out of [0-9]+" "$log" | tail -1)
  local failed total; failed=$(echo "$line" | sed -E 's/.* ([0-9]+) tests failed out of ([0-9]+).*/\1/')
  total=$(echo "$line" | sed -E 's/.* ([0-9]+) tests failed out of ([0-9]+).*/\2/')
  passed_all=$((passed_all + total - failed)); failed_all=$((failed_all + failed))
}
passed_all=0; failed_all=0

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DQZ_WERROR=ON -DQZ_BUILD_TESTS=ON >/dev/null
cmake --build build -j"$jobs"
ctest --test-dir build -j"$jobs" --output-on-failure 2>&1 | tee "$log" || true
count

count_pytest() {  # adds the last pytest closing line in $log ("1 failed, 18 passed in 3.4s")
  local summary; summary=$({ grep -E "^(=+ )?[0-9]+ (passed|failed|errors?|deselected).* in [0-9.]+s" "$log" || true; } | tail -1)
  local p f
  p=$({ grep -oE "[0-9]+ passed" <<<"$summary" || echo 0; } | grep -oE "[0-9]+")
  f=$({ grep -oE "[0-9]+ (failed|errors?)" <<<"$summary" || true; } | awk '{n += $1} END {print n + 0}')
  [ "$p" -gt 0 ] || f=$((f + 1))  # a stage that ran no test fails
  passed_all=$((passed_all + p)); failed_all=$((failed_all + f))
}

# Python: the module (scripts/build_python.sh) under Debian's /usr/bin/python3 and pytest,
# including a pip install into a venv.
QZ_CMAKE_FLAGS=-DQZ_WERROR=ON bash scripts/build_python.sh build-python
if PYTHONPATH="$PWD/build-python" /usr/bin/python3 -m pytest -q -p no:cacheprovider python/tests 2>&1 | tee "$log"; then :; fi
count_pytest

# Blender: the add-on zip (scripts/build_blender_addon.sh) installed into headless Blender,
# its tests run there by pytest; the rendered picture is kept in build-blender/artifacts.
bash scripts/build_blender_addon.sh build-blender
mkdir -p build-blender/artifacts
if QZ_ARTIFACTS="$PWD/build-blender/artifacts" timeout 1200 blender -b --factory-startup --python-exit-code 1 \
  --python blender/tests/run.py -- build-blender/io_mesh_qz.zip build/quadzip 2>&1 | tee "$log"; then :; fi
count_pytest

# Web: the WebAssembly decoder (scripts/build_wasm.sh into web/dist, where the loader and the
# viewer look for it), its Node tests against the CLI, and the viewer in headless Chromium
# (puppeteer-core) against a server on 127.0.0.1 that the tests start and stop.
count_node() {  # adds node --test's "# pass N" / "# fail M" in $log
  local p f
  p=$({ grep -oE "^# pass [0-9]+" "$log" || echo "# pass 0"; } | tail -1 | grep -oE "[0-9]+")
  f=$({ grep -oE "^# fail [0-9]+" "$log" || echo "# fail 1"; } | tail -1 | grep -oE "[0-9]+")
  [ "$p" -gt 0 ] || f=$((f + 1))
  passed_all=$((passed_all + p)); failed_all=$((failed_all + f))
}
bash scripts/build_wasm.sh web/dist
mkdir -p build-web
if (cd web && QZ_CLI="$PWD/../build/quadzip" QZ_ARTIFACTS="$PWD/../build-web" timeout 1200 \
  node --test test/*.test.mjs) 2>&1 | tee "$log"; then :; fi
count_node

cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DQZ_SANITIZE=ON -DQZ_WERROR=ON \
  -DQZ_BUILD_TESTS=ON >/dev/null
cmake --build build-asan -j"$jobs"
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build-asan -j"$jobs" --output-on-failure 2>&1 | tee "$log" || true
count

if bash scripts/fuzz.sh 20; then passed_all=$((passed_all + 3)); else failed_all=$((failed_all + 3)); fi
rm -f "$log"
echo "$passed_all passed, $failed_all failed"
[ "$failed_all" = 0 ]
