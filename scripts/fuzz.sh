#!/usr/bin/env bash
# Builds the libFuzzer targets with clang 14 and runs each for a fixed time (default 20 s) on a
# scratch copy of its corpus in fuzz/corpus/. Fails if any target finds a crash, leak, timeout
# or sanitizer report; the input that did it is left in build-fuzz/artifacts/.
# The round-trip target starts from a random sample of its seeds: each costs ~0.6 s in this
# build (ten encodes), the whole set ~14 min, and libFuzzer replays its seeds before the time
# limit counts, so 200 took 130 s and left no time to mutate; 30 leave it a few seconds.
# ctest replays every seed of every target, in the optimised and the sanitizer builds
# (fuzz_replay_*); a real round-trip fuzzing run needs minutes of its own.
# Usage: bash scripts/fuzz.sh [SECONDS_PER_TARGET]   (QZ_FUZZ_SEEDS: the sample's size, 30)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-20}
CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DQZ_BUILD_FUZZERS=ON -DQZ_BUILD_TOOLS=OFF -DQZ_BUILD_TESTS=ON >/dev/null
cmake --build build-fuzz -j"$(nproc)" --target fuzz_decode fuzz_roundtrip fuzz_obj >/dev/null
mkdir -p build-fuzz/artifacts
status=0
for t in decode roundtrip obj; do
  scratch=$(mktemp -d)
  if [ "$t" = roundtrip ]; then
    find fuzz/corpus/$t -type f | shuf -n "${QZ_FUZZ_SEEDS:-30}" | xargs cp -t "$scratch/"
  else
    cp fuzz/corpus/$t/* "$scratch/"
  fi
  if ./build-fuzz/fuzz/fuzz_$t "$scratch" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
       -artifact_prefix=build-fuzz/artifacts/$t- > build-fuzz/fuzz_$t.log 2>&1; then
    echo "fuzz_$t: $(grep -Eo 'stat::number_of_executed_units: [0-9]+' build-fuzz/fuzz_$t.log || tail -1 build-fuzz/fuzz_$t.log)"
    grep -E "^#[0-9]+.*DONE" build-fuzz/fuzz_$t.log | tail -1 || true
  else
    echo "fuzz_$t FAILED:"; tail -40 build-fuzz/fuzz_$t.log; status=1
  fi
  rm -rf "$scratch"
done
exit $status
