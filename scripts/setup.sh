#!/usr/bin/env bash
# Installs lincov's build and test dependencies from Debian's packages (idempotent: installs only
# what is missing; runs `apt-get update` once first when something is). Needs root (or sudo).
set -euo pipefail
packages=(
  build-essential cmake pkg-config
  libeigen3-dev libceres-dev libsuitesparse-dev libyaml-cpp-dev liberfa-dev libboost-dev
  libcli11-dev libfmt-dev nlohmann-json3-dev libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox
  # Headless browser for the index.html test (measured: 136 MB download, ~2 min).
  chromium
  # MPI (issue 17): `mpirun -n N lincov sweep|run|validate` and the MPI CTests.
  libopenmpi-dev openmpi-bin
  # The Python module lincov (lincov/python) and its tests (tests/python), issue 16.
  pybind11-dev python3-dev python3-numpy python3-pandas python3-pytest python3-matplotlib
)
# shellcheck source=scripts/apt_install.sh
source "$(dirname "${BASH_SOURCE[0]}")/apt_install.sh"
apt_install_missing setup "all ${#packages[@]} packages present" "${packages[@]}"
