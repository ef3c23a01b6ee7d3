#!/usr/bin/env bash
# bench/table1.sh: the paper's Table 1 on held-out data, in one run, with the challenge metric
# (R_r rad, R_t m; pair-weighted means). Trains each row's refiner with `matchloc train` and runs
# it with `matchloc run --refiner`; everything lands in WORK/ and is reused when it is there
# (delete WORK/models/ROW to retrain a row; the features cache is shared by all rows).
#
#   Train:    matchloc synth --seed S --frames 120, S = 1..8, and KITTI 07 frames 0-99 (pairs
#             i -> i+k and i -> i+2k for k = 5, 10, 15, in every phase: 0.5 to 3 s apart).
#   Held out: KITTI 07 frames 100-159 at 1 Hz (the ten phases, 50 pairs i -> i+10) and
#             synthetic seeds 1000-1002 (120 frames).
#
# usage: bench/table1.sh [--preset quick|full|smoke] [--rows all|both] [--work DIR]
#                        [--ensemble K] [--synth-frames N] [--epochs N]
# (--epochs: of the second-stage-only rows, to fit them in less time; "both" keeps the preset's)
# rows: stage 1 (10 m); stage 1 with the training data's mean speed; second stage only; + aug;
#       ensemble; ensemble + aug (each alone, and with stage 1's measured rotation and direction
#       kept); both stages (stage 1 at the mean speed + the refiner, aug; both --refiner-use);
#       stage 1 with the road's scale (auto, the mean speed as its fallback), alone and refined.
set -euo pipefail
cd "$(dirname "$0")/.."
MATCHLOC=${MATCHLOC:-$PWD/build/bin/matchloc}
SHARED=${SHARED:-$PWD/../shared}
KITTI=$SHARED/data/kitti
preset=quick rows=all work=bench-table1 ensemble=3 synth_frames=120 epochs=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --preset) preset=$2; shift 2 ;;
    --rows) rows=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    --ensemble) ensemble=$2; shift 2 ;;
    --synth-frames) synth_frames=$2; shift 2 ;;
    --epochs) epochs=(--epochs "$2"); shift 2 ;;
    *) echo "table1.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[[ -x $MATCHLOC ]] || { echo "table1.sh: $MATCHLOC is missing: build first" >&2; exit 2; }
[[ -d $KITTI ]] || { echo "table1.sh: $KITTI is missing" >&2; exit 2; }
mkdir -p "$work"
log() { echo "[$(date +%H:%M:%S)] $*" >&2; }

for s in 1 2 3 4 5 6 7 8 1000 1001 1002; do
  [[ -f $work/synth-$s/frames.csv ]] ||
    { log "rendering seed $s"; "$MATCHLOC" synth --seed "$s" --frames "$synth_frames" -q --out "$work/synth-$s"; }
done
train_inputs=()
for s in 1 2 3 4 5 6 7 8; do train_inputs+=(--train "$work/synth-$s"); done
for every in 5 10 15; do train_inputs+=(--train "$KITTI@frames=0:100@every=$every"); done

train() {  # train ROW [flags]: WORK/models/ROW, timed into WORK/models/ROW.seconds
  local row=$1; shift
  [[ -f $work/models/$row/refiner.json ]] && return
  log "training $row ($preset $*)"
  local start=$SECONDS
  "$MATCHLOC" train "${train_inputs[@]}" --preset "$preset" --cache "$work/cache" \
    -o "$work/models/$row" "$@"
  echo $((SECONDS - start)) > "$work/models/$row.seconds"
}

# evaluate ROW [run flags]: every held-out run of the row into WORK/runs/ROW/... (KITTI's runs
# also with the flags in kitti_flags)
kitti_flags=()
evaluate() {
  local row=$1; shift
  for phase in 0 1 2 3 4 5 6 7 8 9; do
    local out=$work/runs/$row/kitti-$phase
    [[ -f $out/metrics.json ]] ||
      "$MATCHLOC" run "$KITTI" --frames 100:160 --every 10 --phase "$phase" -q -o "$out" \
        "${kitti_flags[@]}" "$@" >/dev/null
  done
  for s in 1000 1001 1002; do
    local out=$work/runs/$row/synth-$s
    [[ -f $out/metrics.json ]] || "$MATCHLOC" run "$work/synth-$s" -q -o "$out" "$@" >/dev/null
  done
}

