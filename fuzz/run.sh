#!/usr/bin/env bash
# Builds the readers' fuzz targets with clang, AddressSanitizer and UndefinedBehaviorSanitizer
# into build-fuzz and runs each for SECONDS (default 60) from its seed corpus fuzz/corpus/NAME,
# with its dictionary fuzz/dict/NAME.dict where there is one.
# `fuzz/run.sh [SECONDS [NAME...]]` runs only the named targets (trajectory, camera_json, ...).
# New inputs go to build-fuzz/corpus/NAME, a crashing one to build-fuzz/crashes/; the script
# fails when any target crashes, after running the others.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift $(( $# > 0 ? 1 : 0 ))
all=(trajectory camera_json frames_csv tum_rgb kitti aisg_csv safetensors flo)
if (($#)); then targets=("$@"); else targets=("${all[@]}"); fi
dir=build-fuzz

cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DMATCHLOC_BUILD_FUZZERS=ON -DMATCHLOC_SANITIZE=address,undefined -DMATCHLOC_BUILD_TESTS=OFF \
  -DMATCHLOC_BUILD_BENCHMARKS=OFF -DMATCHLOC_WITH_TORCH=OFF >/dev/null
cmake --build "$dir" -j"$(nproc)" --target "${targets[@]/#/fuzz_}"

# Each input goes through a file (the readers take paths): on tmpfs that costs microseconds, on
# a disk it can cost more than the reading.
if [[ -z ${TMPDIR:-} && -d /dev/shm && -w /dev/shm ]]; then export TMPDIR=/dev/shm; fi
failed=()
mkdir -p "$dir/crashes" "$dir/logs"
for name in "${targets[@]}"; do
  corpus="$dir/corpus/$name"
  log="$dir/logs/$name.log"
  mkdir -p "$corpus"
  dict=()
  [[ -f fuzz/dict/$name.dict ]] && dict=(-dict="fuzz/dict/$name.dict")
  echo "fuzz_$name: ${seconds} s"
  if ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$dir/fuzz/fuzz_$name" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -artifact_prefix="$dir/crashes/$name-" -print_final_stats=1 "${dict[@]}" \
    "$corpus" "fuzz/corpus/$name" >"$log" 2>&1; then
    grep -E '^Done|^stat::(new_units_added|peak_rss_mb)' "$log" | sed 's/^/  /' || true
  else
    echo "  CRASHED (log: $log):"
    grep -E -A12 -m1 'ERROR:|runtime error|Fuzzer: ' "$log" | sed 's/^/  /' || true
    grep -E 'Test unit written' "$log" | sed 's/^/  /' || true
    failed+=("$name")
  fi
done
if ((${#failed[@]})); then
  echo "fuzz/run.sh: crashes in ${failed[*]}" >&2
  exit 1
fi
echo "fuzz/run.sh: ${#targets[@]} targets ran ${seconds} s each without a crash"
