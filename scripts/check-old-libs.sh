#!/usr/bin/env bash
# Builds burrow (without the simulator) with the oldest GCC Debian 12 offers (g++-11) against the
# oldest Eigen and yaml-cpp Debian ships (bullseye: Eigen 3.3.9, yaml-cpp 0.6.3; the robot's
# Ubuntu 20.04 has Eigen 3.3.7 and yaml-cpp 0.6), and runs the unit tests.
# Usage: scripts/check-old-libs.sh [--build-dir DIR] [--jobs N]
# Not part of scripts/test.sh or CI (a second full build; see docs/building.md). It catches
# Eigen-3.4-only and yaml-cpp-0.7-only API and GCC-12-only C++; GCC 9.4 itself is not in Debian.
#
# Host package (installed when missing): g++-11. Bullseye's three .deb files are fetched with a
# private apt configuration (scripts/private-apt.sh) and unpacked into DIR/oldlibs; nothing is
# installed from bullseye and the host's apt and dpkg state are not changed.
set -euo pipefail

BURROW_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BURROW_ROOT}/build-oldlibs"
jobs=$(nproc 2>/dev/null || echo 2)
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    -h|--help) sed -n '2,5p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "check-old-libs.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
log() { echo "[burrow-oldlibs] $*"; }
build_dir="$(mkdir -p "${build_dir}" && cd "${build_dir}" && pwd)"
oldlibs="${build_dir}/oldlibs"

if ! dpkg-query -W -f='${Status}' g++-11 2>/dev/null | grep -q "install ok installed"; then
  log "installing g++-11"
  sudo=()
  [[ $(id -u) -ne 0 ]] && sudo=(sudo)
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends g++-11
fi

packages=(libeigen3-dev libyaml-cpp-dev libyaml-cpp0.6)
if [[ ! -f "${oldlibs}/.burrow-packages" ]]; then
  apt_dir="${build_dir}/apt"
  rm -rf "${apt_dir}" "${oldlibs}"
  mkdir -p "${oldlibs}"
  log "fetching ${packages[*]} from Debian bullseye"
  source "${BURROW_ROOT}/scripts/private-apt.sh"
  private_apt_init "${apt_dir}" amd64 bullseye
  (cd "${apt_dir}" && "${private_apt[@]}" download "${packages[@]}")
  for deb in "${apt_dir}"/*.deb; do dpkg-deb -x "$deb" "${oldlibs}"; done
  # yaml-cpp 0.6's CMake files name /usr literally; point them at the unpacked copy.
  sed -i "s|\"/usr|\"${oldlibs}/usr|g" "${oldlibs}"/usr/lib/x86_64-linux-gnu/cmake/yaml-cpp/*.cmake
  echo "${packages[*]}" > "${oldlibs}/.burrow-packages"
  rm -rf "${apt_dir}"
fi

if [[ ! -f "${build_dir}/cmake/CMakeCache.txt" ]]; then
  log "configuring ${build_dir}/cmake with g++-11, Eigen 3.3 and yaml-cpp 0.6"
  CC=gcc-11 CXX=g++-11 cmake -S "${BURROW_ROOT}" -B "${build_dir}/cmake" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DBURROW_BUILD_SIM=OFF -DBURROW_BUILD_BENCH=OFF \
    -DEigen3_DIR="${oldlibs}/usr/share/eigen3/cmake" \
    -Dyaml-cpp_DIR="${oldlibs}/usr/lib/x86_64-linux-gnu/cmake/yaml-cpp"
fi
# The compile flags must show the old headers were taken, not the host's.
flags="${build_dir}/cmake/policy/engine/CMakeFiles/burrow_engine.dir/flags.make"
grep -q -- "-isystem ${oldlibs}/usr/include/eigen3" "${flags}" || { log "Eigen is not the old one: ${flags}"; exit 1; }
flags="${build_dir}/cmake/common/CMakeFiles/burrow_common.dir/flags.make"
grep -q -- "-isystem ${oldlibs}/usr/include " "${flags}" || { log "yaml-cpp is not the old one: ${flags}"; exit 1; }
grep -q "^CMAKE_CXX_COMPILER:FILEPATH=.*g++-11$" "${build_dir}/cmake/CMakeCache.txt" ||
  { log "the compiler is not g++-11: ${build_dir}/cmake/CMakeCache.txt (remove ${build_dir}/cmake)"; exit 1; }
log "building with ${jobs} jobs"
cmake --build "${build_dir}/cmake" -j "${jobs}"
cd "${build_dir}/cmake"
ctest --output-on-failure -j "${jobs}" -L unit
