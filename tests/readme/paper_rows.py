#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The README's comparison with the paper's Tables 1, 3 and 4 ("The paper's findings on the shipped
trials"), printed as its Markdown rows so that tests/readme/check_tables.py holds every figure.

    paper_rows.py GYROGONIO [DATA_DIR]      (DATA_DIR default data/)

The gyrogonio rows are `gyrogonio eval --format json` on the shipped trials (mean RMS against the
goniometer processed as in §3.1, accelerometers unfiltered: --cutoffs none). The paper's rows are
its published means (Williamson & Andrews 2001, Tables 1, 3 and 4), printed as published so that the
table compares like with like; they are citations, not results of this project.
"""
import glob
import json
import os
import subprocess
import sys

exe = sys.argv[1]
data = sys.argv[2] if len(sys.argv) > 2 else "data"


def summary(pattern, methods):
    files = sorted(f for f in glob.glob(os.path.join(data, pattern)) if not f.endswith(".nulls.csv"))
    if not files:
        sys.exit(f"paper_rows.py: no trial matches {os.path.join(data, pattern)}")
    r = subprocess.run([exe, "eval", *files, "--methods", methods, "--cutoffs", "none", "--format", "json"],
                       capture_output=True, text=True, check=True)
    return len(files), {row["row"]: row for row in json.loads(r.stdout)["summary"]}


def f(v, digits=2):
    return f"{v:.{digits}f}"


def mean(rows, key, metric):
    return rows[key][metric]["mean"]


# Table 3: model sit-stand
n3, t3 = summary("model_sit_stand_*.csv", "B,C,E,F,acc")
# Table 4: FES sit-stand-sit (the paper has no B, C rows there)
n4, t4 = summary("fes_sit_stand_sit_*.csv", "E,F,acc")
# Table 1: single-segment sweeps, every method
n1, t1 = summary("model_sweep_*.csv", "A,B,C,D,E,F")

print("| | accel angle (°) | B | C | E | F | gyro velocity (°/s) | accel velocity (°/s) |")
print("|---|---|---|---|---|---|---|---|")
print("| Table 3, model sit–stand: paper (6 manoeuvres) | 2.42 | 2.49 | 2.50 | 2.07 | 2.12 | 2.29 | 12.22 |")
print(f"| Table 3: gyrogonio on `data/model_sit_stand_*` ({n3}) | {f(mean(t3, 'acc', 'angle_ref'))} | "
      + " | ".join(f(mean(t3, m, "angle_ref")) for m in "BCEF")
      + f" | {f(mean(t3, 'F', 'vel_ref'))} | {f(mean(t3, 'acc', 'vel_ref'))} |")
print("| Table 4, paraplegic with FES (right leg): paper | 2.7 | – | – | 2.1 | 2.1 | 12 | 28 |")
print(f"| Table 4: gyrogonio on `data/fes_sit_stand_sit_*` ({n4}) | {f(mean(t4, 'acc', 'angle_ref'))} | – | – | "
      + " | ".join(f(mean(t4, m, "angle_ref")) for m in "EF")
      + f" | {f(mean(t4, 'F', 'vel_ref'))} | {f(mean(t4, 'acc', 'vel_ref'), 1)} (unfiltered) |")
print()
print("| Table 1 (single segment, cluster A) | A | B | C | D | E | F |")
print("|---|---|---|---|---|---|---|")
print("| paper | 28 | 0.7 | 0.7 | 7 | 0.7 | 0.8 |")
print(f"| gyrogonio on `data/model_sweep_*` ({n1}) | " + " | ".join(f(mean(t1, m, "angle_ref")) for m in "ABCDEF") + " |")
