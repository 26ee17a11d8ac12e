#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (g++): configures
# build-asan/ (-fsanitize=address,undefined, no recovery from UB), builds everything, runs ctest
# there (every process a test starts is a sanitized binary of that tree). A sanitizer report
# fails its test; they are collected in build-asan/sanitizer-reports/.
# usage: deploy/sanitize.sh [ctest arguments...]    e.g. -R Handoff, -E FaultMatrix
# exit codes: 0 clean, 1 a test failed or a sanitizer reported, 3 configure/build failed
set -uo pipefail
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0; fi
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="$ROOT/build-asan"
# EIGEN_MALLOC_ALREADY_ALIGNED: Eigen turns its glibc-is-aligned assumption off under ASan and
# then frees with an offset; Debian's libompl (not instrumented) frees Eigen buffers our code
# allocated with plain free(). Keep the uninstrumented libraries' Eigen ABI.
FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
LAUNCHER=()
command -v ccache > /dev/null && LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
cmake -S "$ROOT" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS="$FLAGS" \
  -DCMAKE_C_FLAGS="$FLAGS" "${LAUNCHER[@]}" > "$BUILD.configure.log" 2>&1 ||
  { echo "configure failed: $BUILD.configure.log"; exit 3; }
cmake --build "$BUILD" -j "$(nproc)" > "$BUILD.build.log" 2>&1 ||
  { echo "build failed:"; tail -20 "$BUILD.build.log"; exit 3; }
mkdir -p "$BUILD/sanitizer-reports"
rm -f "$BUILD/sanitizer-reports"/*
# Reports go to files as well as stderr; leaks of the DDS vendors' global singletons at exit are
# not ours (suppressed by name in lsan.supp). new_delete_type_mismatch is off: Debian's Fast DDS
# 2.9 deletes its StatisticsWriterImpl-derived RTPSWriter through a base of another size (found
# by the first run, inside libfastrtps's DataWriterImpl destructor; not our code).
export ASAN_OPTIONS="log_path=$BUILD/sanitizer-reports/asan:detect_leaks=1:abort_on_error=1:new_delete_type_mismatch=0"
export UBSAN_OPTIONS="log_path=$BUILD/sanitizer-reports/ubsan:print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$ROOT/deploy/lsan.supp"
(cd "$BUILD" && ctest -j "$(nproc)" --timeout 600 "$@")
rc=$?
# A test aborted by a report cannot stop the processes it started: stop what is left of this
# tree's programs (else a stray echoer on a test domain disturbs the next run).
pkill -f "^$BUILD/" 2> /dev/null && echo "sanitizers: stopped processes left by aborted tests"
reports=$(ls "$BUILD/sanitizer-reports" | wc -l)
echo "sanitizers: $reports report file(s) in $BUILD/sanitizer-reports"
[[ $rc -eq 0 && $reports -eq 0 ]] && exit 0 || exit 1
