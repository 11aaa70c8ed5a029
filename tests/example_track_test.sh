#!/usr/bin/env bash
# The library example examples/track_video.cc, which calls TrackVideo with
# the default options, writes the same poses.csv and motion.bvh as `monocap
# track` on the same video and initialisation (from an init file and from
# keypoints), so the API alone does what the command does.
set -euo pipefail
cli="$1"; example="$2"
tmp="$(mktemp -d)"; trap 'rm -rf "$tmp"' EXIT
"$cli" synth --spiral --frames 40 -o "$tmp/spiral" > /dev/null
for init in init.json keypoints.json; do
  "$cli" track "$tmp/spiral/video.mp4" --init "$tmp/spiral/$init" --focal-px 850 -o "$tmp/cli" > /dev/null
  "$example" "$tmp/spiral/video.mp4" "$tmp/spiral/$init" 850 "$tmp/api" > /dev/null 2>&1
  for f in poses.csv motion.bvh; do
    cmp "$tmp/cli/$f" "$tmp/api/$f" || { echo "FAIL: $f differs (init $init)"; exit 1; }
  done
  test -f "$tmp/api/overlay.mp4"
  if [ "$init" = keypoints.json ]; then cmp "$tmp/cli/init.json" "$tmp/api/init.json"; fi
  rm -rf "$tmp/cli" "$tmp/api"
done
echo "track_video example matches monocap track"
