#!/usr/bin/env bash
# Installs the Debian 12 packages Colored Architecture needs (as root, idempotent) and builds
# it in Release into ./build. Extra CMake options may follow, e.g. ./setup.sh -DCA_WERROR=ON
set -euo pipefail
cd "$(dirname "$0")"

packages=(
  build-essential cmake ninja-build pkg-config git
  libopenmpi-dev openmpi-bin
  libembree-dev
  libhdf5-openmpi-dev hdf5-tools
  libglm-dev libglfw3-dev libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri
  libimgui-dev libstb-dev
  nlohmann-json3-dev libcli11-dev libtinygltf-dev
  libgtest-dev
  liblcms2-dev libcairo2-dev
  libopenexr-dev
  libopencv-dev
  libifcplusplus-dev libboost-dev
  xvfb xauth
  slurm-wlm munge
  python3
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  if [[ $(id -u) -ne 0 ]]; then
    echo "setup.sh: these packages are missing and installing them needs root: ${missing[*]}" >&2
    exit 1
  fi
  echo "setup.sh: installing ${missing[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build --parallel "$(nproc)"
