#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""`noise --format json` holds exactly the figures of `noise --format csv`, and is valid JSON.

    noise_json.py GYROGONIO SOURCE_DIR
"""
import csv
import io
import json
import math
import subprocess
import sys
from pathlib import Path


def main():
    g, src = sys.argv[1], Path(sys.argv[2])
    trials = [str(src / "data" / "quiet_standing.csv"), str(src / "data" / "quiet_standing_fes.csv")]
    j = json.loads(subprocess.run([g, "noise", *trials, "--format", "json"], check=True, capture_output=True,
                                  text=True).stdout)
    c = list(csv.DictReader(io.StringIO(subprocess.run([g, "noise", *trials, "--format", "csv"], check=True,
                                                      capture_output=True, text=True).stdout)))
    failures = 0
    if (j["trials_without_fes"], j["trials_with_fes"], j["method"]) != (1, 1, "B"):
        print(f"FAIL: header {j['trials_without_fes']}, {j['trials_with_fes']}, {j['method']}")
        failures += 1
    if len(j["residuals"]) != len(c) or len(c) != 48:
        print(f"FAIL: {len(j['residuals'])} JSON rows, {len(c)} CSV rows (expected 48)")
        failures += 1
    for a, b in zip(j["residuals"], c):
        cut = None if b["cutoff_hz"] == "none" else float(b["cutoff_hz"])
        same = (a["group"], a["signal"], a["quantity"], a["cutoff_hz"], a["n"]) == (
            b["group"], b["signal"], b["quantity"], cut, int(b["n"]))
        same = same and math.isclose(a["mean"], float(b["mean"]), rel_tol=1e-12)
        same = same and (a["sd"] is None) == (b["sd"] == "")
        if not same:
            print(f"FAIL: {a} against {b}")
            failures += 1
    print(f"{'FAILED' if failures else 'passed'}: {len(c)} rows compared")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
