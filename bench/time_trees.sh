#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Wall time per knee sample of every method, two trees of the library timed interleaved in the same
# run (the time companion of compare_trees.sh's instruction counts; issue 11's "same-run benchmark
# ratios: no estimator slower than before by more than 3 %").
#   bench/time_trees.sh OLD_REV [NEW_INCLUDE_DIR]      e.g. bench/time_trees.sh d892163
# Environment: ROUNDS (default 40), SAMPLES (knee samples per pass, default 100000), REPS (passes
#   per run, default 5), METHODS (default: static:A..F static:acc static:robust F batchF),
#   BAR (default 1.03), KEEP (a folder: keep the raw times there as times.tsv).
# Builds bench/instr_count.cpp against `git archive OLD_REV include` and against include/ (or the
# given folder) as the CLI is built (-O3 -DNDEBUG, no -march). Each round runs, for every method, the
# old build and the new one (old first in odd rounds, new first in even ones), each one process of
# REPS passes over the same synthetic trial; a run's time is its fastest pass (the least disturbed
# by the other processes on the machine), and a round's figure is new / old. Printed per method:
# the median over rounds of new / old, its interquartile range, a 95 % confidence interval of the
# median (order statistics, distribution-free), and the verdict against BAR: "met" when the whole
# interval is at or under BAR, "NOT met" when it is all over BAR, "unclear" when it straddles BAR.
# static:M is the estimator through its own type (the library's API); F is method F through
# AnyKneeEstimator (the CLI's runtime choice); batchF is estimate_batch, per trial-sample of 4 trials.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
old_rev=$1
new_inc=${2:-$here/include}
rounds=${ROUNDS:-40}
samples=${SAMPLES:-100000}
reps=${REPS:-5}
methods=${METHODS:-static:A static:B static:C static:D static:E static:F static:acc static:robust F batchF}
bar=${BAR:-1.03}
# shellcheck source=bench/build_trees.sh
source "$here/bench/build_trees.sh"
build_trees "$here" "$old_rev" "$new_inc"
echo "time_trees: $old_rev vs $new_inc; $rounds rounds x {$methods}, $samples samples x $reps passes per run"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'); load at start: $(cut -d' ' -f1-3 /proc/loadavg)"
fastest() {  # binary method -> the fastest pass's ns per sample
  "$1" "$2" "$samples" "$reps" | python3 -c "import sys; f=sys.stdin.read().split('#')[0].split()[1:]; print(min(map(float, f)))"
}
times=$work/times.tsv
printf "round\tmethod\told_ns\tnew_ns\n" > "$times"
start=$(date +%s)
for ((r = 1; r <= rounds; ++r)); do
  for m in $methods; do
    if ((r % 2)); then o=$(fastest "$work/ic_old" "$m"); n=$(fastest "$work/ic_new" "$m")
    else n=$(fastest "$work/ic_new" "$m"); o=$(fastest "$work/ic_old" "$m"); fi
    printf "%d\t%s\t%s\t%s\n" "$r" "$m" "$o" "$n" >> "$times"
  done
  ((r % 10)) || echo "  round $r, $(( $(date +%s) - start )) s, load $(cut -d' ' -f1 /proc/loadavg)" >&2
done
echo "load at end: $(cut -d' ' -f1-3 /proc/loadavg); $(( $(date +%s) - start )) s"
[[ -n ${KEEP:-} ]] && mkdir -p "$KEEP" && cp "$times" "$KEEP/times.tsv"
python3 - "$times" "$bar" <<'EOF'
import csv, math, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1]), delimiter="\t"))
bar = float(sys.argv[2])
def q(xs, p):  # linear interpolation between order statistics
    xs = sorted(xs); i = p * (len(xs) - 1); lo = math.floor(i)
    return xs[lo] + (xs[min(lo + 1, len(xs) - 1)] - xs[lo]) * (i - lo)
def median_ci(xs):  # the order statistics that bracket the median with >= 95 % (binomial, n >= 6)
    xs = sorted(xs); n = len(xs)
    cdf = lambda k: sum(math.comb(n, i) for i in range(k + 1)) / 2**n
    k = max([k for k in range(n // 2) if cdf(k) <= 0.025] or [0])
    return xs[k], xs[n - 1 - k]
print(f"{'method':<14} {'old ns':>8} {'new ns':>8} {'new/old':>8} {'IQR':>15} {'95% CI of median':>17}  verdict (bar {bar})")
for m in dict.fromkeys(r["method"] for r in rows):
    sel = [r for r in rows if r["method"] == m]
    o = [float(r["old_ns"]) for r in sel]; n = [float(r["new_ns"]) for r in sel]
    ratio = [b / a for a, b in zip(o, n)]
    lo, hi = median_ci(ratio)
    verdict = "met" if hi <= bar else ("NOT met" if lo > bar else "unclear")
    print(f"{m:<14} {statistics.median(o):8.1f} {statistics.median(n):8.1f} {statistics.median(ratio):8.3f} "
          f"{q(ratio, .25):7.3f}-{q(ratio, .75):.3f} {lo:8.3f}-{hi:.3f}  {verdict}")
EOF
