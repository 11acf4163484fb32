#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""A lab's own recording (issue 16) goes through `estimate` and `eval` with only --map, unit and axis options.

    lab_recording.py GYROGONIO WORKDIR

The fixture is made here from the simulator's output (tests/cli/lab_csv.py): `;`, CRLF, a units row,
m/s², rad/s, a repeated time stamp, empty cells, the thigh board turned 90°, 1 kHz. Its canonical twin has
the same samples in the canonical layout. Checked:

- every method gives the twin's output: every number within 1e-6 (one unit in the sixth printed decimal:
  the unit conversions round-trip to within an ulp, which can move a rounded last digit by one), flags equal;
- against the simulator's own file (no empty cells) the knee is within 0.02 deg: each of the two empty
  sensor cells holds one 1 ms sample, at most |rate| x 1 ms (100 deg/s x 1 ms = 0.1 deg); measured 0.003-0.006;
- the warnings: the units row skipped, one repeated row dropped (named by line), the empty cell named by its
  column, and no plausibility warning once the options are right;
- each wrong option gives the plausibility warning that names the right one: no --accel-unit, no
  --gyro-unit, no --thigh-axes, time in milliseconds without --time-unit;
- --repeated-time error refuses the file at the repeated row; --time-unit ms reads a millisecond column
  (without it: exit 2, the windows do not fit 1 Hz, and the message suggests --time-unit ms).
