#!/usr/bin/env bash
# Fuzzes the decoders with libFuzzer (clang, ASan + UBSan): configures build-fuzz/ with
# AEROACT_FUZZ=ON, builds the fuzz_* targets, runs each for RUNS inputs (default 1000000) from
# its corpus in tests/fuzz/corpus/<name>/ (new interesting inputs are added there, merged small:
# commit them), and prints per target: inputs run, seconds, crashes (0, or the first crash file).
# usage: tests/fuzz/run.sh [RUNS] [TARGET...]    TARGET: cdr chunk mcap worker (default all)
# exit codes: 0 no crash, 1 a target crashed or hung (its reproducer is named), 2 usage, 3 build failed
set -uo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0; fi
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
RUNS="${1:-1000000}"
[[ "$RUNS" =~ ^[0-9]+$ ]] || { echo "usage: tests/fuzz/run.sh [RUNS] [TARGET...]" >&2; exit 2; }
shift || true
TARGETS=("${@:-cdr chunk mcap worker}")
read -ra TARGETS <<< "${TARGETS[*]}"
BUILD="$ROOT/build-fuzz"
FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g -O1"
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
  -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS="$FLAGS" -DCMAKE_C_FLAGS="$FLAGS" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DAEROACT_FUZZ=ON > "$BUILD.configure.log" 2>&1 ||
  { echo "configure failed: $BUILD.configure.log"; exit 3; }
cmake --build "$BUILD" --target $(printf 'fuzz_%s ' "${TARGETS[@]}") > "$BUILD.build.log" 2>&1 ||
  { echo "build failed: tail $BUILD.build.log"; tail -20 "$BUILD.build.log"; exit 3; }
status=0
for t in "${TARGETS[@]}"; do
  corpus="$ROOT/tests/fuzz/corpus/$t" work="$BUILD/fuzz-$t"
  mkdir -p "$corpus" "$work/new"
  start=$(date +%s)
  (cd "$work" && "$BUILD/tests/fuzz/fuzz_$t" -runs="$RUNS" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    "$work/new" "$corpus" > "$work/fuzz.log" 2>&1)
  rc=$?
  secs=$(( $(date +%s) - start ))
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/fuzz.log" | tail -1)
  crash=$(ls "$work"/crash-* "$work"/timeout-* "$work"/leak-* 2>/dev/null | head -1)
  if [[ $rc -ne 0 || -n "$crash" ]]; then
    echo "fuzz_$t: ${runs:-?} inputs in ${secs} s: CRASH ${crash:-rc $rc} (log $work/fuzz.log)"
    status=1
  else
    # Keep what was new, minimised into the corpus.
    "$BUILD/tests/fuzz/fuzz_$t" -merge=1 "$corpus" "$work/new" > "$work/merge.log" 2>&1
    rm -rf "$work/new"
    echo "fuzz_$t: ${runs:-?} inputs in ${secs} s, 0 crashes, 0 hangs; corpus $(ls "$corpus" | wc -l) files"
  fi
done
exit $status
