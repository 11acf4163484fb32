#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The accuracy table of docs/robust.md: every method on every trial of a `gyrogonio simulate --set`
directory, RMS error of knee angle and angular velocity against the simulator's truth columns.

    gyrogonio simulate --set paper --out SET
    tests/robust/accuracy_table.py --gyrogonio path/to/gyrogonio SET
    gyrogonio simulate --from-manifest tests/robust/extra_trials.manifest --out EXTRA
    tests/robust/accuracy_table.py --gyrogonio path/to/gyrogonio --manifest tests/robust/extra_trials.manifest EXTRA

Each trial is estimated with `gyrogonio estimate --method M`, given the sensor ranges its manifest
line states (so saturation is flagged the same way for every method). Trials are grouped by the
name before their number. Output: a Markdown table, mean over the group's trials.
"""
import argparse
import csv
import math
import os
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor

METHODS = ["A", "B", "C", "D", "E", "F", "acc", "robust"]


def manifest_ranges(path):
    ranges = {}
    with open(path) as f:
        for line in f:
            if line.startswith("#") or " -o " not in line:
                continue
            out = line.split(" -o ")[1].strip()
            g = re.search(r"--gyro-range-dps (\S+)", line)
            a = re.search(r"--accel-range-g (\S+)", line)
            ranges[out] = (g.group(1) if g else "inf", a.group(1) if a else "inf")
    return ranges


def read_cols(path, names):
    with open(path) as f:
        r = csv.DictReader(f)
        cols = {n: [] for n in names}
        for row in r:
            for n in names:
                cols[n].append(float(row[n]))
    return cols


def rms(a, b):
    s, n = 0.0, 0
    for x, y in zip(a, b):
        if math.isfinite(x) and math.isfinite(y):
            d = x - y
            s += d * d
            n += 1
    return math.sqrt(s / n) if n else float("nan")


def run(exe, trial, method, ranges, tmp):
    out = os.path.join(tmp, f"{os.path.basename(trial)}.{method}.csv")
    g, a = ranges
    subprocess.run([exe, "estimate", trial, "--method", method, "--gyro-range-dps", g, "--accel-range-g", a,
                    "-o", out], check=True, stderr=subprocess.DEVNULL)
    est = read_cols(out, ["knee_deg", "knee_vel_dps"])
    os.remove(out)
    return est


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--gyrogonio", required=True)
    ap.add_argument("-j", "--jobs", type=int, default=2)
    ap.add_argument("--manifest", help="the simulate lines of the trials (default: SET_DIR/manifest.txt)")
    ap.add_argument("--pooled", action="store_true", help="end with a row 'all (N)': the mean over every trial")
    ap.add_argument("set_dir")
    args = ap.parse_args()
    ranges = manifest_ranges(args.manifest or os.path.join(args.set_dir, "manifest.txt"))
    trials = sorted(t for t in ranges if os.path.exists(os.path.join(args.set_dir, t)))
    results = {}  # (group, method) -> list of (angle, vel)
    with tempfile.TemporaryDirectory() as tmp, ThreadPoolExecutor(args.jobs) as pool:
        for t in trials:
            path = os.path.join(args.set_dir, t)
            truth = read_cols(path, ["true_knee_deg", "true_knee_vel_dps"])
            group = re.sub(r"(_\d+)?\.csv$", "", t)
            futs = {m: pool.submit(run, args.gyrogonio, path, m, ranges[t], tmp) for m in METHODS}
            for m, fu in futs.items():
                e = fu.result()
                results.setdefault((group, m), []).append(
                    (rms(e["knee_deg"], truth["true_knee_deg"]), rms(e["knee_vel_dps"], truth["true_knee_vel_dps"])))
    groups = list(dict.fromkeys(g for g, _ in results))
    print("| scenario (trials) | " + " | ".join(METHODS) + " |")
    print("|---|" + "---|" * len(METHODS))
    for g in groups:
        n = len(results[(g, METHODS[0])])
        cells = []
        best = min(sum(x[0] for x in results[(g, m)]) / n for m in METHODS)
        for m in METHODS:
            v = results[(g, m)]
            ang = sum(x[0] for x in v) / n
            vel = sum(x[1] for x in v) / n
            s = f"{ang:.2f} / {vel:.1f}"
            cells.append(f"**{s}**" if ang == best else s)
        print(f"| {g} ({n}) | " + " | ".join(cells) + " |")
    if args.pooled:
        n = sum(len(results[(g, METHODS[0])]) for g in groups)
        mean = {m: [sum(x[k] for g in groups for x in results[(g, m)]) / n for k in (0, 1)] for m in METHODS}
        best = min(mean[m][0] for m in METHODS)
        cells = [(f"**{mean[m][0]:.2f} / {mean[m][1]:.1f}**" if mean[m][0] == best else f"{mean[m][0]:.2f} / {mean[m][1]:.1f}")
                 for m in METHODS]
        print(f"| all ({n}) | " + " | ".join(cells) + " |")
    print()
    print("RMS error against the simulator's truth, mean over the trials: angle (deg) / velocity (deg/s); "
          "bold = lowest angle error.")


if __name__ == "__main__":
    sys.exit(main())
