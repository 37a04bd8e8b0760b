#!/usr/bin/env bash
# Installs what hybridsph needs on Debian 12, from Debian's packages only. Idempotent: quiet
# when everything is there. Pass --with-paraview to add pvpython (the XDMF check in the tests) and
# xvfb-run (xvfb, xauth): Debian 12's pvpython needs an X server to render, even headless.
set -euo pipefail

packages=(build-essential cmake ninja-build pkg-config git
          libopenmpi-dev openmpi-bin libeigen3-dev libhdf5-openmpi-dev libmetis-dev
          libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libfmt-dev
          libgtest-dev googletest clang-format
          python3 python3-numpy python3-h5py)
for arg in "$@"; do
  case "$arg" in
    --with-paraview) packages+=(python3-paraview xvfb xauth) ;;
    --with-plots) packages+=(python3-matplotlib) ;;
    *) echo "install_deps.sh: unknown option $arg" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
echo "install_deps.sh: installing ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
