#!/usr/bin/env bash
# The README's second command (and CI's): install, build, run every test, then
# run the study through a private Slurm cluster (scripts/test-slurm.sh; in CI, or
# with LOOKAT_SLURM_TESTS=1), run the unit tests of the modules that do not link libtorch once more under
# AddressSanitizer and UndefinedBehaviorSanitizer (LOOKAT_SANITIZE_TESTS=0 skips
# that), then fuzz the IK JSON-lines reader and the config loaders for
# LOOKAT_FUZZ_SECONDS each (default 60; 0 skips).
#
# --fast: only the fast tier (ctest -L fast: every module's unit tests, no
# study, no browser), within a couple of minutes; for between edits.
# Either way it ends with the ten slowest tests of the run.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
tier=()
case "${1:-}" in
  --fast) tier=(-L fast) ;;
  "") ;;
  *) echo "usage: scripts/test.sh [--fast]" >&2; exit 2 ;;
esac
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
cd "${LOOKAT_BUILD_DIR:-$root/build}"
# Tests run one per core at a time, and each uses one thread.
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
status=0
ctest "${tier[@]}" --output-on-failure --timeout 900 -j "${LOOKAT_JOBS:-$(nproc)}" | tee "$log" || status=$?
echo "The ten slowest tests of this run (seconds):"
sed -nE 's/^ *[0-9]+\/[0-9]+ Test +#[0-9]+: ([^ ]+) .* ([0-9]+\.[0-9]+) sec$/\2 \1/p' "$log" | sort -rn | head -10
[ "$status" = 0 ] || exit "$status"
[ ${#tier[@]} = 0 ] || exit 0

# The study through a real (private, one-node) Slurm: in CI, or when asked.
if [ -n "${CI:-}" ] || [ "${LOOKAT_SLURM_TESTS:-0}" = 1 ]; then
  "$root/scripts/test-slurm.sh" "${LOOKAT_BUILD_DIR:-$root/build}/lookat"
fi

if [ "${LOOKAT_SANITIZE_TESTS:-1}" = 1 ]; then
  asan="${LOOKAT_ASAN_BUILD_DIR:-$root/build-asan}"
  targets=(test_base test_geometry test_robot test_ik test_spaces test_sim test_observation test_env test_expert test_data test_analysis test_teleop test_view test_study)
  cmake -S "$root" -B "$asan" -DCMAKE_BUILD_TYPE=Debug -DLOOKAT_SANITIZE=ON >/dev/null
  cmake --build "$asan" -j "${LOOKAT_JOBS:-$(nproc)}" --target "${targets[@]}"
  # Mesa's driver keeps allocations until exit; leaks are not what this checks.
  export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
  for t in "${targets[@]}"; do
    echo "sanitizers: $t"
    "$asan/tests/$t" --gtest_brief=1
  done
  echo "sanitizers: ${#targets[@]} test programs clean under AddressSanitizer and UndefinedBehaviorSanitizer"
fi

if [ "${LOOKAT_FUZZ_SECONDS:-60}" != 0 ]; then
  "$root/scripts/fuzz.sh"
fi
