#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Prints the Google Benchmark JSON of bench/run as a markdown table and checks issue 7's goals.

Every figure is the median over repetitions of a counter of bench_estimators.cpp; x_yardstick is
the ratio to the naive complementary filter measured interleaved, in the same process.
Usage: summarize.py portable.json [native.json]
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


def goal(label, value, limit, stretch=None):
    if value is None:
        print(f"- {label}: not measured")
        return
    verdict = "MET" if value <= limit else "NOT MET"
    extra = ""
    if stretch is not None:
        extra = f"; stretch <= {stretch}: {'met' if value <= stretch else 'not met'}"
    print(f"- {label}: {value:.2f} (goal <= {limit}: {verdict}{extra})")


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
    print("\n### Goals of issue 7 (ratios in the same run)\n")
    goal("scalar method F, double, std::atan2 (paper-faithful), x yardstick", x(rows, "method/F/double/fast:0"), 2.0, 1.5)
    goal("scalar method F, double, fast_atan2, x yardstick", x(rows, "method/F/double/fast:1"), 2.0, 1.5)
    goal("batch method F, double, fast_atan2, portable build, x yardstick", x(rows, "batch/double/method:5/fast:1"), 0.5)
    goal("batch method F, double, fast_atan2, native build, x yardstick", x(nrows, "batch/double/method:5/fast:1"), 0.5)
    goal("batch method B, double, fast_atan2, native build, x yardstick", x(nrows, "batch/double/method:1/fast:1"), 0.5)


if __name__ == "__main__":
    main()
