#!/usr/bin/env bash
# Cross-builds burrow for arm64 (the Go2's companion computer) with Debian packages only and runs
# the unit and golden tests of the inference engine and the policy runtime under qemu-user.
# Usage: scripts/check-arm64.sh [--build-dir DIR] [--jobs N] [--tests REGEX (only these)]
# Not part of scripts/test.sh or CI (see docs/building.md, "arm64"): the first run downloads about
# 240 MB of arm64 packages into DIR/sysroot and the build and emulated tests take a while.
#
# Host packages (installed when missing): g++-aarch64-linux-gnu, qemu-user. The arm64 libraries are
# not installed on the host: Debian's multiarch would have to match every amd64 -dev package's
# exact version (and libyaml-cpp-dev cannot be co-installed at all). Instead a private apt
# configuration (scripts/private-apt.sh) resolves them against an empty package database and the
# .deb files are unpacked into a private sysroot; the host's apt and dpkg state are not changed.
set -euo pipefail

BURROW_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BURROW_ROOT}/build-arm64"
jobs=$(nproc 2>/dev/null || echo 2)
# Every unit and golden test of tests/policy/engine and tests/policy runs by default (their fixtures
# are generated on the host); --tests narrows them to the ctest names matching REGEX.
tests=''
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --tests) tests="$2"; shift 2 ;;
    -h|--help) sed -n '2,5p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "check-arm64.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
log() { echo "[burrow-arm64] $*"; }
build_dir="$(mkdir -p "${build_dir}" && cd "${build_dir}" && pwd)"
sysroot="${build_dir}/sysroot"
sudo=()
[[ $(id -u) -ne 0 ]] && sudo=(sudo)

