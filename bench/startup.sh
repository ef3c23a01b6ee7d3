#!/usr/bin/env bash
# Start-up time of the matchloc program (not a test: timings depend on the machine and its load).
#   bench/startup.sh [MATCHLOC] [RUNS]      (default build/bin/matchloc, 10 runs each)
# Times --help, eval of a 3-pose trajectory, a 2-frame run of each classical matcher and, where
# ../shared holds KITTI 07, a 16-frame 1 Hz sift run (frames 0, 10, ..., 150 of the sequence,
# linked into a KITTI layout of their own). With hyperfine installed (apt install hyperfine) it
# does the timing; else each command runs RUNS times and min / median wall and CPU (user + system)
# times are printed: on a shared machine the CPU time is the steadier number.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$(realpath "${1:-build/bin/matchloc}")
runs=${2:-10}
shared=${MATCHLOC_SHARED:-../shared}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The first `count` frames of KITTI 07, in the KITTI layout, under $tmp/$name.
kitti_prefix() {
  local name=$1 count=$2 seq=$shared/data/kitti/sequences/07
  local dir=$tmp/$name/sequences/07
  mkdir -p "$dir/image_0" "$tmp/$name/poses"
  cp "$seq/calib.txt" "$seq/times.txt" "$dir/"
  [ -f "$shared/data/kitti/poses/07.txt" ] && ln -s "$(realpath "$shared/data/kitti/poses/07.txt")" "$tmp/$name/poses/"
  for ((i = 0; i < count; i++)); do
    local f
    f=$(printf %06d.png "$i")
    ln -s "$(realpath "$seq/image_0/$f")" "$dir/image_0/$f"
  done
  echo "$dir"
}

time_it() {
  local label=$1
  shift
  if command -v hyperfine >/dev/null; then
    hyperfine -N --warmup 1 --runs "$runs" --command-name "$label" -- "$*" 2>/dev/null |
      grep -E "Time|Range" | sed "s/^/  /"
    echo "$label"
    return
  fi
  "$@" >/dev/null 2>&1 || true  # warm the page cache
  local walls=() cpus=()
  for ((r = 0; r < runs; r++)); do
    # wall seconds, user + system CPU seconds (less sensitive to a busy machine)
    local wall user sys
    /usr/bin/time -o "$tmp/time" -f "%e %U %S" "$@" >/dev/null 2>&1 || true
    read -r wall user sys < <(tail -1 "$tmp/time")
    walls+=("$(awk -v w="$wall" 'BEGIN { printf "%d", w * 1000 }')")
    cpus+=("$(awk -v u="$user" -v s="$sys" 'BEGIN { printf "%d", (u + s) * 1000 }')")
  done
  local w c
  w=($(printf '%s\n' "${walls[@]}" | sort -n))
  c=($(printf '%s\n' "${cpus[@]}" | sort -n))
  printf '%-26s wall min %5d median %5d ms   cpu min %5d median %5d ms   (%d runs)\n' "$label" \
    "${w[0]}" "${w[$((runs / 2))]}" "${c[0]}" "${c[$((runs / 2))]}" "$runs"
}

printf '0 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n' >"$tmp/gt.txt"
echo "$bin"
time_it "--help" "$bin" --help
time_it "eval" "$bin" eval --gt "$tmp/gt.txt" --pred "$tmp/gt.txt"
if [ -d "$shared/data/kitti/sequences/07/image_0" ]; then
  two=$(kitti_prefix kitti2 11)
  for matcher in sift orb akaze dis; do
    time_it "run 2 frames $matcher" "$bin" run "$two" --every 10 --matcher "$matcher" -q -o "$tmp/out"
  done
  sixteen=$(kitti_prefix kitti16 151)
  time_it "run 16 frames 1 Hz sift" "$bin" run "$sixteen" --every 10 -q -o "$tmp/out"
else
  echo "no KITTI 07 under $shared/data/kitti: the runs are skipped"
fi
