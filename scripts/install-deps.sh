#!/usr/bin/env bash
# Installs the Debian packages rheodem needs, only those that are missing.
#   scripts/install-deps.sh            the library and the programs: compiler, CMake, Ninja, Eigen,
#                                      nlohmann-json (the programs write summary.json with it),
#                                      CLI11 (the programs' command line and run files)
#   scripts/install-deps.sh --plots    also numpy/matplotlib for the PNG plots (the main job)
#   scripts/install-deps.sh --python   also pybind11, the Python headers and numpy (the rheodem module)
#   scripts/install-deps.sh --tests    also what the test suite uses: doctest, Google Benchmark,
#                                      LIGGGHTS (the peer the contact laws are compared with),
#                                      LAMMPS (runs the --export-lammps deck), GNU
#                                      parallel, numpy/matplotlib, meshio (reads the ParaView frames
#                                      back), pkg-config, pybind11 and pytest (the Python module and
#                                      its tests), SciPy (the h_stop fit), jsonschema (summary.json
#                                      against docs/summary.schema.json)
#   scripts/install-deps.sh --ci       the tests' packages and clang with its sanitizer, fuzzer and
#                                      OpenMP runtimes (CI's extra stages)
set -euo pipefail
pkgs=(g++ cmake ninja-build libeigen3-dev nlohmann-json3-dev libcli11-dev)
tests=(doctest-dev libbenchmark-dev liggghts lammps parallel python3-numpy python3-matplotlib python3-meshio pkgconf
       pybind11-dev python3-dev python3-pytest python3-scipy python3-jsonschema)
for a in "$@"; do
  case "$a" in
    --plots) pkgs+=(python3-numpy python3-matplotlib) ;;
    --python) pkgs+=(pybind11-dev python3-dev python3-numpy) ;;
    --tests) pkgs+=("${tests[@]}") ;;
    --ci) pkgs+=("${tests[@]}" clang libclang-rt-14-dev libomp-14-dev) ;;
    *) echo "install-deps: unknown option '$a' (--plots, --python, --tests or --ci)" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}" >&2
  SUDO=""
  if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
