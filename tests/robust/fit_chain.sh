#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# `gyrogonio fit-chain` against the simulator's truth (not against earlier output of the tool):
#   1. walking simulated with a geometry far from the defaults (thigh 0.50 m, clusters 0.26 m above
#      the knee and 0.15 m above the ankle), at 100, 200 and 1000 Hz: at every rate the fitted thigh
#      length and knee-to-cluster distances are within 3-4 cm of the simulated ones, and `estimate
#      -m robust` with the printed options is at least 30 % closer to true_knee_deg than with the
#      defaults, and within 1.5x of the error with the true geometry; the fitted thigh length moves
#      by at most 1.5 cm between 100 Hz and 1 kHz (issue 16: it was 0.51 m at 100 Hz, 0.30 m at
#      1 kHz, when the differentiated gyro's noise, which grows with the rate, biased the fit);
#   2. the shipped pendulum (thigh still): the thigh's distances are kept, the shank's
#      knee-to-cluster distance is fitted to within 2 cm of the one in data/manifest.txt;
#   3. quiet standing cannot be fitted (exit 3, says so); --robust-chain none and --passes 0 are
#      usage errors (exit 2); --format json marks what was kept.
# Usage: fit_chain.sh GYROGONIO DATA_DIR WORK_DIR
set -euo pipefail
g=$1 data=$2 work=$3
mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
near() { awk -v a="$1" -v b="$2" -v tol="$3" 'BEGIN { d = a - b; if (d < 0) d = -d; exit !(d <= tol) }'; }
opt() { echo "$1" | awk -v k="--$2" '{ for (i = 1; i < NF; i++) if ($i == k) print $(i + 1) }'; }
# RMS of knee_deg (column 2 of estimate's output) against true_knee_deg (column 10 of the trial).
rms_vs_truth() {
  paste -d, "$1" "$2" | awk -F, 'NR > 1 { d = $2 - $20; s += d * d; n++ } END { printf "%.4f", sqrt(s / n) }'
}

geo=(--thigh-length-m 0.50 --thigh-cluster-m 0.26 --thigh-offset-m 0.05 --shank-cluster-m 0.15 --shank-offset-m -0.03)
declare -A tl_at
for rate in 100 200 1000; do
  trial="$work/walking_geo_$rate.csv"
  "$g" simulate --scenario walking --seed 4 --gyro-range-dps 400 --rate-hz "$rate" "${geo[@]}" -o "$trial"
  fitted=$("$g" fit-chain "$trial" --format options)
  echo "walking at $rate Hz, simulated thigh 0.50 / cluster 0.26, knee-to-shank-cluster 0.28: $fitted"
  tl=$(opt "$fitted" thigh-length-m) tc=$(opt "$fitted" thigh-cluster-m)
  sl=$(opt "$fitted" shank-length-m) sc=$(opt "$fitted" shank-cluster-m)
  ks=$(awk -v l="$sl" -v c="$sc" 'BEGIN { printf "%.4f", l - c }')
  tl_at[$rate]=$tl
  near "$tl" 0.50 0.03 || fail "$rate Hz: thigh length $tl, simulated 0.50"
  near "$tc" 0.26 0.03 || fail "$rate Hz: thigh cluster $tc, simulated 0.26"
  near "$ks" 0.28 0.04 || fail "$rate Hz: knee to shank cluster $ks, simulated 0.28"
  # shellcheck disable=SC2086  # the options line is meant to split
  "$g" estimate "$trial" -m robust $fitted -o "$work/fitted.csv"
  "$g" estimate "$trial" -m robust -o "$work/default.csv"
  "$g" estimate "$trial" -m robust "${geo[@]}" -o "$work/true.csv"
  e_fit=$(rms_vs_truth "$work/fitted.csv" "$trial")
  e_def=$(rms_vs_truth "$work/default.csv" "$trial")
  e_true=$(rms_vs_truth "$work/true.csv" "$trial")
  echo "$rate Hz: knee RMS vs truth: default geometry $e_def, fitted $e_fit, true $e_true deg"
  awk -v f="$e_fit" -v d="$e_def" -v t="$e_true" 'BEGIN { exit !(f < 0.7 * d && f < 1.5 * t) }' ||
    fail "$rate Hz: fitted geometry: $e_fit deg vs default $e_def, true $e_true"
done
near "${tl_at[1000]}" "${tl_at[100]}" 0.015 || fail "thigh length ${tl_at[100]} at 100 Hz, ${tl_at[1000]} at 1 kHz"
trial="$work/walking_geo_100.csv"

text=$("$g" fit-chain "$data/pendulum.csv")
echo "$text"
[[ $(echo "$text" | grep -- '--thigh-length-m') == *"kept (its segment hardly moves)"* ]] || fail "pendulum: thigh not kept"
p=$(echo "$text" | awk '$1 == "options:"')
ks=$(awk -v l="$(opt "$p" shank-length-m)" -v c="$(opt "$p" shank-cluster-m)" 'BEGIN { printf "%.4f", l - c }')
# the simulated distance, from the command line in the data's manifest that wrote the trial
ks_true=$(awk '/ -o pendulum\.csv$/ { for (i = 1; i < NF; ++i) { if ($i == "--shank-length-m") l = $(i + 1); if ($i == "--shank-cluster-m") c = $(i + 1) } }
               END { if (l == "" || c == "") exit 1; printf "%.4f", l - c }' "$data/manifest.txt") || fail "pendulum: not in $data/manifest.txt"
near "$ks" "$ks_true" 0.02 || fail "pendulum: knee to shank cluster $ks, simulated $ks_true"

json=$("$g" fit-chain "$trial" --format json)
[[ $json == *'"shank-length-m": {"value_m": 0.430000, "fitted": false}'* ]] || fail "json: $json"
[[ $json == *'"thigh-length-m": {"value_m": '*', "fitted": true}'* ]] || fail "json: $json"

rc=0
err=$("$g" fit-chain "$data/quiet_standing.csv" 2>&1) || rc=$?
[[ $rc == 3 && $err == *"does not excite"* ]] || fail "quiet standing: exit $rc, '$err'"
rc=0
err=$("$g" fit-chain "$trial" --robust-chain none 2>&1) || rc=$?
[[ $rc == 2 && $err == *"--robust-chain"* ]] || fail "--robust-chain none: exit $rc, '$err'"
rc=0
err=$("$g" fit-chain "$trial" --passes 0 2>&1) || rc=$?
[[ $rc == 2 && $err == *"--passes"* ]] || fail "--passes 0: exit $rc, '$err'"
echo "ok"
