#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# `gyrogonio segment` and `gyrogonio eval --segment` on real BROAD 6-axis trials, scored here with
# awk straight from the trial's own ref_up_x/y/z columns (the README's scoring, not the tool's):
#   1. segment's up columns, online and offline, are within VQF online's figure on trials 10 and 21;
#   2. eval --segment prints the same RMS as the awk scoring (to 0.001 deg);
#   3. planar input gives up = (cos tilt, -sin tilt, 0);
#   4. bad input: a non-number is exit 3 with file:line:column, an out-of-range parameter exit 2
#      naming it, -o onto the input exit 2 and the input untouched.
# Usage: segment_cli.sh GYROGONIO SHARED_REAL_DATA_DIR WORK_DIR   (skips, exit 77, without the data)
set -euo pipefail
g=$1 real=$2 work=$3
mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }
if [[ ! -d $real/broad-6axis ]]; then
  # tests/shared_data.hpp's rule: skip where ../shared is absent, fail when .ci/run requires it.
  if [[ -n ${GYROGONIO_REQUIRE_SHARED:-} && ${GYROGONIO_REQUIRE_SHARED} != 0 ]]; then
    echo "FAIL: $real/broad-6axis is missing, and GYROGONIO_REQUIRE_SHARED is set"; exit 1
  fi
  echo "skip: $real/broad-6axis not present"; exit 77
fi

# RMS (deg) of the angle between segment's up (columns 5-7) and the trial's ref_up (12-14), movement (15) == 1.
score() {  # segment-output trial
  paste -d, "$1" "$2" | awk -F, 'NR > 1 && $23 == 1 && $20 != "nan" && $20 != "" {
      c = ($5 * $20 + $6 * $21 + $7 * $22) / sqrt($5 * $5 + $6 * $6 + $7 * $7)
      if (c > 1) c = 1; if (c < -1) c = -1
      a = atan2(sqrt(1 - c * c), c) * 57.29577951308232; s += a * a; n++ }
    END { printf "%.4f", sqrt(s / n) }'
}
declare -A bar=([10]=0.30 [21]=1.72)
for id in 10 21; do
  src=$(ls "$real"/broad-6axis/${id}_*.csv.gz)
  trial="$work/$id.csv"
  gzip -dc "$src" > "$trial"
  for m in inclination inclination-offline; do
    "$g" segment "$trial" -m "$m" --output-lead-s 0.004 -o "$work/$id.$m.csv"
    head -1 "$work/$id.$m.csv" | grep -qx 't_s,tilt_deg,rate_dps,null_dps,up_x,up_y,up_z,flags' || fail "header"
    rms=$(score "$work/$id.$m.csv" "$trial")
    echo "BROAD $id $m: $rms deg (VQF online ${bar[$id]})"
    awk -v r="$rms" -v b="${bar[$id]}" 'BEGIN { exit !(r <= b) }' || fail "$id $m: $rms > ${bar[$id]}"
    ev=$("$g" eval --segment "$trial" --methods "$m" --output-lead-s 0.004 --format csv | awk -F, 'NR == 2 { print $4 }')
    awk -v a="$rms" -v b="$ev" 'BEGIN { d = a - b; exit !(d < 0.001 && d > -0.001) }' || fail "eval --segment $ev vs $rms"
  done
done

# eval --segment takes the inclination constants and limits as segment does (the options layer's one
# resolve step): with non-default ones both agree, and differ from the defaults' figure.
"$g" segment "$work/10.csv" --tau-acc-s 1.0 --bias-motion-tau-s 0 --output-lead-s 0.004 -o "$work/10.tau.csv"
rms=$(score "$work/10.tau.csv" "$work/10.csv")
ev=$("$g" eval --segment "$work/10.csv" --methods inclination --tau-acc-s 1.0 --bias-motion-tau-s 0 --output-lead-s 0.004 \
  --format csv | awk -F, 'NR == 2 { print $4 }')
def=$(score "$work/10.inclination.csv" "$work/10.csv")
echo "BROAD 10 inclination, --tau-acc-s 1 --bias-motion-tau-s 0: segment $rms, eval --segment $ev (defaults $def)"
awk -v a="$rms" -v b="$ev" 'BEGIN { d = a - b; exit !(d < 0.001 && d > -0.001) }' || fail "eval --segment $ev vs segment $rms with the constants"
awk -v a="$rms" -v b="$def" 'BEGIN { d = a - b; exit !(d > 0.001 || d < -0.001) }' || fail "the constants changed nothing ($rms)"

# planar input: up = (cos tilt, -sin tilt, 0)
awk -F, 'BEGIN { OFS = ","; print "t_s,ax_g,ay_g,gz_dps" } NR > 1 { print $1, $2, $3, $7 }' "$work/10.csv" > "$work/planar.csv"
"$g" segment "$work/planar.csv" -o "$work/planar.out.csv"
awk -F, 'NR > 1 { t = $2 / 57.29577951308232; d = ($5 - cos(t)) ^ 2 + ($6 + sin(t)) ^ 2 + $7 ^ 2; if (d > w) w = d }
  END { exit !(w < 1e-10) }' "$work/planar.out.csv" || fail "planar up is not (cos tilt, -sin tilt, 0)"

printf 't_s,ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps\n0,0,0,1,0,0,0\n0.01,0,0,1,0,zz,0\n' > "$work/bad.csv"
rc=0; err=$("$g" segment "$work/bad.csv" 2>&1 >/dev/null) || rc=$?
[[ $rc == 3 && $err == *bad.csv:3:14:* ]] || fail "non-number: exit $rc, '$err'"
rc=0; err=$("$g" segment "$work/10.csv" --tau-acc-s -1 -o "$work/x.csv" 2>&1) || rc=$?
[[ $rc == 2 && $err == *tau_acc_s* ]] || fail "bad --tau-acc-s: exit $rc, '$err'"
sum=$(md5sum < "$work/planar.csv")
rc=0; "$g" segment "$work/planar.csv" -o "$work/planar.csv" 2>/dev/null || rc=$?
[[ $rc == 2 && $(md5sum < "$work/planar.csv") == "$sum" ]] || fail "-o onto the input: exit $rc"
rc=0; err=$("$g" eval --segment "$work/planar.csv" 2>&1) || rc=$?
[[ $rc == 3 && $err == *"no reference"* ]] || fail "eval --segment without a reference: exit $rc, '$err'"
echo "ok"
