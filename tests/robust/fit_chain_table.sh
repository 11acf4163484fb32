#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Not a test by itself: prints docs/robust.md's fit-chain table (knee RMS of `estimate -m robust`
# against the simulator's truth with the default geometry, with the distances `fit-chain` prints, and
# with the simulated geometry), so that tests/readme/check_tables.py holds each figure. The bounds on
# the fit itself are tests/robust/fit_chain.sh's.
# Usage: fit_chain_table.sh GYROGONIO DATA_DIR WORK_DIR
set -euo pipefail
g=$1 data=$2 work=$3
mkdir -p "$work"
# RMS of knee_deg (column 2 of estimate's output) against true_knee_deg (column 10 of the trial).
rms_vs_truth() {
  paste -d, "$1" "$2" | awk -F, 'NR > 1 { d = $2 - $20; s += d * d; n++ } END { printf "%.3f", sqrt(s / n) }'
}
row() {  # LABEL TRIAL "TRUE GEOMETRY OPTIONS" [EXTRA OPTIONS...]
  local label=$1 trial=$2 truth=$3
  shift 3
  local fitted
  fitted=$("$g" fit-chain "$trial" --format options "$@")
  # shellcheck disable=SC2086  # the options lines are meant to split
  "$g" estimate "$trial" -m robust "$@" -o "$work/default.csv"
  # shellcheck disable=SC2086  # (the options line names the chain itself)
  "$g" estimate "$trial" -m robust $fitted -o "$work/fitted.csv"
  # shellcheck disable=SC2086
  "$g" estimate "$trial" -m robust "$@" $truth -o "$work/true.csv"
  echo "| $label | $(rms_vs_truth "$work/default.csv" "$trial")° | $(rms_vs_truth "$work/fitted.csv" "$trial")° |" \
       "$(rms_vs_truth "$work/true.csv" "$trial")° |"
}
geo="--thigh-length-m 0.50 --thigh-cluster-m 0.26 --thigh-offset-m 0.05 --shank-cluster-m 0.15 --shank-offset-m -0.03"
# shellcheck disable=SC2086
"$g" simulate --scenario walking --seed 4 --gyro-range-dps 400 --rate-hz 100 $geo -o "$work/walking_geo.csv"
# a shipped trial's simulated geometry: the six options of its command line in data/manifest.txt
geometry_of() {  # FILE.csv
  awk -v f="$1" '$NF == f && $(NF - 1) == "-o" {
    for (i = 1; i < NF; ++i) if ($i ~ /^--(thigh|shank)-(length|cluster|offset)-m$/) { printf "%s%s %s", sep, $i, $(i + 1); sep = " " }
    found = 1 } END { exit !found }' "$data/manifest.txt" || { echo "fit_chain_table.sh: $1 not in $data/manifest.txt" >&2; exit 1; }
}
echo "| trial | default geometry | fitted | true geometry |"
echo "|---|---|---|---|"
row "walking, thigh 0.50 m, clusters 0.26 / 0.15 m, offsets 5 / −3 cm (seed 4, gyro ±400 °/s)" \
    "$work/walking_geo.csv" "$geo"
row "shipped \`walking.csv\` (thigh 0.49 m, clusters 0.24 m above the knee / 0.29 m above the ankle, offsets 3 / 4 cm)" \
    "$data/walking.csv" "$(geometry_of walking.csv)"
row "shipped \`pendulum.csv\` (thigh still: the shank's distances fitted)" "$data/pendulum.csv" "$(geometry_of pendulum.csv)"
row "shipped \`stand_to_sit.csv\`, \`--robust-chain ankle\` (shank nearly still: the thigh's fitted)" \
    "$data/stand_to_sit.csv" "$(geometry_of stand_to_sit.csv)" --robust-chain ankle