# 1. The cross compiler and the emulator.
host_missing=()
for pkg in g++-aarch64-linux-gnu qemu-user; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || host_missing+=("$pkg")
done
if [[ ${#host_missing[@]} -gt 0 ]]; then
  log "installing ${host_missing[*]}"
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${host_missing[@]}"
fi

# 2. The arm64 sysroot: the libraries cmake/BurrowDependencies.cmake finds (the simulator's are
# not needed: BURROW_BUILD_SIM=OFF) and everything they depend on, as Debian ships them.
arm64_packages=(libeigen3-dev libyaml-cpp-dev libcli11-dev liburdfdom-dev cyclonedds-dev libopencv-dev
  libprotobuf-dev libonnx-dev nlohmann-json3-dev libsystemd-dev libgtest-dev libgmock-dev)
stamp="${sysroot}/.burrow-packages"
if [[ ! -f "${stamp}" || "$(cat "${stamp}")" != "${arm64_packages[*]}" ]]; then
  apt_dir="${build_dir}/apt"
  rm -rf "${sysroot}" "${apt_dir}"
  mkdir -p "${sysroot}"
  source "${BURROW_ROOT}/scripts/private-apt.sh"
  private_apt_init "${apt_dir}" arm64 "$(. /etc/os-release && echo "${VERSION_CODENAME}")"
  log "downloading the arm64 packages for ${arm64_packages[*]}"
  "${private_apt[@]}" -y --download-only install "${arm64_packages[@]}"
  # The C library's and compiler's headers come with the cross compiler; a second copy in the
  # sysroot's include directory would shadow them. (Their shared libraries stay: qemu runs on them.)
  toolchain_dev='^(libc6-dev|linux-libc-dev|libc-dev-bin|libstdc\+\+-[0-9]+-dev|libgcc-[0-9]+-dev)_'
  log "unpacking the arm64 packages into ${sysroot}"
  for deb in "${apt_dir}"/cache/archives/*.deb; do
    [[ "$(basename "$deb")" =~ ${toolchain_dev} ]] || dpkg-deb -x "$deb" "${sysroot}"
  done
  # Absolute symlinks (libz.so -> /lib/aarch64-linux-gnu/libz.so.1) must point into the sysroot.
  while IFS= read -r link; do
    ln -sfn "${sysroot}$(readlink "$link")" "$link"
  done < <(find "${sysroot}" -type l -lname '/*')
  # What update-alternatives would have linked (BLAS and LAPACK, which OpenCV needs).
  for alternative in blas/libblas.so.3 lapack/liblapack.so.3; do
    ln -sfn "${alternative}" "${sysroot}/usr/lib/aarch64-linux-gnu/$(basename "${alternative}")"
  done
  echo "${arm64_packages[*]}" > "${stamp}"
  rm -rf "${apt_dir}"
fi

# 3. Configure and build with a toolchain file for Debian's cross compiler and that sysroot.
libdirs="${sysroot}/usr/lib/aarch64-linux-gnu:${sysroot}/lib/aarch64-linux-gnu:${sysroot}/usr/lib"
toolchain="${build_dir}/aarch64-toolchain.cmake"
cat > "${toolchain}.new" <<EOF
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
# Debian's multiarch header directory, which a native compiler searches by itself.
set(CMAKE_C_FLAGS_INIT "-isystem ${sysroot}/usr/include/aarch64-linux-gnu")
set(CMAKE_CXX_FLAGS_INIT "-isystem ${sysroot}/usr/include/aarch64-linux-gnu")
set(CMAKE_FIND_ROOT_PATH "${sysroot}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,-rpath-link,${libdirs}")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "-Wl,-rpath-link,${libdirs}")
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L "${sysroot}")
EOF
if ! cmp -s "${toolchain}.new" "${toolchain}"; then
  mv "${toolchain}.new" "${toolchain}"
  rm -rf "${build_dir}/cmake"  # a new toolchain needs a fresh configure
else
  rm "${toolchain}.new"
fi
export PKG_CONFIG_LIBDIR="${sysroot}/usr/lib/aarch64-linux-gnu/pkgconfig:${sysroot}/usr/share/pkgconfig"
export PKG_CONFIG_SYSROOT_DIR="${sysroot}"
# Configured on every run, not only the first: a make started on an older Makefile does not know
# the test targets added since ("No rule to make target"), and a configure keeps the cache.
log "configuring ${build_dir}/cmake"
cmake -S "${BURROW_ROOT}" -B "${build_dir}/cmake" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_TOOLCHAIN_FILE="${toolchain}" \
  -DBURROW_BUILD_SIM=OFF -DBURROW_BUILD_BENCH=OFF
targets=(burrow-controller burrow-ctl burrow-dds burrow-infer burrow-camera)
for dir in policy/engine policy; do  # their test executables (the simulator's renderer is not built)
  while read -r name; do targets+=("$name"); done < <(sed -n -E \
    's/^ *(burrow_add_test|add_executable)\(([a-z_0-9]*_test)[ )].*/\2/p' "${BURROW_ROOT}/tests/${dir}/CMakeLists.txt" |
    grep -v '^burrow_infer_test$')
done
log "building ${#targets[@]} targets with ${jobs} jobs"
target_args=()
for t in "${targets[@]}"; do target_args+=(--target "$t"); done
cmake --build "${build_dir}/cmake" -j "${jobs}" "${target_args[@]}"
command -v file > /dev/null && file "${build_dir}/cmake/bin/burrow-controller" | sed "s|${build_dir}/||"

# 4. The engine and policy tests under qemu-aarch64 (reference data from the host's Python), by
# directory, so a test added there runs without a change here. depth_reference_test checks the
# host's Python reference only and runs no arm64 code.
filter=()
[[ -n "${tests}" ]] && filter=(-R "${tests}")
status=0
for dir in policy/engine policy; do
  log "running the unit and golden tests of tests/${dir} under qemu-aarch64"
  (cd "${build_dir}/cmake/tests/${dir}" && ctest --output-on-failure -j "${jobs}" -L 'unit|golden' \
    -E '^depth_reference_test$' "${filter[@]}") || status=1
done
exit "${status}"
