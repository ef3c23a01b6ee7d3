#!/usr/bin/env bash
# Builds Release (if needed) and runs the whole test suite. Tests that need ../shared skip with a
# one-line message where it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:-build}
type=${2:-Release}
scripts/build.sh "$dir" "$type" "${@:3}"
ctest --test-dir "$dir" --output-on-failure -j"$(nproc)"
