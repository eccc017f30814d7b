#!/usr/bin/env bash
# Installs missing Debian packages (by name), configures and builds burrow incrementally.
# Usage: scripts/setup.sh [--build-dir DIR] [--sanitize] [--target T ...]
# Sourced by scripts/demo.sh and scripts/test.sh; safe to run repeatedly (no redundant work).
set -euo pipefail

BURROW_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BURROW_ROOT}/build"
sanitize=OFF
targets=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build-dir) build_dir="$2"; shift 2 ;;
    --sanitize) sanitize=ON; shift ;;
    --target) targets+=("$2"); shift 2 ;;
    -h|--help) sed -n '2,4p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "setup.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done

log() { echo "[burrow] $*"; }

install_missing_packages() {
  local missing=() reasons=()
  while read -r pkg group why; do
    [[ -z "$pkg" || "$pkg" == \#* ]] && continue
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$pkg"); reasons+=("  $pkg: $why ($group)")
    fi
  done < "${BURROW_ROOT}/scripts/debian-packages.txt"
  [[ ${#missing[@]} -eq 0 ]] && return 0
  log "installing ${#missing[@]} missing Debian package(s):"
  printf '%s\n' "${reasons[@]}"
  local sudo=()
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null || { echo "[burrow] need root or sudo to install: ${missing[*]}" >&2; exit 1; }
    sudo=(sudo)
  fi
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

configure_and_build() {
  local jobs; jobs=$(nproc 2>/dev/null || echo 2)
  if [[ ! -f "${build_dir}/CMakeCache.txt" ]]; then
    log "configuring ${build_dir} (sanitizers: ${sanitize})"
    cmake -S "${BURROW_ROOT}" -B "${build_dir}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DBURROW_SANITIZE="${sanitize}"
  fi
  log "building in ${build_dir} (${jobs} jobs)"
  local target_args=()
  for t in "${targets[@]+"${targets[@]}"}"; do target_args+=(--target "$t"); done
  cmake --build "${build_dir}" -j "${jobs}" "${target_args[@]+"${target_args[@]}"}"
}

install_missing_packages
configure_and_build