declare -a row_names
if [[ $rows == all ]]; then
  train second-only --second-stage-only --no-augment "${epochs[@]}"
  train second-aug --second-stage-only "${epochs[@]}"
  train second-ensemble --second-stage-only --no-augment --ensemble "$ensemble" "${epochs[@]}"
  train second-ensemble-aug --second-stage-only --ensemble "$ensemble" "${epochs[@]}"
fi
train both
speed=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["training"]["mean_speed_mps"])' \
  "$work/models/both/refiner.json")
log "evaluating (training mean speed $speed m/s)"
evaluate stage1-10m --scale-source const --scale 10
evaluate stage1-speed --speed "$speed"
row_names=(stage1-10m stage1-speed)
if [[ $rows == all ]]; then
  # The network alone replaces the whole pose (the paper's rows); also with stage 1's measured
  # rotation and direction kept (--refiner-use magnitude).
  for row in second-only second-aug second-ensemble second-ensemble-aug; do
    evaluate "$row" --refiner "$work/models/$row" --refiner-use pose
    evaluate "$row-magnitude" --refiner "$work/models/$row" --refiner-use magnitude
    row_names+=("$row" "$row-magnitude")
  done
fi
evaluate both-pose --refiner "$work/models/both" --refiner-use pose
evaluate both --refiner "$work/models/both" --refiner-use length
row_names+=(both-pose both)

# Stage 1 with the road's scale (--scale-source auto; KITTI's camera 1.65 m above the road, the
# synthetic sequences' in their camera.json), the mean speed where no road plane reaches, alone
# and refined by a model trained on that stage 1.
ground_inputs=()
for s in 1 2 3 4 5 6 7 8; do ground_inputs+=(--train "$work/synth-$s"); done
for every in 5 10 15; do ground_inputs+=(--train "$KITTI@frames=0:100@every=$every@camera-height=1.65"); done
train_inputs=("${ground_inputs[@]}")
train both-ground --scale-source auto --speed "$speed"
kitti_flags=(--camera-height 1.65)
evaluate stage1-ground --scale-source auto --speed "$speed"
evaluate both-ground --refiner "$work/models/both-ground" --refiner-use length
kitti_flags=()
row_names+=(stage1-ground both-ground)

python3 - "$work" "$speed" "${row_names[@]}" <<'PY'
import json, os, sys
work, speed, rows = sys.argv[1], float(sys.argv[2]), sys.argv[3:]
labels = {"stage1-10m": "stage 1, 10 m", "stage1-speed": f"stage 1, {speed:.2f} m/s x dt",
          "second-only": "second stage only", "second-aug": "+ augmentations",
          "second-ensemble": "ensemble", "second-ensemble-aug": "ensemble + augmentations",
          "both-pose": "both stages (--refiner-use pose)",
          "both": "both stages (--refiner-use length)",
          "stage1-ground": f"stage 1, the road's scale, else {speed:.2f} m/s x dt",
          "both-ground": "both stages over it (--refiner-use length)"}
for row in ["second-only", "second-aug", "second-ensemble", "second-ensemble-aug"]:
    labels[row + "-magnitude"] = labels[row] + ", stage 1's R and direction kept"
def mean(row, prefix):
    n = r = t = 0.0
    base = os.path.join(work, "runs", row)
    for run in sorted(os.listdir(base)):
        if not run.startswith(prefix): continue
        for traj in json.load(open(os.path.join(base, run, "metrics.json")))["trajectories"]:
            c = traj["challenge"]; n += c["pairs"]; r += c["pairs"] * c["rotation_rad"]
            t += c["pairs"] * c["translation_m"]
    return r / n, t / n, int(n)
print("| row | KITTI 100-159 R_r (rad) | KITTI R_t (m) | synth 1000-1002 R_r (rad) | synth R_t (m) | training (s) |")
print("|---|---|---|---|---|---|")
for row in rows:
    kr, kt, kn = mean(row, "kitti-"); sr, st, sn = mean(row, "synth-")
    secs = os.path.join(work, "models", row.replace("-magnitude", "").replace("-pose", "") + ".seconds")
    secs = open(secs).read().strip() if os.path.exists(secs) else "-"
    print(f"| {labels[row]} | {kr:.5f} | {kt:.3f} | {sr:.4f} | {st:.3f} | {secs} |")
print(f"\n({kn} KITTI pairs, {sn} synthetic pairs)")
PY
