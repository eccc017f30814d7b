#!/usr/bin/env bash
# Checks a systemd unit with systemd-analyze verify; any complaint fails (verify itself exits 0 on
# parse warnings). With --expect-failure, a unit that passes is the failure (checks the check).
set -u
expect_failure=0
[[ "${1:-}" == "--expect-failure" ]] && { expect_failure=1; shift; }
unit="$1"
command -v systemd-analyze >/dev/null || { echo "systemd-analyze not found (Debian package systemd)"; exit 1; }
output=$(systemd-analyze verify "$unit" 2>&1)
rc=$?
if [[ $rc -eq 0 && -z "$output" ]]; then
  [[ $expect_failure -eq 1 ]] && { echo "FAIL: $unit verified, but it was expected to be rejected"; exit 1; }
  echo "ok: $unit verifies cleanly"
  exit 0
fi
if [[ $expect_failure -eq 1 ]]; then
  echo "ok: $unit is rejected as expected: $output"
  exit 0
fi
echo "FAIL: systemd-analyze verify $unit (exit $rc):"
echo "$output"
exit 1
