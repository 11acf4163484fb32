#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""estimate TRIALS... -o DIR and --format sto (ctest estimate_many_sto; issue 16, item 4).

    estimate_many_sto.py GYROGONIO SOURCE_DIR WORK_DIR

Many trials: one output per trial in DIR, named after the trial, byte for byte what the one-trial
form writes, for any --jobs; refusals (exit 2, nothing written) when DIR is an input directory or a
file, two trials map to one name, an output would be an input, -o is missing, standard input is a
trial, or --state-in/--state-out is given.
.sto: read here by OpenSim's rules for storage files, not by gyrogonio's writer: a name line,
key=value lines with version=1, nRows (data rows), nColumns (time included), inDegrees=yes, then
endheader; one tab-separated label line starting with `time`; rows of tab-separated numbers, time
increasing. The columns must equal the CSV's (same trial, same method) to the CSV's six decimals.
"""
import csv
import math
import shutil
import subprocess
import sys
from pathlib import Path

G, SRC, WORK = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
shutil.rmtree(WORK, ignore_errors=True)
WORK.mkdir(parents=True)
failures = []


def run(*args, ok=True, stdin=None):
    r = subprocess.run([G, *map(str, args)], cwd=SRC, capture_output=True, text=True, stdin=stdin)
    if ok and r.returncode != 0:
        raise SystemExit(f"{args}: exit {r.returncode}: {r.stderr}")
    return r


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def read_sto(path):
    """OpenSim storage file, version 1, by the documented rules; raises ValueError on a violation."""
    lines = Path(path).read_text().split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    name = lines[0]
    if "=" in name or not name.strip():
        raise ValueError(f"first line must be the name, got {name!r}")
    header = {}
    i = 1
    while lines[i].strip() != "endheader":
        key, sep, value = lines[i].partition("=")
        if not sep:
            raise ValueError(f"header line {i + 1} is not key=value: {lines[i]!r}")
        header[key.strip()] = value.strip()
        i += 1
    labels = lines[i + 1].split("\t")
    rows = [[float(x) for x in line.split("\t")] for line in lines[i + 2:]]
    if header.get("version") != "1":
        raise ValueError(f"version {header.get('version')!r}")
    if header.get("inDegrees") not in ("yes", "no"):
        raise ValueError(f"inDegrees {header.get('inDegrees')!r}")
    if labels[0] != "time":
        raise ValueError(f"first label {labels[0]!r}")
    if int(header["nColumns"]) != len(labels):
        raise ValueError(f"nColumns {header['nColumns']} for {len(labels)} labels")
    if int(header["nRows"]) != len(rows):
        raise ValueError(f"nRows {header['nRows']} for {len(rows)} rows")
    for k, r in enumerate(rows):
        if len(r) != len(labels):
            raise ValueError(f"row {k + 1} has {len(r)} values for {len(labels)} labels")
        if k and not r[0] > rows[k - 1][0]:
            raise ValueError(f"time does not increase at row {k + 1}")
    return name, header, labels, rows


# --- many trials -------------------------------------------------------------------------------
trials = ["data/walking.csv", "data/pendulum.csv", "data/stand_to_sit.csv"]
out1 = WORK / "j1"
run("estimate", *trials, "-m", "robust", "-o", out1, "--jobs", "1")
out2 = WORK / "j2"
run("estimate", *trials, "-m", "robust", "-o", out2, "--jobs", "2")
for t in trials:
    stem = Path(t).stem
    single = WORK / f"{stem}.single.csv"
    run("estimate", t, "-m", "robust", "-o", single)
    want = single.read_bytes()
    check((out1 / f"{stem}.csv").read_bytes() == want, f"{stem}: -o DIR --jobs 1 equals the one-trial output")
    check((out2 / f"{stem}.csv").read_bytes() == want, f"{stem}: -o DIR --jobs 2 equals the one-trial output")
check(sorted(p.name for p in out1.iterdir()) == sorted(Path(t).stem + ".csv" for t in trials),
      "one output per trial, named after it, nothing else")
r = run("estimate", *trials, "-o", WORK / "j3", ok=False)
check(r.returncode == 0 and "wrote 3 file(s)" in r.stderr, "a summary line on stderr")
check(r.stdout == "", "nothing on stdout")
# a directory as the input expands to its trials; --format sto gives .sto names
d = WORK / "in"
d.mkdir()
for t in trials[:2]:
    shutil.copy(SRC / t, d)
run("estimate", d, "-o", WORK / "sto_dir", "--format", "sto")
check(sorted(p.name for p in (WORK / "sto_dir").iterdir()) == ["pendulum.sto", "walking.sto"],
      "a directory of trials, --format sto: TRIAL.sto each")


def refused(args, what, needle):
    before = {p: p.read_bytes() for p in d.rglob("*") if p.is_file()}
    r = run("estimate", *args, ok=False)
    after = {p: p.read_bytes() for p in d.rglob("*") if p.is_file()}
    check(r.returncode == 2 and needle in r.stderr and before == after,
          f"refused: {what} (exit {r.returncode}: {r.stderr.strip()[:140]})")


refused([d, "-o", d], "-o DIR is the input directory", "is the input directory")
refused([d / "walking.csv", d / "pendulum.csv", "-o", d], "outputs over the inputs (-o the trials' directory)",
        "refusing to overwrite an input")
(d / "sub").mkdir()
shutil.copy(SRC / "data/walking.csv", d / "sub")
refused([d / "walking.csv", d / "sub" / "walking.csv", "-o", WORK / "dup"], "two trials, one output name",
        "would both be written to")
check(not (WORK / "dup").exists(), "a refusal creates no directory")
refused([d / "walking.csv", d / "pendulum.csv", "-o", d / "walking.csv"], "-o a file for several trials",
        "is a file")
refused([d / "walking.csv", d / "pendulum.csv"], "several trials without -o", "need -o DIR")
refused([d / "walking.csv", "-", "-o", WORK / "x"], "standard input among several trials", "standard input")
refused([d / "walking.csv", d / "pendulum.csv", "-o", WORK / "x", "--state-out", WORK / "s.json"],
        "--state-out with several trials", "--state-in/--state-out")
# a link to an input as DIR's output: WORK/links/walking.csv is a hard link to the trial
links = WORK / "links"
links.mkdir()
(links / "walking.csv").hardlink_to(d / "walking.csv")
refused([d / "walking.csv", d / "pendulum.csv", "-o", links], "an output that is a hard link to an input",
        "refusing to overwrite an input")

# --- .sto ----------------------------------------------------------------------------------------
for t, method, extra in [("data/walking.csv", "F", []), ("data/pendulum.csv", "robust", ["--convention", "included"])]:
    stem = Path(t).stem
    sto = WORK / f"{stem}.sto"
    mot = WORK / f"{stem}.mot"
    csvf = WORK / f"{stem}.{method}.csv"
    run("estimate", t, "-m", method, *extra, "-o", sto)
    run("estimate", t, "-m", method, *extra, "-o", mot)
    run("estimate", t, "-m", method, *extra, "-o", csvf)
    try:
        name, header, labels, rows = read_sto(sto)
    except (ValueError, KeyError, IndexError) as e:
        check(False, f"{stem}.sto reads by OpenSim's rules: {e}")
        continue
    check(True, f"{stem}.sto reads by OpenSim's rules ({len(rows)} rows, {len(labels)} columns)")
    check(name == stem, f"{stem}.sto: the name line is the trial's stem ({name!r})")
    check(header.get("inDegrees") == "yes", f"{stem}.sto: inDegrees=yes")
    check(mot.read_bytes() == sto.read_bytes(), f"{stem}: -o .mot implies the same format")
    with open(csvf) as f:
        ref = list(csv.DictReader(f))
    check(len(rows) == len(ref), f"{stem}: as many rows as the CSV ({len(rows)} / {len(ref)})")
    want_labels = ["time", "knee_deg", "knee_vel_dps", "thigh_tilt_deg", "shank_tilt_deg", "thigh_rate_dps",
                   "shank_rate_dps"]
    check(labels == want_labels, f"{stem}: columns {labels}")
    worst = 0.0
    for s, c in zip(rows, ref):
        worst = max(worst, abs(s[0] - float(c["t_s"])))
        for k, lab in enumerate(labels[1:], start=1):
            worst = max(worst, abs(s[k] - float(c[lab])))
    check(worst <= 5e-7, f"{stem}: every value equals the CSV's to its six decimals (max diff {worst:.2g})")
    knee = [r[1] for r in rows]
    check(all(math.isfinite(v) for v in knee), f"{stem}: knee angles finite")
# --format csv overrides the extension; --format sto to stdout
r = run("estimate", "data/walking.csv", "--format", "csv", "-o", WORK / "forced.sto")
check((WORK / "forced.sto").read_text().startswith("t_s,knee_deg"), "--format csv wins over a .sto name")
r = run("estimate", "data/walking.csv", "--format", "sto")
check(r.stdout.startswith("walking\nversion=1\n"), "--format sto to standard output")
# time that does not increase: the dropped sample is left out of the .sto (OpenSim needs increasing time)
rows_in = (SRC / "data/walking.csv").read_text().splitlines()
dup = rows_in[:200] + [rows_in[199]] + rows_in[200:400]
(WORK / "dup_time.csv").write_text("\n".join(dup) + "\n")
r = run("estimate", WORK / "dup_time.csv", "-o", WORK / "dup_time.sto", ok=False)
if r.returncode == 0:
    try:
        _, _, _, rows = read_sto(WORK / "dup_time.sto")
        want = len(dup) - 2  # the header and the repeated row
        check(len(rows) == want, f"a repeated time stamp: the dropped row is left out ({len(rows)} rows, {want} expected)")
        times = [row[0] for row in rows]
        check(all(b > a for a, b in zip(times, times[1:])), "a repeated time stamp: time increases in the .sto")
    except ValueError as e:
        check(False, f"a repeated time stamp: {e}")
else:
    check(r.returncode == 3, f"a repeated time stamp: refused as input data (exit {r.returncode})")

if failures:
    print(f"{len(failures)} check(s) failed", file=sys.stderr)
    sys.exit(1)
print("all checks passed")
