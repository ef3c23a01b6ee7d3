#!/usr/bin/env bash
# bench/kitti_phases.sh: KITTI 07 at 1 Hz over its ten phases (--every 10 --phase 0..9, 150
# pairs), each a run with the given flags, then the challenge metric (pair-weighted means of R_r
# rad and R_t m), the mean APE Sim(3) rmse (m) and the mean time a pair took in the stages
# after the two-view estimate (ms; scale, bundle adjustment).
#
# usage: bench/kitti_phases.sh WORK [run flags...]   e.g.
#   bench/kitti_phases.sh /tmp/ba --matcher sift --camera-height 1.65 --scale-source auto --ba window
set -euo pipefail
cd "$(dirname "$0")/.."
MATCHLOC=${MATCHLOC:-$PWD/build/bin/matchloc}
SHARED=${SHARED:-$PWD/../shared}
[[ $# -ge 1 ]] || { echo "usage: bench/kitti_phases.sh WORK [run flags...]" >&2; exit 2; }
work=$1; shift
[[ -x $MATCHLOC ]] || { echo "kitti_phases.sh: $MATCHLOC is missing: build first" >&2; exit 2; }
kitti=$SHARED/data/kitti/sequences/07
[[ -d $kitti ]] || { echo "kitti_phases.sh: $kitti is missing" >&2; exit 2; }
for phase in 0 1 2 3 4 5 6 7 8 9; do
  "$MATCHLOC" run "$kitti" --every 10 --phase "$phase" -q -o "$work/phase-$phase" "$@" >/dev/null
done
python3 - "$work" <<'PY'
import json, sys
work = sys.argv[1]
pairs = rr = rt = ape = stages = 0.0
for phase in range(10):
    m = json.load(open(f"{work}/phase-{phase}/metrics.json"))["trajectories"][0]
    n = m["challenge"]["pairs"]
    pairs += n
    rr += m["challenge"]["rotation_rad"] * n
    rt += m["challenge"]["translation_m"] * n
    ape += m["ape"]["sim3"]["translation_m"]["rmse"] / 10
    report = json.load(open(f"{work}/phase-{phase}/report.json"))
    stages += sum(p["ms"]["stages"] for p in report["sequences"][0]["pairs"])
print(f"pairs {pairs:.0f}  R_r {rr / pairs:.5f} rad  R_t {rt / pairs:.3f} m  "
      f"APE Sim(3) rmse {ape:.3f} m  stages {stages / pairs:.1f} ms/pair")
PY
