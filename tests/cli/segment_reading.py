# SPDX-License-Identifier: MIT
"""`gyrogonio segment` and `eval --segment` read a lab's single-segment file with the reading options
of the knee commands (issue 16 item 1): `;` delimiter, CRLF, a units row, time in milliseconds, a
repeated time stamp. The lab file and a clean canonical file hold the same samples; the test asserts
that segment's output is byte-identical for both, that eval --segment scores both the same, that each
option's warning or error says what it should, and that a wrong time unit is refused naming --time-unit.

The segment's motion is analytic: a rotation about the sensor's z axis at a known rate with gravity
seen by the accelerometer, so the clean file needs no simulator.

Usage: segment_reading.py GYROGONIO WORK_DIR
"""
import math
import os
import subprocess
import sys

exe, work = sys.argv[1], sys.argv[2]
os.makedirs(work, exist_ok=True)
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def run(*args):
    return subprocess.run([exe, *args], capture_output=True, text=True)


# 20 s at 100 Hz: still 2 s, then a tilt swinging 40 deg about z at 0.5 Hz; world up in sensor axes
# is (cos tilt, -sin tilt, 0) (docs/conventions.md), the accelerometer reads it (in g) at rest and
# nearly so in a slow swing, the gyro the tilt rate.
rows = []
for k in range(2000):
    t = k / 100
    m = max(0.0, t - 2.0)
    tilt = 40.0 * math.sin(2 * math.pi * 0.5 * m)
    rate = 40.0 * 2 * math.pi * 0.5 * math.cos(2 * math.pi * 0.5 * m) if t > 2.0 else 0.0
    th = math.radians(tilt)
    rows.append((k, math.cos(th), -math.sin(th), 0.0, 0.0, 0.0, rate, math.cos(th), -math.sin(th), 0.0,
                 1 if t > 2.0 else 0))

cols = "ax_g,ay_g,az_g,gx_dps,gy_dps,gz_dps,ref_up_x,ref_up_y,ref_up_z,movement".split(",")
clean = os.path.join(work, "clean.csv")
with open(clean, "w", newline="") as f:
    f.write("t_s," + ",".join(cols) + "\n")
    for r in rows:
        f.write(f"{r[0] / 100:.2f}," + ",".join(f"{v:.9g}" for v in r[1:]) + "\n")

# The lab's form: ';', CRLF, a units row, time in ms, row 500 written twice.
lab = os.path.join(work, "lab.csv")
with open(lab, "w", newline="") as f:
    f.write("t_s;" + ";".join(cols) + "\r\n")
    f.write("ms;g;g;g;deg/s;deg/s;deg/s;-;-;-;-\r\n")
    for r in rows:
        line = f"{r[0] * 10};" + ";".join(f"{v:.9g}" for v in r[1:]) + "\r\n"
        f.write(line)
        if r[0] == 500:
            f.write(line)

for method in ("inclination", "inclination-offline", "robust"):
    a = run("segment", clean, "-m", method, "-o", os.path.join(work, f"clean.{method}.csv"))
    b = run("segment", lab, "-m", method, "--time-unit", "ms", "-o", os.path.join(work, f"lab.{method}.csv"))
    check(a.returncode == 0 and b.returncode == 0, f"{method}: both read (exit {a.returncode}, {b.returncode}: {b.stderr.strip()})")
    with open(os.path.join(work, f"clean.{method}.csv"), "rb") as fa, open(os.path.join(work, f"lab.{method}.csv"), "rb") as fb:
        check(fa.read() == fb.read(), f"{method}: the lab file gives byte-identical output to the clean file")
    check("lab.csv:2: skipped a units row" in b.stderr, f"{method}: the units row is named in a warning")
    check("1 row(s) whose time repeats" in b.stderr and "lab.csv:504:1" in b.stderr,
          f"{method}: the repeated row is counted and the first named (line 504)")
    check("units row" not in a.stderr and "repeats" not in a.stderr,
          f"{method}: the clean file reads without a reading warning ({a.stderr.strip()})")

# eval --segment scores both alike.
ea = run("eval", "--segment", clean, "--format", "csv")
eb = run("eval", "--segment", lab, "--time-unit", "ms", "--format", "csv")
strip = lambda out: [l.split(",", 1)[1] for l in out.strip().splitlines()[1:]]
check(ea.returncode == 0 and eb.returncode == 0 and strip(ea.stdout) == strip(eb.stdout) and len(strip(ea.stdout)) == 2,
      f"eval --segment: the same figures for both files ({strip(ea.stdout)} vs {strip(eb.stdout)})")
rms = float(strip(ea.stdout)[0].split(",")[2])
check(rms < 1.0, f"eval --segment: inclination within 1 deg of the analytic up on the swing ({rms:.3f})")

# Errors: a repeated time refused on request, milliseconds read as seconds refused naming --time-unit,
# a units row taken as data when it is not skipped is named with its line and column.
e = run("segment", lab, "--time-unit", "ms", "--repeated-time", "error", "-o", os.path.join(work, "x.csv"))
check(e.returncode == 3 and "lab.csv:504:1" in e.stderr and "--repeated-time drop" in e.stderr,
      f"--repeated-time error: exit 3 at lab.csv:504:1 ({e.returncode}: {e.stderr.strip()})")
e = run("segment", lab, "-o", os.path.join(work, "x.csv"))
check(e.returncode == 3 and "--time-unit ms" in e.stderr, f"time in ms read as s: exit 3 naming --time-unit ms ({e.stderr.strip()})")
e = run("segment", lab, "--time-unit", "ms", "--delimiter", ",", "-o", os.path.join(work, "x.csv"))
check(e.returncode == 3 and "lab.csv:1:1" in e.stderr, f"--delimiter , on a ';' file: exit 3 at the header ({e.stderr.strip()})")
check(not os.path.exists(os.path.join(work, "x.csv")), "no output left by a refused run")
e = run("segment", lab, "--time-unit", "h", "-o", os.path.join(work, "x.csv"))
check(e.returncode == 2 and "--time-unit" in e.stderr, f"--time-unit h: exit 2 naming the option ({e.stderr.strip()})")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("all checks passed")
