#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# End-to-end figures of the gyrogonio CLI, all in one run so that the ratios compare like with like:
#   1. `gyrogonio estimate` on a 10 M-row trial CSV: MB/s and rows/s, and its time split into
#      parsing and estimating (gyrogonio_cli_split: the CLI's own reader and estimator, in one
#      process) and writing (the end-to-end time minus those two)
#   2. pandas.read_csv (C engine) and numpy.loadtxt on the same file
#   3. `gyrogonio eval --jobs 1` and `--jobs 2` on 1 000 trials
#   4. peak RSS of `estimate` (/usr/bin/time -v) on inputs from 10 MB to 1 GB
# Usage: bench/cli_bench.sh [BUILD_DIR]   (default build/bench: `cmake --preset bench` with tools on)
# Environment: ROWS (default 10000000), REPS (default 3; medians), WORK (default BUILD_DIR/cli_bench),
#   TRIALS (default 1000), TRIAL_ROWS (default 3000: 30 s at 100 Hz), RSS_SIZES_MB (default "10 100 1000").
# Generated files stay in WORK (under build/, never committed). Prints JSON lines and a summary.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/.." && pwd)
build=${1:-$root/build/bench}
cli=$build/tools/gyrogonio
split=$build/bench/gyrogonio_cli_split
rows=${ROWS:-10000000}
reps=${REPS:-3}
trials=${TRIALS:-1000}
trial_rows=${TRIAL_ROWS:-3000}
work=${WORK:-$build/cli_bench}
py=$root/.venv/bin/python
mkdir -p "$work"

for b in "$cli" "$split"; do
  [[ -x $b ]] || { echo "missing $b: cmake --preset bench && cmake --build --preset bench" >&2; exit 1; }
done
# pandas into the project's .venv, as the comparison needs it (numpy comes with it).
if ! "$py" -c 'import pandas' 2>/dev/null; then "$root/.venv/bin/pip" install -q pandas; fi
[[ -x /usr/bin/time ]] || { echo "needs GNU time: apt-get install time" >&2; exit 1; }

echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//'), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "python: $("$py" -c 'import sys, pandas, numpy; print(sys.version.split()[0], "pandas", pandas.__version__, "numpy", numpy.__version__)')"

big=$work/trial_${rows}.csv
[[ -s $big ]] || "$split" gen "$rows" "$big"
mb=$("$py" -c "import os; print(os.path.getsize('$big') / 1e6)")
echo "input: $big, $rows rows, $mb MB"

median() { "$py" -c 'import sys, statistics; print(statistics.median(float(x) for x in sys.argv[1:]))' "$@"; }
secs() {  # wall seconds of a command; a failing command stops the whole script
  local t0 t1
  t0=$(date +%s.%N)
  "$@" > /dev/null || { echo "command failed (status $?): $*" >&2; kill -TERM $$; }
  t1=$(date +%s.%N)
  "$py" -c "print($t1 - $t0)"
}

# --- 1 and 2: interleaved repetitions, medians ------------------------------------------------
est=() pd=() np=()
for ((i = 0; i < reps; ++i)); do
  est+=("$(secs "$cli" estimate "$big" -o -)")
  pd+=("$(secs "$py" -c "import pandas as pd; pd.read_csv('$big', engine='c')")")
done
# numpy.loadtxt is ~4x slower than pandas: one run on the same file
np+=("$(secs "$py" -c "import numpy as np; np.loadtxt('$big', delimiter=',', skiprows=1)")")
py_start=$(secs "$py" -c "import pandas, numpy")
split_json=$("$split" split "$big" F)
est_s=$(median "${est[@]}") pd_s=$(median "${pd[@]}") np_s=$(median "${np[@]}")
"$py" - "$mb" "$rows" "$est_s" "$pd_s" "$np_s" "$py_start" "$split_json" <<'PY'
import json, sys
mb, rows, est, pd, np, start = map(float, sys.argv[1:7])
sp = json.loads(sys.argv[7])
# The Python figures include starting the interpreter and importing pandas/numpy; also shown without.
pd_io, np_io = pd - start, np - start
print(json.dumps({"write_s": est - sp["parse_s"] - sp["estimate_s"], "estimate_s": est, "estimate_mb_s": mb / est, "estimate_rows_s": rows / est,
                  "pandas_read_csv_s": pd, "pandas_mb_s": mb / pd, "pandas_mb_s_without_import": mb / pd_io,
                  "numpy_loadtxt_s": np, "numpy_mb_s": mb / np, "python_import_s": start, "split": sp}))
