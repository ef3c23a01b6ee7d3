#!/usr/bin/env bash
# Installs the Debian 12 packages matchloc needs that are missing; does nothing when all are there.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libopencv-dev libeigen3-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  # SHA-256 of the weights a run used (OUT/config.json).
  libssl-dev
  # EXIF DateTimeOriginal and the 35 mm focal length of a plain folder of photos (src/io/exif.cc).
  libexif-dev
  # The learned matchers and flow (src/deep) run on LibTorch, which falls back to the reference
  # BLAS (~3.6 GFLOP/s) without OpenBLAS (~95 GFLOP/s with).
  libtorch-dev libopenblas0-pthread
  # tools/convert_weights.py turns official .pth/.ckpt checkpoints into safetensors.
  python3-torch python3-numpy
  # Bundle adjustment (src/ba/window_ba.cc; optional at build time, as LibTorch is).
  libceres-dev
  # The Python module (src/python), built for Debian's python3.
  pybind11-dev python3-dev
  # fuzz/run.sh (.ci/run): clang with libFuzzer and the sanitizers' runtimes.
  clang libclang-rt-14-dev
)

missing=()
for pkg in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages are installed"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install ${missing[*]}" >&2; exit 2; }
  sudo="sudo"
fi
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
