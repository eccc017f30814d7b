#!/usr/bin/env bash
# Runs the whole burrow test suite: installs what is missing, builds, runs ctest on all cores.
# Usage: scripts/test.sh [--sanitize]   (--sanitize: ASan+UBSan build in build-asan/, unit tests only)
set -euo pipefail
BURROW_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
jobs=$(nproc 2>/dev/null || echo 2)
if [[ "${1:-}" == "--sanitize" ]]; then
  "${BURROW_ROOT}/scripts/setup.sh" --build-dir "${BURROW_ROOT}/build-asan" --sanitize \
    --target burrow_unit_tests
  cd "${BURROW_ROOT}/build-asan"
  exec ctest --output-on-failure -j "${jobs}" -L unit
elif [[ $# -gt 0 ]]; then
  sed -n '2,3p' "$0" | sed 's/^# \{0,1\}//'; [[ "$1" == -h || "$1" == --help ]] && exit 0; exit 2
fi
"${BURROW_ROOT}/scripts/setup.sh"
cd "${BURROW_ROOT}/build"
exec ctest --output-on-failure -j "${jobs}"
