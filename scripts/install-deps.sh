#!/usr/bin/env bash
# Installs the Debian 12 packages beamrad needs. Idempotent: when every package
# is already present it only runs dpkg-query and exits (well under a second).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config python3
  libembree-dev libtbb-dev          # exact visibility (Embree 3) and parallelism
  libcgal-dev libgmp-dev libmpfr-dev # constrained Delaunay meshing of polygons
  libvtk9-dev                        # .vtp output and `beamrad view`
  libopenmesh-dev                    # PLY/OFF input and PLY output
  libglm-dev libtinyobjloader-dev libcli11-dev nlohmann-json3-dev libstb-dev
  libgtest-dev libbenchmark-dev
  clang-format                       # the format check of CI (scripts/check_format.sh)
  xvfb xauth                         # offscreen VTK rendering in tests
  chromium                           # the HTML report opened headless by a test
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "beamrad: installing ${#missing[@]} missing package(s): ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
