#!/usr/bin/env bash
# deps.sh: install the Debian 12 packages droprig needs (only those missing), non-interactively.
set -euo pipefail
PKGS=(
  gcc g++ make cmake ninja-build pkg-config
  libbullet-dev          # physics (single precision)
  libyaml-dev            # YAML configs
  liburdfdom-dev         # rig.urdf: vehicles from URDF files (src/urdf_shim.cpp)
  libhdf5-dev hdf5-tools # campaign files (C library; h5dump for checks)
  libcairo2-dev libpng-dev fonts-dejavu-core libfreetype-dev  # report plots, overlay text
  libegl-dev libgles-dev libgl1-mesa-dri libegl-mesa0  # headless rendering (Mesa llvmpipe)
  strace                 # tests: kill-at-every-write fault injection
  chromium               # tests: report.html checked in a headless browser
  python3-h5py python3-pandas  # tests: the HDF5 file read with no droprig code (README snippet)
  libgsl-dev             # droprig fit: Levenberg-Marquardt (gsl_multifit_nlinear)
  libopenmpi-dev openmpi-bin   # campaign --mpi: the second, -DDROPRIG_MPI=ON build of test.sh
)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "deps: installing ${missing[*]}" >&2
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi
