#!/usr/bin/env bash
# libFuzzer harnesses: builds tests/fuzz/fuzz_*.cpp with clang into build-fuzz/ and
# runs each for FUZZ_SECONDS (default 60). Prints executions per harness; exits non-zero if a
# harness crashes, leaks, times out or exceeds its memory limit (the input is kept under
# build-fuzz/artifacts/<harness>/ -- add it to tests/fuzz/regressions/<harness>/).
#
#   FUZZ_SECONDS=600 scripts/fuzz.sh                 # long run, every harness
#   FUZZ_HARNESSES="fuzz_mesh_io" scripts/fuzz.sh    # a subset
#   FUZZ_NICE=10 ...                                 # run the fuzzers at lower priority
#
# The committed seeds (tests/fuzz/corpus/<harness>/) are copied into a working corpus in the
# build dir, together with truncated copies of ../shared/data meshes when that folder exists
# (those have mixed licences, so they are used at run time only, never committed). New inputs
# the fuzzer finds stay in the build dir.
set -uo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${BUILD_DIR:-$ROOT/build-fuzz}"
FUZZ_SECONDS="${FUZZ_SECONDS:-60}"
FUZZ_RSS_MB="${FUZZ_RSS_MB:-2048}"
FUZZ_TIMEOUT="${FUZZ_TIMEOUT:-25}"
FUZZ_NICE="${FUZZ_NICE:-0}"
SHARED_DATA="${SHARED_DATA:-$ROOT/../shared/data}"
JOBS="${JOBS:-$(nproc)}"
CXX_COMPILER="${FUZZ_CXX:-clang++}"

if [ -n "${FUZZ_HARNESSES:-}" ]; then
  read -r -a harnesses <<<"$FUZZ_HARNESSES"
else
  harnesses=()
  for src in "$ROOT"/tests/fuzz/fuzz_*.cpp; do harnesses+=("$(basename "$src" .cpp)"); done
fi

GENERATOR=()
command -v ninja >/dev/null 2>&1 && GENERATOR=(-G Ninja)
# Through ccache (paths relative to the checkout) like scripts/setup.sh, so a fresh clone on a
# machine that built before reuses its objects.
LAUNCHER=()
if command -v ccache >/dev/null 2>&1; then LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); export CCACHE_BASEDIR="$ROOT"; fi
cmake -S "$ROOT" -B "$BUILD_DIR" "${GENERATOR[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER="$CXX_COMPILER" -DSKELFORM_FUZZ=ON -DSKELFORM_BUILD_PYTHON=OFF -DSKELFORM_BUILD_TESTS=OFF "${LAUNCHER[@]}" \
  || { echo "fuzz.sh: configure failed"; exit 1; }
cmake --build "$BUILD_DIR" -j "$JOBS" --target "${harnesses[@]}" || { echo "fuzz.sh: build failed"; exit 1; }

# seed_shared <harness> <dir>: truncated copies of a few small shared meshes (first byte picks
# the parser in fuzz_mesh_io: '0' OFF, '1' OBJ).
seed_shared() {
  local h="$1" dir="$2" n=0 f
  [ -d "$SHARED_DATA" ] || return 0
  [ "$h" = fuzz_mesh_io ] || return 0
  while IFS= read -r f; do
    case "$f" in *.off|*.OFF) p=0 ;; *) p=1 ;; esac
    for len in 512 4096; do
      { printf '%s' "$p"; head -c "$len" "$f"; } >"$dir/shared_$(basename "$f")_$len"
    done
    n=$((n + 1)); [ $n -ge 12 ] && break
  done < <(find "$SHARED_DATA" -type f \( -name '*.off' -o -name '*.obj' \) | LC_ALL=C sort)
}

max_len_for() {
  case "$1" in
    fuzz_mesh_io) echo 16384 ;;
    fuzz_decompose) echo 2048 ;;
    *) echo 16384 ;;
  esac
}

failed=()
summary=()
for h in "${harnesses[@]}"; do
  work="$BUILD_DIR/fuzz-work/$h"
  mkdir -p "$work/corpus" "$BUILD_DIR/artifacts/$h"
  [ -d "$ROOT/tests/fuzz/corpus/$h" ] && cp -n "$ROOT/tests/fuzz/corpus/$h"/* "$work/corpus/" 2>/dev/null
  seed_shared "$h" "$work/corpus"
  dict=()
  [ -f "$ROOT/tests/fuzz/${h#fuzz_}.dict" ] && dict=(-dict="$ROOT/tests/fuzz/${h#fuzz_}.dict")
  # Known crash inputs are replayed first (libFuzzer only writes new inputs to the first dir).
  extra=()
  [ -d "$ROOT/tests/fuzz/regressions/$h" ] && [ -n "$(ls -A "$ROOT/tests/fuzz/regressions/$h")" ] && extra=("$ROOT/tests/fuzz/regressions/$h")
  log="$work/fuzz.log"
  echo "== $h: ${FUZZ_SECONDS}s (rss ${FUZZ_RSS_MB} MB, timeout ${FUZZ_TIMEOUT}s per input)"
  start=$(date +%s)
  # FUZZ_SEED (default 1) makes a CI run reproducible from its log; FUZZ_SEED=0 = random (long runs).
  nice -n "$FUZZ_NICE" "$BUILD_DIR/$h" "${dict[@]}" -seed="${FUZZ_SEED:-1}" -max_total_time="$FUZZ_SECONDS" -rss_limit_mb="$FUZZ_RSS_MB" \
    -timeout="$FUZZ_TIMEOUT" -max_len="$(max_len_for "$h")" -print_final_stats=1 \
    -artifact_prefix="$BUILD_DIR/artifacts/$h/" "$work/corpus" "${extra[@]}" >"$log" 2>&1
  rc=$?
  secs=$(( $(date +%s) - start ))
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  [ -n "$execs" ] || execs=$(grep -o 'Done [0-9]* runs' "$log" | grep -o '[0-9]*' | tail -1)
  [ -n "$execs" ] || execs="?"
  line="$h: ${secs}s, ${execs} executions, corpus $(ls "$work/corpus" | wc -l) inputs"
  if [ $rc -ne 0 ]; then
    line="$line -- FAILED (exit $rc)"
    failed+=("$h")
    grep -E 'ERROR: (AddressSanitizer|libFuzzer|LeakSanitizer)|runtime error|SUMMARY|Test unit written' "$log" | head -20
    echo "   full log: $log"
  fi
  echo "$line"
  summary+=("$line")
done

echo "fuzz.sh summary:"
printf '  %s\n' "${summary[@]}"
if [ ${#failed[@]} -ne 0 ]; then
  echo "fuzz.sh: FAILED: ${failed[*]}"
  exit 1
fi
echo "fuzz.sh: all harnesses ran clean"
