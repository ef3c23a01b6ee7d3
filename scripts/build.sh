#!/usr/bin/env bash
# Configures and builds matchloc: build/ in Release by default; `scripts/build.sh DIR TYPE [cmake args]`
# builds another tree (the sanitizer run of .ci/run uses build-asan Debug).
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build}
type=${2:-Release}
shift $(( $# > 2 ? 2 : $# ))
cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE="$type" "$@" >/dev/null
cmake --build "$dir" -j"$(nproc)"
