#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Installs what the project needs from Debian 12's apt, and nothing else. Idempotent: exits at once when
# everything is already there. Run as root (or with sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config git
  colmap                                  # SfM, undistortion and stereo_fusion (the real binary, CPU)
  libtorch-dev libopenblas0-pthread       # LibTorch 1.13 CPU; OpenBLAS instead of the ATLAS fallback (3x)
  libjemalloc2                            # allocator for long training runs (docs/training.md: 3x faster steps)
  libopencv-dev libeigen3-dev libceres-dev libboost-program-options-dev libgtest-dev libnanoflann-dev
  libssl-dev                              # SHA-256 of the weights (colmap_pointmvsnet --version)
  sqlite3                                 # reads the image ids of COLMAP's database (triangulate_known_poses)
  python3-skimage opencv-doc plasma-workspace-wallpapers mate-backgrounds   # photographs: renderer textures
  xvfb                                    # headless display for COLMAP's Qt parts
  slurm-wlm munge                         # tests/slurm: a one-node Slurm cluster on localhost (scripts/slurm/)
  clang libclang-rt-14-dev                # libFuzzer and sanitizers for the fuzz targets of the readers (tests/fuzz)
  clang-format                            # the code's one format (.clang-format), checked by tests/format_check.sh
  time                                    # GNU time: wall time and peak memory of each run of benchmark_stereo
)

missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "All dependencies are installed."
  exit 0
fi
echo "Installing: ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
