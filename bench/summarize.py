#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Prints the Google Benchmark JSON of bench/run as a markdown table and checks issue 18's goals.

Every figure is the median over repetitions of a counter of bench_estimators.cpp; x_yardstick is
the ratio to the naive complementary filter measured interleaved, in the same process.
Usage: summarize.py portable.json [native.json [cli_bench.jsonl]]
"""
import json
import os
import sys


def load(path):
    if not os.path.exists(path):
        return None
    with open(path) as f:
        doc = json.load(f)
    rows = {}
    for b in doc["benchmarks"]:
        if b.get("aggregate_name") == "median":
            rows[b["run_name"]] = b
        elif "aggregate_name" not in b and b["run_name"] not in rows:
            rows[b["run_name"]] = b
    return doc.get("context", {}), rows


def table(title, rows):
    print(f"\n### {title}\n")
    print("| benchmark | ns/sample (median) | x yardstick | block p99.9 ns | block max ns | one-update p99.9 ns | one-update max ns |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for name, b in rows.items():
        one = b.get("one_p999_ns")
        onemax = b.get("one_max_ns")
        print(f"| {name} | {b['ns_per_sample']:.1f} | {b['x_yardstick']:.2f} | {b['block_p999_ns']:.0f} | "
              f"{b['block_max_ns']:.0f} | {'' if one is None else f'{one:.0f}'} | "
              f"{'' if onemax is None else f'{onemax:.0f}'} |")


def goal(label, value, limit, stretch=None, at_least=False):
    """One goal: its same-run figure and met / not met (at_least: the figure must reach the limit)."""
    if value is None:
        print(f"- {label}: not measured in this run")
        return
    ok = value >= limit if at_least else value <= limit
    extra = ""
    if stretch is not None:
        extra = f"; stretch <= {stretch}: {'met' if value <= stretch else 'not met'}"
    print(f"- {label}: {value:.2f} (goal {'>=' if at_least else '<='} {limit}: {'met' if ok else 'NOT MET'}{extra})")


def main():
    port = load(sys.argv[1])
    nat = load(sys.argv[2]) if len(sys.argv) > 2 else None
    if port is None:
        sys.exit(f"{sys.argv[1]}: no results")
    ctx, rows = port
    print(f"\nhost {ctx.get('host_name', '?')}, {ctx.get('num_cpus', '?')} CPUs at {ctx.get('mhz_per_cpu', '?')} MHz, "
          f"load {ctx.get('load_avg', '?')}")
    table("portable build (the flags the CLI is built with)", rows)
    if nat:
        table("native build (-march=native)", nat[1])

    def x(rs, name):
        b = rs.get(name) if rs else None
        return None if b is None else b["x_yardstick"]

    nrows = nat[1] if nat else None
    print("\n### Goals of issue 18 (ratios to the yardstick measured in the same run)\n")
    goal("1. method F, double, std::atan2 (paper-faithful), x yardstick", x(rows, "method/F/double/fast:0"), 1.5)
    goal("2. robust, double, per knee sample, x yardstick", x(rows, "method/robust/double"), 4.0)
    wide = rows.get("batch/double/method:5/fast:1/baseline:0")
    lanes = f" ({wide['lanes']:.0f} lanes)" if wide and "lanes" in wide else ""
    goal(f"3. batch F, double, fast_atan2, the shipped (portable) build{lanes}, x yardstick",
         x(rows, "batch/double/method:5/fast:1/baseline:0"), 0.5)
    base = x(rows, "batch/double/method:5/fast:1/baseline:1")
    if base is not None:
        print(f"  - for comparison: the same build's baseline lanes (BatchIsa::kBaseline) {base:.2f}; "
              f"the native build {x(nrows, 'batch/double/method:5/fast:1/baseline:0') or float('nan'):.2f}")
    cli = load_cli(sys.argv[3]) if len(sys.argv) > 3 else None
    if cli:
        goal("4. parse, x pandas.read_csv (without its import)", cli.get("parse_x_pandas"), 2.0, at_least=True)
        goal("4. estimate end to end, x pandas.read_csv alone", cli.get("estimate_x_pandas"), 1.0, at_least=True)
        goal("5. eval --jobs 2, x --jobs 1", cli.get("jobs2_x_jobs1"), 1.8, at_least=True)
    else:
        print("- 4. parse >= 2x pandas.read_csv, estimate end to end >= read_csv: not measured in this run "
              "(CLI_BENCH=1 bench/run, or bench/cli_bench.sh)")
        print("- 5. eval --jobs 2 >= 1.8x --jobs 1: not measured in this run (CLI_BENCH=1 bench/run)")
    worst = None
    for name, b in rows.items():
        one = b.get("one_p999_ns")
        if name.startswith("method/") and one:
            if worst is None or one > worst[1]:
                worst = (name, one)
    if worst is None:
        goal("6. p99.9 of a single update, every method, µs", None, 1.0)
    else:
        goal(f"6. p99.9 of a single update (TSC), the worst method ({worst[0]}), µs", worst[1] / 1000.0, 1.0)


def load_cli(path):
    """The JSON lines bench/cli_bench.sh wrote (CLI_BENCH=1 bench/run), as the goals' ratios."""
    if not os.path.exists(path):
        return None
    out = {}
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line.startswith("{"):
                continue
            d = json.loads(line)
            if "split" in d:
                pd_io = d["pandas_read_csv_s"] - d["python_import_s"]
                out["parse_x_pandas"] = d["split"]["parse_mb_s"] / (d["estimate_mb_s"] * d["estimate_s"] / pd_io)
                out["estimate_x_pandas"] = pd_io / d["estimate_s"]
            if "jobs1_s" in d:
                out["jobs2_x_jobs1"] = d["jobs1_s"] / d["jobs2_s"]
    return out

if __name__ == "__main__":
    main()
