#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Writes tests/lib/eval_trial_expected.hpp from what `gyrogonio eval` reports for one shipped trial.

    gen_eval_trial_expected.py GYROGONIO > tests/lib/eval_trial_expected.hpp

Runs `gyrogonio eval data/able_sit_stand_sit_01.csv --results FILE` (the default options) in the
project's root and prints its JSON line as C++ numbers (Python's repr: shortest round-trip decimals, so
exact). tests/lib/test_eval_api.cpp evaluates the same trial through the library and expects these.
Re-run after an intended change to the estimators, the evaluation or data/.
"""
import json
import os
import subprocess
import sys
import tempfile

root = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
trial = "data/able_sit_stand_sit_01.csv"
with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "r.jsonl")
    subprocess.run([sys.argv[1], "eval", trial, "--results", out], cwd=root, check=True, stdout=subprocess.DEVNULL)
    with open(out) as f:
        r = json.loads(f.readline())
cols = ["angle_ref", "vel_ref", "angle_raw", "vel_raw", "angle_true", "vel_true"]
print("""// SPDX-License-Identifier: MIT
// `gyrogonio eval data/able_sit_stand_sit_01.csv --results FILE` (the default options): the JSON line
// it wrote, as numbers (shortest round-trip decimals, so exact). tests/lib/test_eval_api.cpp
// evaluates the same trial through the library and expects these. Written by
// tests/golden/gen_eval_trial_expected.py: re-run it after an intended change to the estimators, the
// evaluation or data/.
#pragma once

#include <cstddef>

namespace eval_trial_expected {
""")
print(f'inline constexpr const char* kStem = "{os.path.splitext(os.path.basename(trial))[0]}";')
print(f"inline constexpr std::size_t kSamples = {r['samples']};")
print(f"inline constexpr double kRateHz = {float(r['rate_hz'])!r};")
print(f"inline constexpr double kDurationS = {float(r['duration_s'])!r};")
print("struct Row { const char* row; double v[6]; };  // " + ", ".join(cols))
print("inline constexpr Row kRows[] = {")
for row in r["rows"]:
    print(f'  {{"{row["row"]}", {{' + ", ".join(repr(float(row[c])) for c in cols) + "}},")
print("};\n\n}  // namespace eval_trial_expected")
