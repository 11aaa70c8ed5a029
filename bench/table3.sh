#!/usr/bin/env bash
# The paper's Table 3 on six mocap renders (issue 4): average pixel error per joint (Eq. 19)
# for the paper's tracker with the perspective and the scaled-orthographic model and for the
# per-joint OpenCV baselines (CSRT, KCF, pyramidal LK, DIS flow, standing still), over every
# frame and over the frames with the whole body in view, plus 3D MPJPE for the two models.
#
#   bench/table3.sh [MONOCAP_CLI] [WORKDIR]
#
# MONOCAP_CLI defaults to build/src/monocap/monocap, WORKDIR to /tmp/monocap_table3.
# The renders are docs/tracking.md §4's six renders of 150+ frames at 3.5 m, made with the
# commands of its §6. Results: WORKDIR/table3.{md,json}, copied to docs/results/ (RESULTS_DIR
# overrides). Data: ${MONOCAP_SHARED_DATA:-<repo>/../shared/data}/mocap.
#
# Every step is skipped when its output already exists in WORKDIR (delete WORKDIR, or a
# render's folder, for a clean run). Heavy steps run one at a time under `nice -n ${NICE:-5}`;
# tracking and the baselines are pinned to one core (`taskset -c ${CORE:-0}`) so that their
# per-frame times are one-core times (OpenCV threads 1). Needs python3 (standard library only).
# TRACK_OPTS adds options to both `monocap track` runs (e.g. TRACK_OPTS='--root body'; words
# split on spaces) and is named in the output's command line; it needs RESULTS_DIR, so that the
# default's docs/results/table3.* are not overwritten. Each run records its TRACK_OPTS beside
# it (track_MODEL.opts); a run made with other options is redone, with its render's baselines.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
CLI="${1:-$ROOT/build/src/monocap/monocap}"
WORK="${2:-/tmp/monocap_table3}"
DATA="${MONOCAP_SHARED_DATA:-$ROOT/../shared/data}/mocap"
RESULTS_DIR_SET="${RESULTS_DIR:-}"
RESULTS_DIR="${RESULTS_DIR:-$ROOT/docs/results}"
NICE="${NICE:-5}"
CORE="${CORE:-0}"
read -r -a TRACK_EXTRA <<<"${TRACK_OPTS:-}"

[[ -x "$CLI" ]] || { echo "table3: no executable monocap CLI at $CLI" >&2; exit 2; }
if [[ -n "${TRACK_OPTS:-}" && -z "${RESULTS_DIR_SET:-}" ]]; then
  echo "table3: TRACK_OPTS='${TRACK_OPTS}' needs RESULTS_DIR (the default's tables are in" \
    "docs/results/table3.*)" >&2
  exit 2
fi
[[ -d "$DATA" ]] || { echo "table3: no mocap data at $DATA" >&2; exit 3; }
CLI="$(cd "$(dirname "$CLI")" && pwd)/$(basename "$CLI")"
mkdir -p "$WORK"
WORK="$(cd "$WORK" && pwd)"

PIN=()
if command -v taskset >/dev/null 2>&1; then PIN=(taskset -c "$CORE"); fi
RUN=(nice -n "$NICE")
# timed FILE CMD...: CMD's process times into FILE (with /usr/bin/time, when there is one)
timed() {
  local file="$1"; shift
  if [[ -x /usr/bin/time ]]; then /usr/bin/time -f '%e s wall, %U s user, %S s sys' -o "$file" "$@"
  else "$@"; fi
}

# name | BVH under $DATA | synth options | label   (docs/tracking.md §6, the six renders of §4)
RENDERS=(
  "walk131_az45|cmu_131/131_01.bvh|--azimuth-deg 45 --frames 200|CMU 131_01 walk, az 45"
  "walk131_02|cmu_131/131_02.bvh|--frames 200|CMU 131_02 walk"
  "hop131_az45|cmu_131/131_03.bvh|--azimuth-deg 45 --frames 200|CMU 131_03 hop, az 45"
  "jump01_35|cmu_01_11/01_01.bvh|--frames 200|CMU 01_01 jumps, 3.5 m"
  "neutral60|xia_styles/neutral_01_000.bvh|--fps 60|xia neutral walk, 60 fps"
  "strut60|xia_styles/strutting_01_000.bvh|--fps 60 --azimuth-deg 45|xia strut, az 45, 60 fps"
)

