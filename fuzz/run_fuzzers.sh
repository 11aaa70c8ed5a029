#!/usr/bin/env bash
# Runs every libFuzzer target of fuzz/ one after the other (docs/fuzzing.md).
#
#   fuzz/run_fuzzers.sh [short|long] [BUILD_DIR] [TARGET...]
#
# short (default; scripts/test.sh): FUZZ_SECONDS (10) per target, FUZZ_JOBS
#       (one per core) targets at a time.
# long: until FUZZ_RUNS executions (10000000) or FUZZ_SECONDS (3600),
#       whichever comes first, at nice 10, one target at a time (FUZZ_JOBS).
# BUILD_DIR (default build-fuzz beside fuzz/) is configured and built when it
# has no targets yet (clang++, -DMONOCAP_FUZZ=ON, -j2). Seeds come from the
# project's own writers (make_seeds); the working corpus grows in
# BUILD_DIR/corpus/<target>, crash/leak/timeout reproducers go to
# BUILD_DIR/artifacts/<target>/, logs to BUILD_DIR/logs/<target>.<mode>.log,
# and one line per target (executions, exec/s, seconds, corpus units, peak
# RSS, result) to BUILD_DIR/fuzz-summary-<mode>.tsv.
#
# Every input is bounded: -timeout=FUZZ_TIMEOUT (5 s; a slower input is a hang finding),
# -rss_limit_mb=2048, -malloc_limit_mb=2048. Exit status: 0 when no target
# found anything, 1 otherwise. A finding's reproducer belongs in
# fuzz/regressions/<target>/ (tests/fuzz_regressions_test.cc replays it).
set -uo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
mode="${1:-short}"
build="${2:-$here/build-fuzz}"
shift $(( $# > 2 ? 2 : $# ))
targets=("$@")
if ((${#targets[@]} == 0)); then
  targets=(fuzz_bvh fuzz_keypoints_json fuzz_openpose_json fuzz_coco_json fuzz_skeleton_json
           fuzz_init_json fuzz_poses_json fuzz_asf_amc fuzz_mmpose_json fuzz_yolo_txt
           fuzz_openpifpaf_json)
fi
case "$mode" in
  short) seconds="${FUZZ_SECONDS:-10}"; runs="${FUZZ_RUNS:--1}"; nice_level=0
         jobs_at_once="${FUZZ_JOBS:-$(nproc)}" ;;
  long) seconds="${FUZZ_SECONDS:-3600}"; runs="${FUZZ_RUNS:-10000000}"; nice_level=10
        jobs_at_once="${FUZZ_JOBS:-1}" ;;
  *) echo "usage: $0 [short|long] [BUILD_DIR] [TARGET...]" >&2; exit 2 ;;
esac

if [ ! -x "$build/fuzz_bvh" ] || [ ! -x "$build/make_seeds" ]; then
  cmake -S "$here/fuzz" -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DMONOCAP_FUZZ=ON >/dev/null
fi
nice -n 10 cmake --build "$build" -j"${FUZZ_BUILD_JOBS:-2}" >/dev/null || {
  echo "run_fuzzers: building the fuzz targets failed (cmake --build $build)" >&2; exit 1; }

rm -rf "$build/seeds"
"$build/make_seeds" "$build/seeds" >/dev/null || { echo "run_fuzzers: make_seeds failed" >&2; exit 1; }

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
summary="$build/fuzz-summary-$mode.tsv"
printf 'target\texecutions\texec_per_s\tseconds\tcorpus_units\tpeak_rss_mb\tresult\n' > "$summary"
# One target: its run, then its summary line (and a finding's excerpt) on
# stdout; the exit status says whether it found anything.
run_target() {
  local t="$1"
  local corpus="$build/corpus/$t" artifacts="$build/artifacts/$t" log="$build/logs/$t.$mode.log"
  mkdir -p "$corpus" "$artifacts" "$build/logs"
  local dict="$build/seeds/json.dict"
  [ "$t" = fuzz_bvh ] && dict="$build/seeds/bvh.dict"
  [ "$t" = fuzz_asf_amc ] && dict="$build/seeds/asf.dict"
  [ "$t" = fuzz_yolo_txt ] && dict="$build/seeds/yolo.dict"
  local start; start=$(date +%s)
  nice -n "$nice_level" "$build/$t" "$corpus" "$build/seeds/$t" \
    -dict="$dict" -max_total_time="$seconds" -runs="$runs" \
    -timeout="${FUZZ_TIMEOUT:-5}" -rss_limit_mb=2048 -malloc_limit_mb=2048 -max_len=20000 \
    -artifact_prefix="$artifacts/" -print_final_stats=1 -detect_leaks=1 \
    > "$log" 2>&1
  local rc=$?
  local elapsed=$(( $(date +%s) - start ))
  local execs rate rss units result
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  rss=$(sed -n 's/^stat::peak_rss_mb: *//p' "$log" | tail -1)
  units=$(find "$corpus" -type f | wc -l)
  if [ "$rc" -eq 0 ]; then
    result=ok
  else
    result="FINDING(rc=$rc): $(ls "$artifacts" | tr '\n' ' ')"
    echo "run_fuzzers: $t found a problem; log $log, reproducers in $artifacts/" >&2
    grep -m3 -E 'ERROR: |SUMMARY: |runtime error|terminate called|what\(\)' "$log" >&2 || true
  fi
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$t" "${execs:-?}" "${rate:-?}" "$elapsed" "$units" \
    "${rss:-?}" "$result"
  [ "$rc" -eq 0 ]
}

# FUZZ_JOBS targets at a time (short: one per core; long: 1), each line of
# the summary written when its target ends.
status=0
for t in "${targets[@]}"; do
  while (( $(jobs -rp | wc -l) >= jobs_at_once )); do wait -n || status=1; done
  run_target "$t" | tee -a "$summary" &
done
while (( $(jobs -rp | wc -l) > 0 )); do wait -n || status=1; done
echo "run_fuzzers: $mode run done; summary in $summary"
exit "$status"
