#!/usr/bin/env bash
# Installs ite's build and test dependencies from Debian's archive (Debian 12).
# Idempotent: installs only what is missing and is quiet when everything is there.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libode-dev libeigen3-dev libcli11-dev nlohmann-json3-dev libfmt-dev libtomlplusplus-dev
  libgtest-dev libgmock-dev googletest libbenchmark-dev
  zlib1g-dev libopenmpi-dev openmpi-bin
  libmujoco-dev libqhull-dev libgl-dev libopengl-dev libosmesa6-dev ffmpeg python3 python3-matplotlib python3-numpy
  pybind11-dev python3-dev python3-pytest python3-pandas
  clang libclang-rt-14-dev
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

echo "install_deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