"""
import csv
import io
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
MAP = ["--map", "t_s=time", "--map", "thigh_ax_g=ThighAccX", "--map", "thigh_ay_g=ThighAccY",
       "--map", "thigh_gz_dps=ThighGyroZ", "--map", "shank_ax_g=ShankAccX", "--map", "shank_ay_g=ShankAccY",
       "--map", "shank_gz_dps=ShankGyroZ", "--map", "ref_knee_deg=Goniometer"]
UNITS = ["--accel-unit", "mps2", "--gyro-unit", "rads"]
AXES = ["--thigh-axes", "x=ay,y=-ax,z=gz"]
FAILURES = []


def check(cond: bool, what: str) -> None:
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        FAILURES.append(what)


def run(exe: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([exe, *args], capture_output=True, text=True)


def table(text: str) -> list[dict]:
    return list(csv.DictReader(io.StringIO(text)))


def max_diff(a: list[dict], b: list[dict], columns: list[str]) -> float:
    return max(abs(float(x[c]) - float(y[c])) for x, y in zip(a, b) for c in columns)


def main() -> int:
    exe, work = sys.argv[1], Path(sys.argv[2])
    work.mkdir(parents=True, exist_ok=True)
    clean, lab, twin = work / "clean.csv", work / "lab.csv", work / "twin.csv"
    r = run(exe, "simulate", "--scenario", "sit-stand-sit", "--seed", "4", "--rate-hz", "1000", "-o", str(clean))
    if r.returncode != 0:
        sys.exit(f"simulate failed: {r.stderr}")
    subprocess.run([sys.executable, str(HERE / "lab_csv.py"), str(clean), str(lab), str(twin)], check=True)
    raw = lab.read_bytes()
    check(raw.count(b"\r\n") == raw.count(b"\n") and b";" in raw.splitlines()[0], "the fixture is ;-separated CRLF")

    numeric = ["knee_deg", "knee_vel_dps", "thigh_tilt_deg", "shank_tilt_deg", "thigh_rate_dps", "shank_rate_dps",
               "thigh_null_dps", "shank_null_dps"]
    for method in ["A", "B", "C", "D", "E", "F", "acc", "robust"]:
        a = run(exe, "estimate", str(lab), "-m", method, *MAP, *UNITS, *AXES)
        b = run(exe, "estimate", str(twin), "-m", method)
        check(a.returncode == 0 and b.returncode == 0, f"{method}: both read (exit {a.returncode}, {b.returncode})")
        ta, tb = table(a.stdout), table(b.stdout)
        check(len(ta) == len(tb) and len(ta) > 20000, f"{method}: {len(ta)} rows, the twin {len(tb)}")
        d = max_diff(ta, tb, numeric)
        check(d <= 1e-6 + 1e-12, f"{method}: lab vs canonical twin, max |difference| {d:.3g} <= 1e-6")
        check(all(x["flags"] == y["flags"] for x, y in zip(ta, tb)), f"{method}: flags equal")
        check([x["t_s"] for x in ta] == [x["t_s"] for x in tb], f"{method}: the same time stamps")
        if method in ("F", "robust"):
            c = table(run(exe, "estimate", str(clean), "-m", method).stdout)
            dk = max_diff(ta, c, ["knee_deg"])
            check(dk <= 0.02, f"{method}: lab vs the simulator's file (no empty cells), knee max {dk:.3g} <= 0.02 deg")
        if method == "F":
            err = a.stderr
            check("lab.csv:2: skipped a units row" in err, "the units row is skipped with a note")
            check("lab.csv:3003:1: 1 row(s) whose time repeats" in err, "one repeated row dropped, named by line")
            check("in column 'ShankGyroZ' (shank_gz_dps)" in err, "the empty cell's warning names its column")
            check("implausible" not in err, "no plausibility warning with the right options")
            check(len(err.strip().splitlines()) == 3, f"three warnings in all: {err!r}")

    # Each wrong option: the warning names the right one (the result itself is not changed by a warning).
    for dropped, expect in [(["--accel-unit", "mps2"], "--accel-unit mps2"), (["--gyro-unit", "rads"], "--gyro-unit rads"),
                            (AXES, "--thigh-axes")]:
        args = [x for x in [*UNITS, *AXES] if x not in dropped]
        r = run(exe, "estimate", str(lab), *MAP, *args, "-o", str(work / "wrong.csv"))
        check(r.returncode == 0 and expect in r.stderr, f"without {' '.join(dropped)}: a warning suggests {expect}")
        plausibility = [w for w in r.stderr.splitlines() if "implausible" in w or "magnitude" in w]
        check(len(plausibility) == 1, f"without {' '.join(dropped)}: one plausibility warning: {plausibility}")

    # The same through eval (a whole-trial reader): identical tables but for the trial's name.
    ea = run(exe, "eval", str(lab), *MAP, *UNITS, *AXES, "--format", "csv", "--methods", "F,robust")
    eb = run(exe, "eval", str(twin), "--format", "csv", "--methods", "F,robust")
    def cells(text: str, name: str) -> list:
        return [c for line in text.replace(name, "T").splitlines() for c in line.split(",")]

    ca, cb = cells(ea.stdout, str(lab)), cells(eb.stdout, str(twin))

    def close(x: str, y: str) -> bool:
        try:
            return abs(float(x) - float(y)) <= 1e-9 * max(1.0, abs(float(y)))
        except ValueError:
            return x == y

    check(ea.returncode == 0 and len(ca) == len(cb) > 10 and all(close(x, y) for x, y in zip(ca, cb)),
          "eval: the lab file's table equals the twin's (relative 1e-9: the unit conversions' last bits)")

    # --repeated-time error, --delimiter given, --time-unit ms.
    r = run(exe, "estimate", str(lab), *MAP, *UNITS, *AXES, "--repeated-time", "error", "-o", str(work / "x.csv"))
    check(r.returncode == 3 and "lab.csv:3003:1: t_s: time must increase strictly" in r.stderr,
          f"--repeated-time error: exit 3 at the repeated row ({r.stderr.strip()})")
    r = run(exe, "estimate", str(lab), *MAP, *UNITS, *AXES, "--delimiter", ",", "-o", str(work / "x.csv"))
    check(r.returncode == 3 and "missing column 'time'" in r.stderr, "--delimiter , : the header is one column")
    lines = lab.read_bytes().decode().split("\r\n")
    ms = [lines[0], lines[1]]
    for line in lines[2:]:
        if line:
            t, rest = line.split(";", 1)
            ms.append(f"{float(t) * 1000:.3f};{rest}")
    lab_ms = work / "lab_ms.csv"
    lab_ms.write_bytes(("\r\n".join(ms) + "\r\n").encode())
    a = run(exe, "estimate", str(lab_ms), *MAP, *UNITS, *AXES, "--time-unit", "ms")
    b = run(exe, "estimate", str(twin))
    check(a.returncode == 0 and max_diff(table(a.stdout), table(b.stdout), numeric) <= 1e-6,
          "--time-unit ms: the same angles")
    r = run(exe, "estimate", str(lab_ms), *MAP, *UNITS, *AXES, "-o", str(work / "x.csv"))
    # 1 kHz in ms read as seconds is 1 Hz: no window of the method fits, refused with the hint.
    check(r.returncode == 2 and "--time-unit ms reads it as 1000 Hz" in r.stderr,
          f"milliseconds read as seconds: exit 2, --time-unit ms suggested ({r.stderr.strip()})")

    # One configuration file for every subcommand (issue 16 item 3): top-level keys shared, sections per
    # subcommand, another subcommand's key ignored, a command-line --map added to the file's map.
    ini = work / "lab.ini"
    terms = [MAP[i + 1] for i in range(0, len(MAP), 2)]
    ini.write_text("; the lab's layout\n" + "".join(f"map = {t}\n" for t in terms) +
                   "accel-unit = mps2\ngyro-unit = rads\nthigh-axes = x=ay,y=-ax,z=gz\nmethods = F,robust\n"
                   "[estimate]\nmethod = robust\n[eval]\ncutoffs = none\n")
    direct = run(exe, "estimate", str(lab), "-m", "robust", *MAP, *UNITS, *AXES)
    viacfg = run(exe, "estimate", str(lab), "--config", str(ini))
    check(viacfg.returncode == 0 and viacfg.stdout == direct.stdout,
          f"config: estimate from the file equals the options ({viacfg.stderr.strip()[:200]})")
    partial = work / "partial.ini"
    partial.write_text("".join(f"map = {t}\n" for t in terms if not t.startswith("shank_gz_dps")) +
                       "accel-unit = mps2\ngyro-unit = rads\nthigh-axes = x=ay,y=-ax,z=gz\n[estimate]\nmethod = robust\n")
    added = run(exe, "estimate", str(lab), "--config", str(partial), "--map", "shank_gz_dps=ShankGyroZ")
    check(added.returncode == 0 and added.stdout == direct.stdout, "config: a command-line --map adds to the file's map")
    ev = run(exe, "eval", str(lab), "--config", str(ini), "--format", "csv")
    evd = run(exe, "eval", str(lab), *MAP, *UNITS, *AXES, "--methods", "F,robust", "--cutoffs", "none", "--format", "csv")
    check(ev.returncode == 0 and ev.stdout == evd.stdout, "config: eval takes the shared keys and its [eval] section")
    for text, expect in [("bogus = 1\n", "unknown option 'bogus'"),
                         ("[estimate]\nmethods = F\n", "another subcommand's"),
                         ("[nosuch]\nmethod = F\n", "[nosuch] is not a subcommand")]:
        bad = work / "bad.ini"
        bad.write_text(text)
        r = run(exe, "estimate", str(twin), "--config", str(bad), "-o", str(work / "x.csv"))
        check(r.returncode == 2 and expect in r.stderr, f"config: {text.strip()!r} is exit 2, '{expect}'")
    sec = work / "sec.ini"
    sec.write_text("method = A\n[estimate]\nmethod = B\n")
    check(run(exe, "estimate", str(twin), "--config", str(sec)).stdout == run(exe, "estimate", str(twin), "-m", "B").stdout,
          "config: a section's key wins over the top level's")
    check(run(exe, "estimate", str(twin), "--config", str(sec), "-m", "C").stdout ==
          run(exe, "estimate", str(twin), "-m", "C").stdout, "config: the command line wins over both")

    print(f"{len(FAILURES)} failure(s)")
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
