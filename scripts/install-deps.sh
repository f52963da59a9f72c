#!/usr/bin/env bash
# Installs the Debian packages rheodem needs, only those that are missing.
#   scripts/install-deps.sh            build + test dependencies (compiler, cmake, Eigen, doctest, LIGGGHTS,
#                                      meshio to read the ParaView frames back)
#   scripts/install-deps.sh --plots    also numpy/matplotlib for the PNG plots
#   scripts/install-deps.sh --ci       also clang + its sanitizer/fuzzer runtime (CI's extra stages)
set -euo pipefail
pkgs=(g++ cmake ninja-build libeigen3-dev doctest-dev libbenchmark-dev liggghts parallel python3-numpy python3-matplotlib python3-meshio pkgconf)
for a in "$@"; do
  case "$a" in
    --plots) pkgs+=(python3-numpy python3-matplotlib) ;;
    --ci) pkgs+=(clang libclang-rt-14-dev libomp-14-dev python3-numpy python3-matplotlib) ;;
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
