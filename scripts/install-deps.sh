#!/usr/bin/env bash
# Installs the Debian packages hfdem needs; quick when all are present.
#   scripts/install-deps.sh          build + test dependencies (snakemake, slurm-wlm, munge: the sweep tests)
#   scripts/install-deps.sh --render also xvfb for pictures (pvbatch under xvfb-run)
# VTK comes from paraview-dev (ParaView's VTK): Debian's python3-paraview conflicts with libvtk9-dev.
# python3-paraview is a build dependency too: paraview-dev's VTK config imports its Python module targets.
set -euo pipefail
pkgs=(cmake ninja-build g++ pkg-config libtomlplusplus-dev libcgal-dev libgmsh-dev libeigen3-dev
      libhdf5-dev paraview-dev python3-paraview libgtest-dev python3-numpy python3-matplotlib python3-h5py clang libclang-rt-14-dev
      snakemake slurm-wlm munge)
if [[ "${1:-}" == "--render" ]]; then
  pkgs+=(xvfb xauth)
fi
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
