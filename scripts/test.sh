#!/usr/bin/env bash
# One command: install what is missing, build, run every test (the unit and
# integration tests, the installed-package consumer test, the three.js BVH
# check, and the sanitizer build).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
jobs="$(nproc)"
started=$SECONDS
phase() { echo "test.sh: $1 ($(( SECONDS - started )) s since the start)"; }
"$here/scripts/install_deps.sh"
cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$here/build" -j"$jobs"
(cd "$here/build" && ctest --output-on-failure -j"$jobs")
# The built-in demo must run end to end.
"$here/build/src/monocap/monocap" demo -o "$here/build/demo-check" > /dev/null
phase "release build, tests and demo done"

# Sanitizers: the test suite again with AddressSanitizer + UndefinedBehavior-
# Sanitizer (leaks included), the CLI too, at -O1 with assertions on, built
# with clang (half GCC's compile time with UBSan, the same checks or more).
# Leak suppressions (tests/lsan.supp) are for system libraries only.
# The evaluation on the real motion capture (the lifting table's targets)
# runs in the Release phase above only: under the sanitizers it took three
# minutes of the CI's twenty, and its code paths are the sequence lifter's,
# which its unit tests run here. Blender's import of our BVH files runs in
# the Release phase only too: the writer is the one BvhThreeJsEndToEnd runs
# here, and its four exports made by the sanitized CLI (a tracking and a
# 624-frame lifting among them) would only lengthen this phase.
# ASan runs with its default stack checks: detect_stack_use_after_return
# (fake stack frames) made the suite 23% slower (docs/ci.md), and nothing
# here keeps a pointer to a returned frame (the parallel loops are
# synchronous; the compiler warns on returned addresses of locals).
# MONOCAP_SKIP_SANITIZERS=1 skips this and the fuzzing below.
if [ "${MONOCAP_SKIP_SANITIZERS:-0}" != 1 ]; then
  # A build-asan configured with another compiler is configured afresh.
  if [ -f "$here/build-asan/CMakeCache.txt" ] &&
     ! grep -q '^CMAKE_CXX_COMPILER:[A-Z]*=.*clang++' "$here/build-asan/CMakeCache.txt"; then
    rm -rf "$here/build-asan"
  fi
  cmake -S "$here" -B "$here/build-asan" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug \
    "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g1" \
    -DMONOCAP_SANITIZE=ON -DMONOCAP_BUILD_BENCHMARKS=OFF -DMONOCAP_BUILD_EXAMPLES=OFF > /dev/null
  cmake --build "$here/build-asan" -j"$jobs"
  (cd "$here/build-asan" &&
   ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:strict_string_checks=1 \
   LSAN_OPTIONS="suppressions=$here/tests/lsan.supp:print_suppressions=0" \
   UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
   ctest --output-on-failure -j"$jobs" \
     -E '^(InstalledPackageConsumer|BvhBlenderImportEndToEnd|LiftingEvaluation\.TableMeetsTheDepthSignTargetsOnMotionCapture)$')
  phase "sanitizer build and tests done"

  # Fuzzing: every parser's libFuzzer target (clang), a short bounded run
  # each (fuzz/run_fuzzers.sh short; docs/fuzzing.md for the long runs).
  FUZZ_BUILD_JOBS="$jobs" "$here/fuzz/run_fuzzers.sh" short "$here/build-fuzz"
fi
phase "all tests passed"
