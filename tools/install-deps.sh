#!/usr/bin/env bash
# Installs what sdfcloth needs to build and test, from Debian 12's archive only.
# Skips apt entirely when everything is already there (fast reruns).
set -euo pipefail
PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libopenvdb-dev libnanovdb-dev libtbb-dev libboost-iostreams-dev libeigen3-dev
  libassimp-dev libxxhash-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev
  python3 python3-numpy python3-matplotlib
  python3-dev pybind11-dev python3-pytest python3-openvdb
  clang-14 libclang-rt-14-dev dpkg-dev  # tools/test.sh --all: ASan/UBSan + libFuzzer; apt-get source (TSan TBB)
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