log() { echo "[table3 $(date -u +%H:%M:%S)] $*" >&2; }

T0=$(date +%s)
echo "$CLI" >"$WORK/cli.txt"
"$CLI" --version >>"$WORK/cli.txt" 2>&1 || true
# the commit the CLI was built at, when known (MONOCAP_CLI_COMMIT; e.g. a copied binary)
echo "${MONOCAP_CLI_COMMIT:-}" >>"$WORK/cli.txt"

for spec in "${RENDERS[@]}"; do
  IFS='|' read -r name bvh opts label <<<"$spec"
  R="$WORK/$name"
  # shellcheck disable=SC2086
  if [[ ! -f "$R/truth.json" || ! -f "$R/video.mp4" ]]; then
    log "$name: synth $bvh $opts"
    "${RUN[@]}" "$CLI" synth "$DATA/$bvh" $opts -o "$R" >"$WORK/$name.synth.log" 2>&1
  else
    log "$name: reusing the render"
  fi
  for model in perspective orthographic; do
    # A run recorded with other TRACK_OPTS is redone (one without a record is taken as made
    # with these).
    if [[ -f "$R/track_$model/poses.json" &&
          "$(cat "$R/track_$model.opts" 2>/dev/null || echo "${TRACK_OPTS:-}")" != "${TRACK_OPTS:-}" ]]; then
      rm -rf "$R/track_$model" "$R/eval_$model.json" "$R/eval_$model.md" "$R/baselines"
    fi
    if [[ ! -f "$R/track_$model/poses.json" ]]; then
      log "$name: track --model $model"
      timed "$R/track_$model.time" \
        "${PIN[@]}" "${RUN[@]}" "$CLI" track "$R/video.mp4" --init "$R/init.json" \
        --focal-px 850 --model "$model" --no-overlay ${TRACK_EXTRA[@]+"${TRACK_EXTRA[@]}"} \
        -o "$R/track_$model" >"$R/track_$model.log" 2>&1
      printf '%s' "${TRACK_OPTS:-}" >"$R/track_$model.opts"
    fi
    if [[ ! -f "$R/eval_$model.json" ]]; then
      "$CLI" eval "$R/track_$model/poses.json" --truth "$R/truth.json" \
        -o "$R/eval_$model.json" --markdown "$R/eval_$model.md" >/dev/null
    fi
  done
  if [[ ! -f "$R/baselines/baselines.json" ]]; then
    log "$name: baselines (csrt, kcf, lk, dis, still; one core)"
    "${PIN[@]}" "${RUN[@]}" "$CLI" baselines "$R/video.mp4" --init "$R/init.json" \
      --truth "$R/truth.json" -o "$R/baselines" --threads 1 \
      --add "perspective=$R/track_perspective/poses.json" \
      --add "orthographic=$R/track_orthographic/poses.json" >"$R/baselines.log" 2>&1
  fi
  # The frames with the body in view (docs/tracking.md §4): the prefix before the first frame
  # in which a true joint projects outside [0, W] x [0, H]. Truncated copies of the truth and of
  # both tracks, evaluated by `monocap eval` (always redone: cheap) for the in-view MPJPE.
  python3 - "$R" <<'EOF'
import json, sys
R = sys.argv[1]
truth = json.load(open(f"{R}/truth.json"))
w, h = truth["metadata"]["camera"]["image_size"]
n = 0
for f in sorted(truth["frames"], key=lambda f: f["index"]):
    if any(not (0 <= j["image"][0] <= w and 0 <= j["image"][1] <= h)
           for j in f["joints"].values()):
        break
    n += 1
