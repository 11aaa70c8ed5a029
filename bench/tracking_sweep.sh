#!/usr/bin/env bash
# A wide evaluation of `monocap track` for comparing its settings (docs/tracking.md §4.1,
# item 12): the limb mean of Eq. 19 (elbows, wrists, knees, ankles) over the frames with the
# whole body in view, on 26 renders (the 13 BVH motions of the shared mocap data, each at
# azimuth 0 and 45 degrees; CMU at 30 fps, 200 frames; xia at 60 fps), on the paper's spiral at
# 0 and 30 degrees (every frame), and on the four pose2sim cameras (every frame, as a share of
# the person's frame-0 height). The tracker's path through a video is chaotic, so one render
# moves by several pixels under any small change; averaged over 26 renders it moves by about
# 1.5 px, and REPEAT=3 runs each setting again with coarse pixel budgets 60 and 72 (neutral
# perturbations) and prints the mean of the three.
#
#   bench/tracking_sweep.sh [MONOCAP_CLI] [WORKDIR] [-- extra monocap track options]
#
# MONOCAP_CLI defaults to build/src/monocap/monocap, WORKDIR to /tmp/monocap_sweep. The renders
# and the pose2sim truth are made once in WORKDIR/renders and WORKDIR/pose2sim (delete them
# for a clean run). Two jobs at a time (JOBS). Data: ${MONOCAP_SHARED_DATA:-<repo>/../shared/data}.
# Needs python3 (standard library only).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# Up to two positionals, then `--` and the extra options.
POS=()
while (($# > 0)) && [[ "$1" != "--" ]]; do POS+=("$1"); shift; done
[[ "${1:-}" == "--" ]] && shift
EXTRA=("$@")
((${#POS[@]} <= 2)) || { echo "tracking_sweep: at most MONOCAP_CLI and WORKDIR before --" >&2; exit 2; }
CLI="${POS[0]:-$ROOT/build/src/monocap/monocap}"
WORK="${POS[1]:-/tmp/monocap_sweep}"
DATA="${MONOCAP_SHARED_DATA:-$ROOT/../shared/data}"
JOBS="${JOBS:-2}"
REPEAT="${REPEAT:-1}"
case "$REPEAT" in 1|2|3) ;; *) echo "tracking_sweep: REPEAT must be 1, 2 or 3" >&2; exit 2 ;; esac
if ((REPEAT > 1)); then
  for o in "${EXTRA[@]}"; do
    case "$o" in --pixel-budget|--exhaustive|--matcher|--matcher=*)
      echo "tracking_sweep: REPEAT > 1 varies --pixel-budget itself; not with $o" >&2; exit 2 ;;
    esac
  done
fi

[[ -x "$CLI" ]] || { echo "tracking_sweep: no executable monocap CLI at $CLI" >&2; exit 2; }
[[ -d "$DATA/mocap" ]] || { echo "tracking_sweep: no mocap data at $DATA/mocap" >&2; exit 3; }
mkdir -p "$WORK/renders" "$WORK/pose2sim"

# The renders: name and `monocap synth` arguments, one per line.
render_list() {
  local az m
  for az in 0 45; do
    for m in cmu_131/131_01 cmu_131/131_02 cmu_131/131_03 cmu_01_11/01_01; do
      echo "$(basename "$m")_az$az $DATA/mocap/$m.bvh --azimuth-deg $az --frames 200"
    done
    for m in angry_13_000 depressed_13_000 depressed_18_000 neutral_01_000 neutral_16_000 \
             old_13_000 sexy_01_000 sexy_01_001 strutting_01_000; do
      echo "${m}_az$az $DATA/mocap/xia_styles/$m.bvh --fps 60 --azimuth-deg $az"
    done
  done
  echo "spiral_az0 --spiral"
  echo "spiral_az30 --spiral --azimuth-deg 30"
}
# run_jobs: runs the commands on stdin (one per line, already quoted), JOBS at a time.
run_jobs() { xargs -P "$JOBS" -d '\n' -I{} bash -c '{}'; }

render_list | while read -r name args; do
  [[ -f "$WORK/renders/$name/truth.json" ]] && continue
  # shellcheck disable=SC2086
  echo "$(printf '%q ' "$CLI" synth $args -o "$WORK/renders/$name") >/dev/null 2>$(printf '%q' "$WORK/renders/$name.err") || echo 'synth failed: $name' >&2"
done | run_jobs

VIDEO="$DATA/video/pose2sim"
CAMS=()
if [[ -d "$VIDEO/videos" ]]; then
  for c in cam01 cam02 cam03 cam04; do
    if [[ ! -f "$WORK/pose2sim/$c/truth.json" ]] &&
       ! "$CLI" pose2sim-truth --data "$VIDEO" --camera "$c" -o "$WORK/pose2sim/$c" \
           >/dev/null 2>"$WORK/pose2sim/$c.err"; then
      echo "tracking_sweep: pose2sim-truth $c failed ($WORK/pose2sim/$c.err); skipped" >&2
      continue
    fi
    CAMS+=("$c")
  done
else
  echo "tracking_sweep: no pose2sim video at $VIDEO; the real cameras are skipped" >&2
fi

# One run of every video with the given options into $1.
track_all() {
  local out="$1"; shift
  rm -rf "$out"  # no stale result is scored
  mkdir -p "$out"
  local d n c f cx cy
  {
    for d in "$WORK"/renders/*/; do
      n=$(basename "$d")
      echo "$(printf '%q ' "$CLI" track "$d/video.mp4" --init "$d/init.json" --focal-px 850 \
        --no-overlay -o "$out/$n" "$@") >/dev/null 2>$(printf '%q' "$out/$n.err") || echo 'track failed: $n' >&2"
    done
    for c in "${CAMS[@]}"; do
      read -r f cx cy < <(python3 -c "import json,sys; m=json.load(open(sys.argv[1]))['metadata']['camera']; print(m['focal_px'], *m['principal_point'])" "$WORK/pose2sim/$c/truth.json")
      echo "$(printf '%q ' "$CLI" track "$VIDEO/videos/$c.mp4" --init "$WORK/pose2sim/$c/init.json" \
        --focal-px "$f" --cx "$cx" --cy "$cy" --no-overlay -o "$out/$c" "$@") >/dev/null 2>$(printf '%q' "$out/$c.err") || echo 'track failed: $c' >&2"
    done
  } | run_jobs
}

score() {
  python3 - "$WORK" "$(IFS=,; echo "${CAMS[*]}")" "$@" <<'PY'
import json, math, os, sys
work, cams, outs = sys.argv[1], [c for c in sys.argv[2].split(',') if c], sys.argv[3:]
LIMBS = ['left_elbow', 'right_elbow', 'left_wrist', 'right_wrist',
         'left_knee', 'right_knee', 'left_ankle', 'right_ankle']
# In view: the frames before the first with a true joint outside [0, W] x [0, H]
# (bench/table3.sh's definition). Frames are paired by their index.
def errors(poses, truth, in_view):
    d, t = json.load(open(poses)), json.load(open(truth))
    w, h = t['metadata']['camera']['image_size']
    est = {f['index']: f for f in d['frames']}
    out = []
    for g in t['frames']:
        if in_view and any(not (0 <= j['image'][0] <= w and 0 <= j['image'][1] <= h)
                           for j in g['joints'].values()):
            break
        f = est.get(g['index'])
        if f is None:
            sys.exit('%s: no frame %d' % (poses, g['index']))
        out.append(sum(math.dist(f['joints'][j]['image'], g['joints'][j]['image'])
                       for j in LIMBS) / len(LIMBS))
    return sum(out) / len(out), t
def poses_of(out, name):
    p = os.path.join(out, name, 'poses.json')
    if not os.path.exists(p):
        sys.exit('no %s (the run failed: %s.err)' % (p, os.path.join(out, name)))
    return p
rows = []
for out in outs:
    r, spiral, real = [], {}, {}
    for n in sorted(os.listdir(os.path.join(work, 'renders'))):
        if not os.path.isdir(os.path.join(work, 'renders', n)):
            continue
        truth = os.path.join(work, 'renders', n, 'truth.json')
        if n.startswith('spiral'):
            spiral[n] = errors(poses_of(out, n), truth, False)[0]
        else:
            r.append(errors(poses_of(out, n), truth, True)[0])
    for c in cams:
        e, t = errors(poses_of(out, c), os.path.join(work, 'pose2sim', c, 'truth.json'), False)
        # The person's height as docs/baselines.md's percentages (pose2sim-truth).
        real[c] = (e, 100 * e / t['metadata']['pose2sim']['person_height_px_first'])
    rows.append((sum(r) / len(r), len(r), spiral, real))
mean = lambda v: sum(v) / len(v)
big = mean([x[0] for x in rows])
line = 'renders in view: %.2f px over %d' % (big, rows[0][1])
if len(rows) > 1:
    line += ' (runs: %s)' % ' '.join('%.2f' % x[0] for x in rows)
for k in sorted(rows[0][2]):
    line += ' | %s %.2f px' % (k, mean([x[2][k] for x in rows]))
if rows[0][3]:
    cams = sorted(rows[0][3])
    line += ' | ' + ' '.join('%s %.1f px' % (c, mean([x[3][c][0] for x in rows])) for c in cams)
    line += ' | real mean %.2f%% of height' % mean([mean([x[3][c][1] for c in cams]) for x in rows])
print(line)
PY
}

tag="$(printf '%s_' "${EXTRA[@]:-default}" | tr -c 'A-Za-z0-9._-' '_')"
OUTS=()
budgets=(64 60 72)
for ((k = 0; k < REPEAT; ++k)); do
  if ((k == 0)); then
    out="$WORK/runs/${tag}run0"
    track_all "$out" "${EXTRA[@]}"
  else
    out="$WORK/runs/${tag}b${budgets[k]}"
    track_all "$out" "${EXTRA[@]}" --pixel-budget "${budgets[k]}"
  fi
  OUTS+=("$out")
done
score "${OUTS[@]}"
