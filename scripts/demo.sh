#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the sim-in-the-loop demo.
# Usage: scripts/demo.sh
set -euo pipefail
BURROW_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ $# -gt 0 ]]; then
  sed -n '2,3p' "$0" | sed 's/^# \{0,1\}//'; [[ "$1" == -h || "$1" == --help ]] && exit 0; exit 2
fi
"${BURROW_ROOT}/scripts/setup.sh"
cd "${BURROW_ROOT}"
echo
echo "[burrow] The sim-in-the-loop pipe run is not built yet (it needs the fake robot, the"
echo "[burrow] controller loop and the harness). Running the closest thing that exists:"
echo "[burrow] the pre-flight checks of the simulator deploy config: robot description, policy bundle."
echo
exec build/bin/burrow-controller --check config/deploy/sim.yaml
