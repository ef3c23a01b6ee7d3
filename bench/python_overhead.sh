#!/usr/bin/env bash
# bench/python_overhead.sh: what the Python module costs over the CLI on the same run: KITTI 07
# frames 0-159, every EVERY-th (10: at 1 Hz, 16 frames; sift, the mean speed), `matchloc run`
# against `matchloc.run(...)` from Debian's python3, each REPEATS times in turn; prints the median
# wall times and their ratio. Python twice: a fresh interpreter per run (its start, NumPy's
# import and the module's load included; also less the bare interpreter's own start,
# `python3 -c pass`, which any Python user pays before matchloc does anything), and the call
# alone in a session that has imported both, as a user's has (the CLI's wall time includes its
# own libraries' load).
#
# usage: bench/python_overhead.sh [BUILD_DIR] [REPEATS] [EVERY]   (default: build 3 10)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
repeats=${2:-3}
every=${3:-10}
kitti=${MATCHLOC_SHARED:-../shared}/data/kitti/sequences/07
for need in "$build/bin/matchloc" "$kitti/times.txt"; do
  [[ -e $need ]] || { echo "bench/python_overhead.sh: $need is missing" >&2; exit 2; }
done
ls "$build"/python/matchloc*.so > /dev/null 2>&1 ||
  { echo "bench/python_overhead.sh: no Python module in $build/python" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
seconds() {
  local start=$EPOCHREALTIME
  "$@" > /dev/null 2>&1
  awk -v a="$start" -v b="$EPOCHREALTIME" 'BEGIN { printf "%.3f", b - a }'
}
cli=() python=() session=() bare=()
for ((i = 0; i < repeats; i++)); do
  cli+=("$(seconds "$build/bin/matchloc" run "$kitti" --every "$every" --speed 6.08 -q -o "$work/cli")")
  python+=("$(seconds env PYTHONPATH="$build/python" /usr/bin/python3 -c \
    "import matchloc; matchloc.run('$kitti', '$work/py', every=$every, speed=6.08)")")
  bare+=("$(seconds /usr/bin/python3 -c pass)")
  session+=("$(PYTHONPATH="$build/python" /usr/bin/python3 -c "
import time, numpy, matchloc
start = time.perf_counter()
matchloc.run('$kitti', '$work/session', every=$every, speed=6.08)
print(f'{time.perf_counter() - start:.3f}')")")
done
median() { printf '%s\n' "$@" | sort -g | sed -n "$(( ($# + 1) / 2 ))p"; }
c=$(median "${cli[@]}") p=$(median "${python[@]}") q=$(median "${session[@]}")
b=$(median "${bare[@]}")
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.4f", a / b }'; }
net=$(awk -v a="$p" -v b="$b" 'BEGIN { printf "%.3f", a - b }')
echo "KITTI 07 every $every, sift, $(nproc) cores, median of $repeats: CLI ${c} s;" \
  "Python, fresh interpreter ${p} s (Python / CLI = $(ratio "$p" "$c"));" \
  "less the bare interpreter's start (${b} s) ${net} s (Python / CLI = $(ratio "$net" "$c"));" \
  "matchloc.run in a session ${q} s (Python / CLI = $(ratio "$q" "$c"))"
