#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Real-bus test: gyrogonio replay -> gyrogonio bridge -> the wheel's real lcm-logger and the Python
# subscriber (examples/python/knee_subscriber.py), over LCM's udpm multicast -- but only inside a
# private network namespace (unshare -n) whose loopback carries the multicast route, so nothing
# ever reaches the host's network. Then udpm_check.py decodes the log with lcm.EventLog and
# compares it with `gyrogonio estimate` on the same CSV.
#
# Usage: udpm_netns.sh GYROGONIO PYTHON GEN_DIR LCM_BIN_DIR TRIAL WORKDIR [SPEED]
# Exit 77 (ctest SKIP_RETURN_CODE) with a message when no namespace can be made.
set -euo pipefail
if [ $# -lt 6 ]; then echo "usage: $0 GYROGONIO PYTHON GEN_DIR LCM_BIN_DIR TRIAL WORKDIR [SPEED]" >&2; exit 2; fi
G=$1 PY=$2 GEN=$3 LCMBIN=$4 TRIAL=$5 WORK=$6 SPEED=${7:-4}
here=$(cd "$(dirname "$0")" && pwd)

if [ "${GYROGONIO_IN_NETNS:-}" != 1 ]; then
  command -v unshare >/dev/null 2>&1 || { echo "SKIP: unshare(1) not found: cannot make a private network namespace for the udpm test"; exit 77; }
  command -v ip >/dev/null 2>&1 || { echo "SKIP: ip(8) not found (apt-get install iproute2): cannot route multicast in the namespace"; exit 77; }
  # Root: a plain network namespace. Otherwise a user namespace mapping us to root, where allowed.
  for u in "unshare -n" "unshare -rn"; do
    if $u true 2>/dev/null; then
      exec $u env GYROGONIO_IN_NETNS=1 "$0" "$@"
    fi
  done
  echo "SKIP: cannot create a network namespace here (unshare -n and unshare -rn both refused: no CAP_SYS_ADMIN," \
       "user namespaces disabled?). udpm is never run in the host's namespace, so the real-bus test is skipped."
  exit 77
fi

# --- inside the private namespace ------------------------------------------------------------
ip link set lo up
ip route add 224.0.0.0/4 dev lo
others=$(ip -o link show | awk -F': ' '$2 != "lo" {print $2}')
if [ -n "$others" ]; then echo "FAILED: namespace has interfaces besides lo: $others" >&2; exit 1; fi

URL='udpm://239.255.76.67:7667?ttl=0'
PREFIX=NETNS
mkdir -p "$WORK"
LOG="$WORK/bus.lcmlog" SUBCSV="$WORK/subscriber.csv" OFFLINE="$WORK/offline.csv"
rm -f "$LOG" "$SUBCSV" "$OFFLINE"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

"$LCMBIN/lcm-logger" --lcm-url="$URL" -f -q "$LOG" & logger=$!; pids+=("$logger")
PYTHONPATH="$GEN" "$PY" "$here/../../examples/python/knee_subscriber.py" --lcm-url "$URL" --prefix "$PREFIX" \
  --every 0 --csv "$SUBCSV" >"$WORK/subscriber.out" 2>&1 & sub=$!; pids+=("$sub")
"$G" bridge --lcm-url "$URL" --prefix "$PREFIX" --method F --sample-rate-hz 100 2>"$WORK/bridge.err" & bridge=$!; pids+=("$bridge")
sleep 1  # subscribers bound before the first sample
"$G" replay "$TRIAL" --lcm-url "$URL" --prefix "$PREFIX" --time-base trial --speed "$SPEED" 2>"$WORK/replay.err"
sleep 1.5  # let the last estimates and one more STATUS through
kill -TERM "$bridge"; rc_bridge=0; wait "$bridge" || rc_bridge=$?
sleep 0.3
kill -TERM "$sub"; wait "$sub" || true
kill -INT "$logger"; wait "$logger" || true
pids=()
cat "$WORK/replay.err" "$WORK/bridge.err"
[ "$rc_bridge" = 0 ] || { echo "FAILED: bridge exited $rc_bridge on SIGTERM" >&2; exit 1; }

"$G" estimate "$TRIAL" --method F --sample-rate-hz 100 -o "$OFFLINE"
PYTHONPATH="$GEN" "$PY" "$here/udpm_check.py" --log "$LOG" --offline "$OFFLINE" --subscriber "$SUBCSV" --prefix "$PREFIX"
