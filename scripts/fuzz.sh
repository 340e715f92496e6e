#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (in build-fuzz/) and runs each for
# LOOKAT_FUZZ_SECONDS (default 60) on a copy of its committed seed corpus.
# A crash leaves its input in build-fuzz/findings/ and fails the script.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${LOOKAT_FUZZ_BUILD_DIR:-$root/build-fuzz}"
seconds="${LOOKAT_FUZZ_SECONDS:-60}"
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLOOKAT_FUZZ=ON \
  -DLOOKAT_BUILD_TESTS=OFF >/dev/null
targets=(fuzz_ik_json_lines fuzz_config)
cmake --build "$build" -j "${LOOKAT_JOBS:-$(nproc)}" --target "${targets[@]}"
export ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
for t in "${targets[@]}"; do
  corpus="$root/tests/fuzz/corpus/${t#fuzz_}"
  work="$build/corpus/${t#fuzz_}" findings="$build/findings/${t#fuzz_}"
  mkdir -p "$work" "$findings"
  echo "fuzz: $t for ${seconds}s (seed corpus: $corpus)"
  # New inputs go to the working corpus; the committed one is only read.
  "$build/$t" "$work" "$corpus" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="$findings/" -print_final_stats=1 2>"$build/$t.log" || {
    tail -40 "$build/$t.log"
    echo "fuzz: $t failed; the input is in $findings/ (add it to tests/ as a regression test)"
    exit 1
  }
  grep -E "^stat::number_of_executed_units|^Done" "$build/$t.log" | tr '\n' ' '
  echo
done
