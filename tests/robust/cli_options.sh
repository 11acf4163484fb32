#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The robust method's command-line options reach the estimator, checked against the simulator's
# truth and against the stated alignment pose (not against earlier output of the tool):
#   1. --robust-chain none on walking is worse against true_knee_deg than the default (hip), as
#      docs/robust.md's ablation says (chain compensation 2.66 -> 0.37 deg);
#   2. --robust-align with a stated knee angle X: in quiet standing the knee reads X after the
#      initial window (within 0.5 deg), for X = 0 and X = 10;
#   3. an out-of-range parameter is a usage error (exit 2) naming it.
# Usage: cli_options.sh GYROGONIO DATA_DIR WORK_DIR
set -euo pipefail
g=$1 data=$2 work=$3
mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

# RMS of knee_deg (column 2 of estimate's output) against true_knee_deg (column 10 of the trial).
rms_vs_truth() {  # estimate-output trial
  paste -d, "$1" "$2" | awk -F, 'NR > 1 { d = $2 - $20; s += d * d; n++ } END { printf "%.4f", sqrt(s / n) }'
}
"$g" estimate "$data/walking.csv" -m robust -o "$work/walk_hip.csv"
"$g" estimate "$data/walking.csv" -m robust --robust-chain none -o "$work/walk_none.csv"
hip=$(rms_vs_truth "$work/walk_hip.csv" "$data/walking.csv")
none=$(rms_vs_truth "$work/walk_none.csv" "$data/walking.csv")
echo "walking knee RMS vs truth: chain hip $hip deg, none $none deg"
awk -v a="$hip" -v b="$none" 'BEGIN { exit !(a < 1.0 && b > 2 * a) }' || fail "chain compensation: hip $hip, none $none"

for x in 0 10; do
  "$g" estimate "$data/quiet_standing.csv" -m robust --robust-align --robust-align-knee-deg "$x" -o "$work/align_$x.csv"
  worst=$(awk -F, -v x="$x" 'NR > 1 && $1 >= 1.5 { d = $2 - x; if (d < 0) d = -d; if (d > w) w = d } END { printf "%.4f", w }' \
    "$work/align_$x.csv")
  echo "quiet standing aligned to $x deg: worst |knee - $x| after 1.5 s = $worst deg"
  awk -v w="$worst" 'BEGIN { exit !(w < 0.5) }' || fail "alignment to $x deg: worst deviation $worst"
done

rc=0
err=$("$g" estimate "$data/walking.csv" -m robust --robust-bias-bound-dps -1 -o "$work/bad.csv" 2>&1) || rc=$?
[[ $rc == 2 && $err == *bias_bound_dps* ]] || fail "bad --robust-bias-bound-dps: exit $rc, '$err'"
echo "ok"
