#!/usr/bin/env bash
# Installs the Debian 12 packages granshock needs, only those missing. Needs root (or sudo).
set -euo pipefail
PKGS=(build-essential cmake ninja-build pkg-config git
      libtomlplusplus-dev libcli11-dev libhdf5-dev libfmt-dev nlohmann-json3-dev
      libgtest-dev libgmock-dev libbenchmark-dev hdf5-tools
      libtiff-dev libpng-dev libopenmpi-dev openmpi-bin clang libclang-rt-14-dev clang-format clang-tidy
      petsc-dev python3-numpy python3-h5py python3-matplotlib
      pybind11-dev python3-dev python3-pybind11 python3-pytest python3-xarray python3-h5netcdf
      python3-pandas python3-pil python3-mdanalysis paraview python3-paraview)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "[deps] all ${#PKGS[@]} packages present"
  exit 0
fi
echo "[deps] installing: ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
