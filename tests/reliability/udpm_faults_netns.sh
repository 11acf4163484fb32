#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Bridge faults once on a real bus: LCM udpm multicast, but only inside a private network
# namespace (unshare -n) whose loopback carries the multicast route, so nothing reaches the
# host's network. `gyrogonio bridge` runs; udpm_faults.py publishes a normal stream, silences the
# shank, sends malformed messages, bursts at 10x the rate and resumes, and checks what the bridge
# reports on <PREFIX>_STATUS and <PREFIX>_EVENT. No exact counts: udpm may drop.
# Usage: udpm_faults_netns.sh GYROGONIO PYTHON GEN_DIR
# Exit 77 (ctest SKIP_RETURN_CODE) with a message when no namespace can be made.
set -euo pipefail
if [ $# -lt 3 ]; then echo "usage: $0 GYROGONIO PYTHON GEN_DIR" >&2; exit 2; fi
G=$1 PY=$2 GEN=$3
here=$(cd "$(dirname "$0")" && pwd)

if [ "${GYROGONIO_IN_NETNS:-}" != 1 ]; then
  command -v unshare >/dev/null 2>&1 || { echo "SKIP: unshare(1) not found: no private network namespace, udpm fault test skipped"; exit 77; }
  command -v ip >/dev/null 2>&1 || { echo "SKIP: ip(8) not found (apt-get install iproute2): udpm fault test skipped"; exit 77; }
  for u in "unshare -n" "unshare -rn"; do
    if $u true 2>/dev/null; then
      exec $u env GYROGONIO_IN_NETNS=1 "$0" "$@"
    fi
  done
  echo "SKIP: cannot create a network namespace here (unshare -n and -rn refused); udpm never runs in the host's namespace, so the udpm fault test is skipped."
  exit 77
fi

# --- inside the private namespace ------------------------------------------------------------
ip link set lo up
ip route add 224.0.0.0/4 dev lo
others=$(ip -o link show | awk -F': ' '$2 != "lo" {print $2}')
if [ -n "$others" ]; then echo "FAILED: namespace has interfaces besides lo: $others" >&2; exit 1; fi

URL='udpm://239.255.76.67:7667?ttl=0'
err=$(mktemp)
"$G" bridge --lcm-url "$URL" --prefix RELNS --timeout-s 0.3 --status-period-s 0.1 --duration-s 8 2>"$err" &
bridge=$!
trap 'kill -TERM $bridge 2>/dev/null || true; rm -f "$err"' EXIT
sleep 0.5
rc=0
PYTHONPATH="$GEN" "$PY" "$here/udpm_faults.py" --lcm-url "$URL" --prefix RELNS || rc=$?
kill -TERM "$bridge" 2>/dev/null || true
rc_bridge=0
wait "$bridge" || rc_bridge=$?
trap - EXIT
cat "$err"
rm -f "$err"
[ "$rc_bridge" = 0 ] || { echo "FAILED: bridge exited $rc_bridge (it must keep running through the faults and stop cleanly)" >&2; exit 1; }
exit $rc
