#!/usr/bin/env bash
# Peak resident memory of the long-running commands at two sequence lengths
# (docs/faults.md, "Peak memory"). A command whose memory does not grow with
# the sequence beyond its output should stay within 10% between the lengths.
#
#   bench/memory_bench.sh [MONOCAP_CLI] [WORKDIR]
#
# Lifting: `monocap demo --frames N` writes an N-frame keypoint sequence (the
# paper's arm spiral through the virtual camera); `monocap lift` of it is
# measured. Tracking (when the CLI has `track` and `synth`): `monocap synth
# --spiral --frames N` renders an N-frame video with its init.json and
# `monocap track --no-overlay` of it is measured.
#   LIFT_FRAMES  (default "1000 10000")
#   TRACK_FRAMES (default "1000 10000"; "" skips tracking)
# Peak RSS from GNU time (/usr/bin/time -v, Debian package `time`). Prints a
# table and writes WORKDIR/memory.tsv.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cli="${1:-$here/build/src/monocap/monocap}"
work="${2:-$here/build/memory-bench}"
lift_frames="${LIFT_FRAMES:-1000 10000}"
track_frames="${TRACK_FRAMES-1000 10000}"
[ -x /usr/bin/time ] || { echo "memory_bench: needs GNU time (apt-get install time)" >&2; exit 1; }
[ -x "$cli" ] || { echo "memory_bench: no monocap CLI at $cli (build first)" >&2; exit 1; }
mkdir -p "$work"
tsv="$work/memory.tsv"
printf 'command\tframes\tpeak_rss_kb\twall_s\n' > "$tsv"

# measure NAME FRAMES CMD...: runs CMD under /usr/bin/time -v, appends a row.
measure() {
  local name="$1" frames="$2"
  shift 2
  local log="$work/$name-$frames.time"
  if ! /usr/bin/time -v "$@" > "$work/$name-$frames.out" 2> "$log"; then
    echo "memory_bench: $name ($frames frames) failed:" >&2
    tail -5 "$log" >&2
    return 1
  fi
  local rss wall
  rss=$(sed -n 's/^[[:space:]]*Maximum resident set size (kbytes): //p' "$log")
  wall=$(sed -n 's/^[[:space:]]*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$log")
  printf '%s\t%s\t%s\t%s\n' "$name" "$frames" "$rss" "$wall" | tee -a "$tsv"
}

for n in $lift_frames; do
  "$cli" demo --frames "$n" -o "$work/demo-$n" > /dev/null
  measure lift "$n" "$cli" lift "$work/demo-$n/keypoints.json" --focal-px 850 -o "$work/lift-$n"
done

if [ -n "$track_frames" ] && "$cli" track --help > /dev/null 2>&1 && "$cli" synth --help > /dev/null 2>&1; then
  for n in $track_frames; do
    "$cli" synth --spiral --frames "$n" -o "$work/synth-$n" > /dev/null
    video=$(find "$work/synth-$n" -maxdepth 1 -name '*.mp4' -o -maxdepth 1 -name '*.avi' | head -1)
    measure track "$n" "$cli" track "$video" --init "$work/synth-$n/init.json" --focal-px 850 \
      --no-overlay -o "$work/track-$n"
  done
else
  echo "memory_bench: no track/synth command (or TRACK_FRAMES empty): tracking not measured"
fi

# Growth between the shortest and longest run of each command.
awk -F'\t' 'NR > 1 {
  if (!($1 in lo) || $2 < lof[$1]) { lo[$1] = $3; lof[$1] = $2 }
  if (!($1 in hi) || $2 > hif[$1]) { hi[$1] = $3; hif[$1] = $2 }
} END {
  for (c in lo) if (lof[c] != hif[c])
    printf "%s: %d frames %.1f MiB, %d frames %.1f MiB: %+.1f%%\n", c, lof[c], lo[c] / 1024,
           hif[c], hi[c] / 1024, 100 * (hi[c] - lo[c]) / lo[c]
}' "$tsv"