json.dump({"in_view_frames": n, "frames": len(truth["frames"])}, open(f"{R}/in_view.json", "w"))
for src, dst in [("truth.json", "truth_in_view.json"),
                 ("track_perspective/poses.json", "track_perspective/poses_in_view.json"),
                 ("track_orthographic/poses.json", "track_orthographic/poses_in_view.json")]:
    d = json.load(open(f"{R}/{src}"))
    d["frames"] = [f for f in d["frames"] if f["index"] < n]
    json.dump(d, open(f"{R}/{dst}", "w"))
EOF
  for model in perspective orthographic; do
    "$CLI" eval "$R/track_$model/poses_in_view.json" --truth "$R/truth_in_view.json" \
      -o "$R/eval_${model}_in_view.json" --markdown "$R/eval_${model}_in_view.md" >/dev/null
  done
done

T1=$(date +%s)
log "assembling (runs took $((T1 - T0)) s)"

COMMIT="$(git -C "$ROOT" rev-parse --short HEAD 2>/dev/null || echo unknown)"
COMMAND="bench/table3.sh $*"
[[ -n "${TRACK_OPTS:-}" ]] && COMMAND="TRACK_OPTS='${TRACK_OPTS}' $COMMAND"
python3 - "$WORK" "$COMMIT" "$((T1 - T0))" "$COMMAND" "${RENDERS[@]}" <<'EOF'
import json, math, sys, datetime, platform, os

work, commit, seconds, command = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
specs = [s.split("|") for s in sys.argv[5:]]
METHODS = ["perspective", "orthographic", "csrt", "kcf", "lk", "dis", "still"]
LABEL = {"perspective": "perspective", "orthographic": "scaled orth.", "csrt": "CSRT",
         "kcf": "KCF", "lk": "LK", "dis": "DIS", "still": "still"}
JOINTS = ["pelvis", "chest", "neck_base", "head", "right_shoulder", "right_elbow", "right_wrist",
          "left_shoulder", "left_elbow", "left_wrist", "right_hip", "right_knee", "right_ankle",
          "left_hip", "left_knee", "left_ankle"]
LIMBS = ["right_elbow", "right_wrist", "right_knee", "right_ankle",
         "left_elbow", "left_wrist", "left_knee", "left_ankle"]

def load(p): return json.load(open(p))

def images(poses):
    """frame index -> joint -> (x, y); a joint marked invalid holds its last valid position
    (as `monocap baselines` scores it)."""
    out, last = {}, {}
    for f in sorted(poses["frames"], key=lambda f: f["index"]):
        cur = {}
        for j in JOINTS:
            jj = f["joints"][j]
            if jj.get("valid", True): last[j] = tuple(jj["image"])
            cur[j] = last.get(j, tuple(jj["image"]))
        out[f["index"]] = cur
    return out

def eq19(est, truth, n=None):
    idx = [i for i in sorted(truth) if i in est and (n is None or i < n)]
    per = {j: sum(math.dist(est[i][j], truth[i][j]) for i in idx) / len(idx) for j in JOINTS}
    return {"frames": len(idx), "joints": per,
            "limb_mean_px": sum(per[j] for j in LIMBS) / len(LIMBS),
            "all_mean_px": sum(per.values()) / len(JOINTS)}

def pelvis_depth(poses, i):
    return next(f for f in poses["frames"] if f["index"] == i)["joints"]["pelvis"]["camera"][2]