print(f"estimate end to end: {mb / est:.0f} MB/s, {rows / est / 1e6:.2f} M rows/s ({est:.2f} s)")
write = est - sp["parse_s"] - sp["estimate_s"]
print(f"  split: parse {sp['parse_s']:.2f} s ({sp['parse_mb_s']:.0f} MB/s, {sp['parse_ns_per_row']:.0f} ns/row), "
      f"estimate {sp['estimate_s']:.2f} s ({sp['estimate_ns_per_row']:.0f} ns/row), "
      f"write {write:.2f} s ({write / rows * 1e9:.0f} ns/row; the end-to-end time minus the other two)")
print(f"pandas.read_csv (C engine): {mb / pd:.0f} MB/s ({pd:.2f} s; {mb / pd_io:.0f} MB/s without the {start:.2f} s import)")
print(f"numpy.loadtxt: {mb / np:.0f} MB/s ({np:.2f} s)")
print(f"GOAL parse >= 2x pandas: {sp['parse_mb_s'] / (mb / pd_io):.2f}x (vs pandas without import) -> "
      f"{'MET' if sp['parse_mb_s'] >= 2 * mb / pd_io else 'NOT MET'}")
print(f"GOAL estimate end to end >= pandas.read_csv alone: {(mb / est) / (mb / pd_io):.2f}x -> "
      f"{'MET' if est <= pd_io else 'NOT MET'}")
PY

# --- 3: eval --jobs 1 | 2 on TRIALS trials ----------------------------------------------------
tdir=$work/trials_${trials}x${trial_rows}
if [[ ! -s $tdir/trial_$((trials - 1)).csv ]]; then
  mkdir -p "$tdir"
  "$split" gen "$trial_rows" "$tdir/trial_0.csv" --ref
  for ((i = 1; i < trials; ++i)); do cp "$tdir/trial_0.csv" "$tdir/trial_$i.csv"; done
fi
j1=() j2=()
for ((i = 0; i < reps; ++i)); do
  j1+=("$(secs "$cli" eval "$tdir" --jobs 1 --no-progress -o -)")
  j2+=("$(secs "$cli" eval "$tdir" --jobs 2 --no-progress -o -)")
done
j1_s=$(median "${j1[@]}") j2_s=$(median "${j2[@]}")
"$py" -c "
j1, j2 = $j1_s, $j2_s
print(f'eval on $trials trials of $trial_rows rows: --jobs 1 {j1:.2f} s, --jobs 2 {j2:.2f} s, speed-up {j1 / j2:.2f}x')
print(f'GOAL eval --jobs 2 >= 1.8x --jobs 1: {j1 / j2:.2f}x -> ' + ('MET' if j1 / j2 >= 1.8 else 'NOT MET'))
import json
print(json.dumps({'jobs1_s': j1, 'jobs2_s': j2, 'trials': $trials, 'trial_rows': $trial_rows}))
"

# --- 4: peak RSS of estimate as the input grows -----------------------------------------------
gb=$work/trial_1GB.csv
if [[ ! -s $gb ]]; then "$split" gen 17500000 "$gb"; fi  # ~1.02 GB
for size_mb in ${RSS_SIZES_MB:-10 100 1000}; do
  f=$work/prefix_${size_mb}MB.csv
  [[ -s $f ]] || head -c $((size_mb * 1000000)) "$gb" | head -n -1 > "$f"  # whole rows only
  rss=$( { /usr/bin/time -v "$cli" estimate "$f" -o - > /dev/null; } 2>&1 | awk -F: '/Maximum resident/ {gsub(/ /, "", $2); print $2}') ||
    { echo "estimate failed on $f" >&2; exit 1; }
  echo "estimate peak RSS on $(du -m "$f" | cut -f1) MB input: $((rss / 1024)) MB ($rss kB)"
  if [[ $size_mb == 1000 ]]; then
    if ((rss <= 65536)); then echo "GOAL peak RSS <= 64 MB on 1 GB: MET"; else echo "GOAL peak RSS <= 64 MB on 1 GB: NOT MET"; fi
  fi
done
