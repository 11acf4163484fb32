#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Instructions per knee sample of every method, two trees of the library side by side, counted by
# callgrind (independent of the machine's load; a proxy for time, not time itself).
#   bench/compare_trees.sh OLD_REV [NEW_INCLUDE_DIR]     e.g. bench/compare_trees.sh d892163
# Builds bench/instr_count.cpp against `git archive OLD_REV include` and against include/ (or the
# given folder), runs each method over 50 000 and 100 000 samples and prints the difference per sample
# (so the set-up is not counted; batchF: per trial-sample of its 4 trials) and the ratio new / old.
# Counted inside instr_count's estimate_all() only: the estimator, not the synthesis of the trial
# (before 2026-12-22 the synthesis' ~770 instructions per sample were in every figure).
# Built as the CLI is (-O3, no -march): in a tree with batch.hpp's AVX2 dispatch, batchF runs it here.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
old_rev=$1
new_inc=${2:-$here/include}
# shellcheck source=bench/build_trees.sh
source "$here/bench/build_trees.sh"
build_trees "$here" "$old_rev" "$new_inc"
# Only inside estimate_all (instr_count.cpp): the trial's synthesis is not counted.
ir() {
  valgrind --tool=callgrind --callgrind-out-file=/dev/null '--toggle-collect=estimate_all*' "$@" 2>&1 |
    grep -o "Collected : [0-9]*" | grep -o "[0-9]*$"
}
printf "%-8s %14s %14s %8s\n" method old_ir/sample new_ir/sample ratio
for m in A B C D E F acc robust batchF; do
  o1=$(ir "$work/ic_old" $m 50000); o2=$(ir "$work/ic_old" $m 100000)
  n1=$(ir "$work/ic_new" $m 50000); n2=$(ir "$work/ic_new" $m 100000)
  per=$([[ $m = batchF ]] && echo 200000 || echo 50000)  # batchF: 4 trials at once, per trial-sample
  python3 -c "o=($o2-$o1)/$per; n=($n2-$n1)/$per; print(f'{\"$m\":<8} {o:14.1f} {n:14.1f} {n/o:8.4f}')"
done