renders, checks = [], []
for name, bvh, opts, label in specs:
    R = f"{work}/{name}"
    truth = load(f"{R}/truth.json")
    t = images(truth)
    iv = load(f"{R}/in_view.json")
    n_in = iv["in_view_frames"]
    base = load(f"{R}/baselines/baselines.json")
    runs = {r["name"]: r for r in base["runs"]}
    rec = {"name": name, "label": label, "motion": bvh, "synth_options": opts,
           "frames": len(t), "in_view_frames": n_in,
           # the person's image scale on the last frame in view relative to frame 0
           # (frame 0's pelvis depth over that frame's)
           "size_at_last_in_view": (pelvis_depth(truth, 0) / pelvis_depth(truth, n_in - 1)) if n_in else None,
           "person_height_px": base["person_height_px"],
           "decode_ms_per_frame": base["decode_ms_per_frame"],
           "decode_cpu_ms_per_frame": base["decode_cpu_ms_per_frame"], "methods": {}}
    for m in METHODS:
        src = (f"{R}/track_{m}/poses.json" if m in ("perspective", "orthographic")
               else f"{R}/baselines/{m}/poses.json")
        est = images(load(src))
        a, v = eq19(est, t), eq19(est, t, n_in)
        r = runs[m]
        # cross-check against the CLI's own scoring (monocap baselines, EvaluateRuns)
        for j in JOINTS:
            checks.append(abs(a["joints"][j] - r["joints"][j]["average_px"]))
        assert a["frames"] == r["frames"] == len(t), (name, m, a["frames"], r["frames"])
        mr = {"all_frames": a, "in_view": v,
              "ms_per_frame": r["ms_per_frame"], "cpu_ms_per_frame": r["cpu_ms_per_frame"],
              "limb_lost_frames": r["limb_lost_frames"], "longest_lost_limb_run": r["longest_lost_limb_run"]}
        if m in ("perspective", "orthographic"):
            ea, ev = load(f"{R}/eval_{m}.json"), load(f"{R}/eval_{m}_in_view.json")
            for e, mine in ((ea, a), (ev, v)):
                assert e["frames"] == mine["frames"], (name, m, e["frames"], mine["frames"])
                for j in JOINTS:
                    checks.append(abs(e["joints"][j]["average_pixel_error"] - mine["joints"][j]))
            mr["mpjpe_mm"] = {"all_frames": ea["mpjpe"]["mean"] * 1e3, "in_view": ev["mpjpe"]["mean"] * 1e3}
            mr["pa_mpjpe_mm"] = {"all_frames": ea["pa_mpjpe"]["mean"] * 1e3, "in_view": ev["pa_mpjpe"]["mean"] * 1e3}
            tm = load(f"{R}/track_{m}/poses.json")["metadata"]["tracking"]["summary"]
            mr["tracking_fps_wall"] = tm["tracking_fps"]
            tf = f"{R}/track_{m}.time"
            mr["process_time"] = open(tf).read().strip() if os.path.exists(tf) else None
            mr["process_cpu_ms_per_frame"] = None
            if mr["process_time"]:  # "W s wall, U s user, S s sys": decoding and set-up included
                p = mr["process_time"].split()
                mr["process_cpu_ms_per_frame"] = (float(p[3]) + float(p[6])) * 1e3 / len(t)
        rec["methods"][m] = mr
    renders.append(rec)

assert max(checks) < 1e-6, f"Eq. 19 disagrees with the CLI's by {max(checks)}"

def mean(xs):
    xs = [x for x in xs if x is not None]
    return sum(xs) / len(xs) if xs else None

summary = {}
for m in METHODS:
    s = {}
    for sel in ("all_frames", "in_view"):
        s[sel] = {"limb_mean_px": mean([r["methods"][m][sel]["limb_mean_px"] for r in renders]),
                  "all_mean_px": mean([r["methods"][m][sel]["all_mean_px"] for r in renders]),
                  "joints": {j: mean([r["methods"][m][sel]["joints"][j] for r in renders]) for j in JOINTS}}
    s["ms_per_frame"] = mean([r["methods"][m]["ms_per_frame"] for r in renders])
    s["cpu_ms_per_frame"] = mean([r["methods"][m]["cpu_ms_per_frame"] for r in renders])
    if m in ("perspective", "orthographic"):
        s["process_cpu_ms_per_frame"] = mean([r["methods"][m]["process_cpu_ms_per_frame"] for r in renders])
    if m in ("perspective", "orthographic"):
        for k in ("mpjpe_mm", "pa_mpjpe_mm"):
            s[k] = {sel: mean([r["methods"][m][k][sel] for r in renders]) for sel in ("all_frames", "in_view")}
    summary[m] = s

