#!/usr/bin/env bash
# Installs every Debian package rdea needs to build, test (clang for the sanitizer and fuzz
# builds), plot, run under MPI and build the Python module (pybind11; pandas and OpenTURNS for its
# frames and examples).
# Idempotent and quiet: packages already present are not touched; run as root (or via sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config procps
  libeigen3-dev libgsl-dev libhdf5-dev hdf5-tools nlohmann-json3-dev libcli11-dev zlib1g-dev
  doctest-dev libbenchmark-dev libfftw3-dev libsundials-dev libopenmpi-dev openmpi-bin
  python3 python3-numpy python3-h5py python3-matplotlib
  python3-dev pybind11-dev python3-pandas python3-openturns
  clang libclang-rt-14-dev libomp-14-dev libnlopt-cxx-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi

sudo=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "setup.sh: run as root to install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
echo "setup.sh: installing ${#missing[@]} Debian packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup.sh: done"
