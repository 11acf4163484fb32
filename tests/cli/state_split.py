#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""A trial cut in two and run as two pieces, the second from the first's state (estimate --state-out,
--state-in), gives byte-identical output to the whole run: every method, every shipped trial, several
split points. Also: a state of other parameters, another method or a malformed file is refused with
the documented exit code and a message naming the difference or the file:line:column.

    state_split.py GYROGONIO DATA_DIR WORK_DIR
"""
import json
import shutil
import subprocess
import sys
from pathlib import Path

METHODS = ["A", "B", "C", "D", "E", "F", "acc", "robust"]


def run(args, expect=0):
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != expect:
        sys.exit(f"FAIL: {' '.join(map(str, args))}: exit {r.returncode} (expected {expect})\n{r.stderr}")
    return r


def main() -> int:
    exe, data, work = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    trials = sorted(p for p in data.glob("*.csv") if not p.name.endswith(".nulls.csv"))
    if len(trials) < 20:
        sys.exit(f"FAIL: only {len(trials)} trials in {data}")
    checked = 0
    for trial in trials:
        lines = trial.read_text().splitlines(keepends=True)
        header, rows = lines[0], lines[1:]
        n = len(rows)
        nulls = trial.with_name(trial.stem + ".nulls.csv")
        # Inside the initialisation window (with the rate given: a piece shorter than the 256 rows
        # the rate is probed from would find a slightly different median), and three later points.
        splits = [(20, ["--sample-rate-hz", "100"]), (300, []), (n // 2, []), (n - 7, [])]
        for method in METHODS:
            for k, extra in splits:
                d = work / f"{trial.stem}.{method}.{k}"
                d.mkdir()
                p1, p2 = d / "p1.csv", d / "p2.csv"
                p1.write_text(header + "".join(rows[:k]))
                p2.write_text(header + "".join(rows[k:]))
                if nulls.exists():
                    shutil.copy(nulls, d / "p1.nulls.csv")  # the second piece's nulls come from the state
                    shutil.copy(nulls, d / "whole.nulls.csv")
                whole = d / "whole.csv"
                shutil.copy(trial, whole)
                base = [exe, "estimate", "-m", method, *extra]
                run(base + [str(whole), "-o", str(d / "o.csv")])
                run(base + [str(p1), "-o", str(d / "o1.csv"), "--state-out", str(d / "s.json")])
                run(base + [str(p2), "-o", str(d / "o2.csv"), "--state-in", str(d / "s.json")])
                o = (d / "o.csv").read_bytes()
                o1 = (d / "o1.csv").read_bytes()
                o2 = (d / "o2.csv").read_bytes()
                second = o2.split(b"\n", 1)[1]  # the second piece's own header row
                if o1 + second != o:
                    sys.exit(f"FAIL: {trial.name} method {method} split at row {k}: pieces differ from the whole run")
                state = json.loads((d / "s.json").read_text())
                assert state["format"] == "gyrogonio-state" and state["version"] == 1 and state["method"] == method
                checked += 1
                shutil.rmtree(d)

    # Refusals, on one trial.
    trial = data / "walking.csv"
    s = work / "s.json"
    run([exe, "estimate", str(trial), "-m", "F", "-o", str(work / "o.csv"), "--state-out", str(s)])
    r = run([exe, "estimate", str(trial), "-m", "F", "--null-window-s", "0.5", "-o", str(work / "o2.csv"),
             "--state-in", str(s)], expect=2)
    if "thigh.null_window_s" not in r.stderr:
        sys.exit(f"FAIL: a state of another null_window_s: the message does not name it: {r.stderr}")
    r = run([exe, "estimate", str(trial), "-m", "E", "-o", str(work / "o2.csv"), "--state-in", str(s)], expect=2)
    if "method F" not in r.stderr:
        sys.exit(f"FAIL: a state of another method: {r.stderr}")
    r = run([exe, "estimate", str(trial), "-m", "F", "--sample-rate-hz", "200", "-o", str(work / "o2.csv"),
             "--state-in", str(s)], expect=2)
    if "sample_rate_hz" not in r.stderr:
        sys.exit(f"FAIL: a state of another rate: {r.stderr}")
    text = s.read_text().splitlines(keepends=True)
    bad = work / "bad.json"
    text[3] = text[3].replace('"F"', '"F"x')  # line 4: "method": "F"x,
    bad.write_text("".join(text))
    r = run([exe, "estimate", str(trial), "-m", "F", "-o", str(work / "o2.csv"), "--state-in", str(bad)], expect=3)
    if f"{bad}:4:" not in r.stderr:
        sys.exit(f"FAIL: a malformed state: no file:line:column: {r.stderr}")
    v2 = work / "v2.json"
    v2.write_text(s.read_text().replace('"version": 1', '"version": 2'))
    r = run([exe, "estimate", str(trial), "-m", "F", "-o", str(work / "o2.csv"), "--state-in", str(v2)], expect=3)
    if "version 2" not in r.stderr:
        sys.exit(f"FAIL: another version: {r.stderr}")
    # The output file is never the state it read, and a refused run leaves no output behind.
    if (work / "o2.csv").exists():
        sys.exit("FAIL: a refused run left its output")
    r = run([exe, "estimate", str(trial), "-m", "F", "-o", str(work / "o3.csv"), "--state-in", str(s),
             "--state-out", str(s)], expect=2)
    print(f"state_split: {checked} split runs byte-identical ({len(trials)} trials x {len(METHODS)} methods x 4 splits);"
          " refusals as documented")
    return 0


if __name__ == "__main__":
    sys.exit(main())