cli = open(f"{work}/cli.txt").read().split("\n")
out = {"title": "Table 3 on the mocap renders (issue 4)",
       "date_utc": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M"),
       "commit": commit, "cli": cli[0], "cli_version": cli[1] if len(cli) > 1 else "",
       "cli_commit": (cli[2] if len(cli) > 2 else "") or None,
       "command": command.strip(),
       "run_seconds": seconds, "machine": platform.processor() or platform.machine(),
       "definitions": {
           "eq19": "mean over frames of the image distance between a joint and its truth, px",
           "limb_mean_px": "mean of Eq. 19 over elbows, wrists, knees, ankles",
           "all_mean_px": "mean of Eq. 19 over the 16 joints",
           "in_view": "frames before the first frame in which a true joint projects outside [0, W] x [0, H]",
           "mean_over_renders": "each render weighs the same",
           "mpjpe_mm": "monocap eval: estimate scaled to the truth's summed segment lengths, pelvis aligned, mean over joints and frames",
           "pa_mpjpe_mm": "monocap eval: after a similarity (Umeyama) alignment per frame",
           "ms_per_frame": "16 joints' update per frame, decoding excluded, wall clock; trackers: 1000 / tracking_fps",
           "cpu_ms_per_frame": "the baselines' tracking thread CPU time per frame (not reported for monocap track)",
           "process_cpu_ms_per_frame": "monocap track only: the process's user + system time over the video's frames (decoding, set-up and writing included)"},
       "renders": renders, "mean_over_renders": summary}
json.dump(out, open(f"{work}/table3.json", "w"), indent=1)

def f1(x): return "–" if x is None else f"{x:.1f}"
def f2(x): return "–" if x is None else f"{x:.2f}"
L = []
L.append("# Table 3 on the mocap renders (issue 4)\n")
L.append(f"Generated by `{command.strip()}` on {out['date_utc']} UTC, repository at {commit}, CLI `{out['cli']}` "
         f"({out['cli_version']}" + (f", built at {out['cli_commit']}" if out['cli_commit'] else "") + f"); {seconds} s for the runs. Six renders of `../shared/data/mocap` by `monocap synth` "
         "(640×480, f = 850 px, 3.5 m, 30 lead-in frames from the initialisation pose), "
         "tracked from frame 0's exact joints (`init.json`). Eq. 19: the mean over frames of a joint's image "
         "error, px. *limbs*: its mean over elbows, wrists, knees and ankles; *all*: over the 16 joints. "
         "*in view*: the frames before the first frame in which a true joint projects outside the image "
         "([0, W] × [0, H], as docs/tracking.md §4). "
         "The mean row weighs each render the same.\n")
hdr = "| render | frames | in view | " + " | ".join(LABEL[m] for m in METHODS) + " |"
sep = "|---|---:|---:|" + "---:|" * len(METHODS)
for sel, selname in (("all_frames", "every frame"), ("in_view", "frames in view")):
    for key, keyname in (("limb_mean_px", "limb joints (elbows, wrists, knees, ankles)"), ("all_mean_px", "all 16 joints")):
        L.append(f"\n## Eq. 19, mean over {keyname}, {selname}, px\n")
        L.append(hdr); L.append(sep)
        for r in renders:
            vals = [r["methods"][m][sel][key] for m in METHODS]
            best = min(vals)
            cells = [(f"**{f1(v)}**" if v == best else f1(v)) for v in vals]
            L.append(f"| {r['label']} | {r['frames']} | {r['in_view_frames']} | " + " | ".join(cells) + " |")
        vals = [summary[m][sel][key] for m in METHODS]
        best = min(vals)
        cells = [(f"**{f1(v)}**" if v == best else f1(v)) for v in vals]
        L.append(f"| **mean of the six** | {sum(r['frames'] for r in renders)} | {sum(r['in_view_frames'] for r in renders)} | " + " | ".join(cells) + " |")
