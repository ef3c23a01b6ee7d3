#!/usr/bin/env bash
# bench/live_latency.sh: live mode's latency per frame, from when a frame's path is read to when
# its pose is printed. KITTI 07 frames 0, 10, ..., 150 fed on stdin one per second (as the 1 Hz
# camera would), the calibrated camera, the mean speed; prints matchloc's own summary line
# (median and max latency) and keeps OUT/ in WORK/.
#
# usage: bench/live_latency.sh [--matcher NAME] [--work DIR]   (MATCHLOC: the binary to time)
set -euo pipefail
cd "$(dirname "$0")/.."
MATCHLOC=${MATCHLOC:-$PWD/build/bin/matchloc}
matcher=sift
work=$(mktemp -d)
while [[ $# -gt 0 ]]; do
  case $1 in
    --matcher) matcher=$2; shift 2 ;;
    --work) work=$2; shift 2 ;;
    *) echo "bench/live_latency.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
kitti=${MATCHLOC_SHARED:-../shared}/data/kitti/sequences/07
if [[ ! -f $kitti/times.txt ]]; then
  echo "bench/live_latency.sh: $kitti/times.txt is missing (KITTI 07 from ../shared)" >&2
  exit 2
fi
mapfile -t stamps < "$kitti/times.txt"
for k in $(seq 0 10 150); do
  printf '%s/image_0/%06d.png %s\n' "$kitti" "$k" "${stamps[$k]}"
  sleep 1
done | "$MATCHLOC" run --stdin --matcher "$matcher" -q --speed 6.08 \
  --camera 707.0912,707.0912,601.8873,183.1104 -o "$work/live" 2>&1 >/dev/null | tail -n 1
echo "matcher $matcher, $(nproc) cores; outputs in $work/live"
