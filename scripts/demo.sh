#!/usr/bin/env bash
# The main job: installs what is missing, builds, then runs the sim-in-the-loop demo — the real
# burrow-controller driving the MuJoCo fake Go2 (burrow-sim) over Cyclone DDS, on flat ground and
# in a pipe, with the bundled default policy — and prints the report.
# Usage: scripts/demo.sh [--suite SUITE.yaml] [--out DIR]
set -euo pipefail
BURROW_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
suite="${BURROW_ROOT}/config/eval/demo.yaml"
out="${BURROW_ROOT}/out/demo-$(date -u +%Y%m%dT%H%M%SZ)"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --suite) suite="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n '2,6p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "demo.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
"${BURROW_ROOT}/scripts/setup.sh"
cd "${BURROW_ROOT}"
echo
echo "[burrow] pre-flight checks of the simulator deploy config, against a burrow-sim on its domain:"
build/bin/burrow-sim --scenario config/scenarios/flat.yaml --mode realtime --domain 1 > /dev/null 2>&1 &
sim_pid=$!
trap 'kill "${sim_pid}" 2>/dev/null || true' EXIT
sleep 1  # the simulator builds its world first
build/bin/burrow-controller --check config/deploy/sim.yaml --domain 1 2>/dev/null
kill "${sim_pid}" && wait "${sim_pid}" || true
trap - EXIT
echo
echo "[burrow] sim-in-the-loop run: $(basename "${suite}") -> ${out}"
build/bin/burrow-eval run "${suite}" --out "${out}"
echo
# The report's summary table, then where everything is.
sed -n '/^| Row |.* World |/,/^$/p' "${out}/report.md"
echo "[burrow] report:  ${out}/report.md"
echo "[burrow] results: ${out}/results.json, plots: ${out}/*.png, videos and logs: ${out}/trials/"