L.append("\n(bold: the best method of the row)\n")
L.append("\n## Per joint, Eq. 19 averaged over the six renders, px (every frame / frames in view)\n")
L.append("| joint | " + " | ".join(LABEL[m] for m in METHODS) + " |")
L.append("|---|" + "---:|" * len(METHODS))
for j in JOINTS:
    L.append(f"| {j.replace('_', ' ')} | " + " | ".join(
        f"{f1(summary[m]['all_frames']['joints'][j])} / {f1(summary[m]['in_view']['joints'][j])}" for m in METHODS) + " |")
L.append("\n## 3D error of the two projection models, mm (`monocap eval`)\n")
L.append("MPJPE: the estimate scaled to the truth's summed segment lengths, pelvis on pelvis; PA-MPJPE: after a "
         "similarity alignment per frame. Every frame / frames in view.\n")
L.append("| render | MPJPE perspective | MPJPE scaled orth. | PA-MPJPE perspective | PA-MPJPE scaled orth. |")
L.append("|---|---:|---:|---:|---:|")
def pair(d): return f"{d['all_frames']:.0f} / {d['in_view']:.0f}"
for r in renders:
    p, o = r["methods"]["perspective"], r["methods"]["orthographic"]
    L.append(f"| {r['label']} | {pair(p['mpjpe_mm'])} | {pair(o['mpjpe_mm'])} | {pair(p['pa_mpjpe_mm'])} | {pair(o['pa_mpjpe_mm'])} |")
p, o = summary["perspective"], summary["orthographic"]
L.append(f"| **mean of the six** | {pair(p['mpjpe_mm'])} | {pair(o['mpjpe_mm'])} | {pair(p['pa_mpjpe_mm'])} | {pair(o['pa_mpjpe_mm'])} |")
L.append("\n## Time per frame, ms (16 joints, decoding excluded, one core)\n")
L.append("Baselines: wall clock / the tracking thread's CPU time, per frame, decoding excluded. `monocap track`: "
         "wall clock (1000 / its `tracking_fps`, decoding excluded) / the whole process's CPU time per frame "
         "(decoding, set-up and writing *included*). Every run pinned to one core (`taskset`) of a shared "
         "2-core machine under load: upper bounds.\n")
L.append("| render | decode | " + " | ".join(LABEL[m] for m in METHODS) + " |")
L.append("|---|---:|" + "---:|" * len(METHODS))
def tcell(d):
    if d.get("process_cpu_ms_per_frame") is not None:
        return f"{f2(d['ms_per_frame'])} / {f2(d['process_cpu_ms_per_frame'])}"
    if d["cpu_ms_per_frame"] is None: return f2(d["ms_per_frame"])
    return f"{f2(d['ms_per_frame'])} / {f2(d['cpu_ms_per_frame'])}"
for r in renders:
    L.append(f"| {r['label']} | {f2(r['decode_ms_per_frame'])} | " + " | ".join(tcell(r["methods"][m]) for m in METHODS) + " |")
L.append(f"| **mean of the six** | {f2(mean([r['decode_ms_per_frame'] for r in renders]))} | " + " | ".join(tcell(summary[m]) for m in METHODS) + " |")
L.append("\n## The renders\n")
L.append("| render | `monocap synth` | frames | in view | scale on the last frame in view (frame 0 = 1) | person height in frame 0, px |")
L.append("|---|---|---:|---:|---:|---:|")
for r in renders:
    L.append(f"| {r['label']} | `{r['motion']} {r['synth_options']}` | {r['frames']} | {r['in_view_frames']} | "
             f"{r['size_at_last_in_view']:.2f}× | {r['person_height_px']:.0f} |")
open(f"{work}/table3.md", "w").write("\n".join(L) + "\n")
print("\n".join(L))
EOF

mkdir -p "$RESULTS_DIR"
cp "$WORK/table3.md" "$WORK/table3.json" "$RESULTS_DIR/"
log "wrote $RESULTS_DIR/table3.md and table3.json ($(($(date +%s) - T0)) s in all)"
