#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""report on IMU-only trials and a 10-minute 1 kHz trial, checked in headless Chromium (ctest
report_imu; issue 16, item 5).

    report_imu.py GYROGONIO SOURCE_DIR WORK_DIR

IMU only (no ref_knee_deg): the report is written, has no tables and no error panels, and has per
trial the angle, velocity, nulls and flags panels; --methods chooses the plotted methods (robust
included), each named in the legend. A 10-minute 1 kHz trial: event markers that would overlap
are aggregated, so the file stays under 1 MB and no plot has more markers than its width allows.
The sizes docs/cli.md quotes are re-measured here (within 5 %; the marker count exactly).
Headless Chromium (when installed; otherwise these checks are skipped with a message) loads each
report with no console error, and its DOM has every SVG of the file.
"""
import csv
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

G, SRC, WORK = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
DOC = (SRC / "docs" / "cli.md").read_text()
shutil.rmtree(WORK, ignore_errors=True)
WORK.mkdir(parents=True)
failures = []


def run(*args):
    r = subprocess.run([G, *map(str, args)], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"{args}: exit {r.returncode}: {r.stderr}")
    return r


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def imu_only(src, dst):
    """The trial without its reference and truth columns: what an IMU-only recording has."""
    with open(src) as f, open(dst, "w", newline="") as g:
        r = csv.DictReader(f)
        keep = [c for c in r.fieldnames if c == "t_s" or c.startswith(("thigh_", "shank_"))]
        w = csv.DictWriter(g, keep, extrasaction="ignore", lineterminator="\n")
        w.writeheader()
        for row in r:
            w.writerow(row)


walk = WORK / "walk.csv"
run("simulate", "--scenario", "walking", "--seed", "3", "--gyro-range-dps", "400", "-o", walk)
walk_imu = WORK / "walk_imu.csv"
imu_only(walk, walk_imu)
rep1 = WORK / "imu.html"
run("report", walk_imu, "-o", rep1)
h = rep1.read_text()
check("<table" not in h, "IMU only: no tables")
check("difference from the reference" not in h, "IMU only: no error panels")
for panel in ["(A) knee angle", "(B) knee angular velocity", "(C) gyro nulls", "(D) rest and flags"]:
    check(panel in h, f"IMU only: panel {panel}")
check("no reference (IMU only)" in h, "IMU only: the trial is said to have no reference")
check(">F<" in h and ">robust<" in h, "IMU only, no --methods: F and robust plotted")
check("robust thigh at rest" in h, "the flags panel shows robust's rest")
rep2 = WORK / "imu_methods.html"
run("report", walk_imu, "--methods", "B,E,robust", "-o", rep2)
h2 = rep2.read_text()
check(all(f">{m}<" in h2 for m in ["B", "E", "robust"]) and ">F<" not in h2, "--methods B,E,robust: those plotted")
# a reference trial with --methods robust: angle with the reference and robust's difference
rep3 = WORK / "ref_robust.html"
run("report", walk, "--methods", "F,robust", "-o", rep3)
h3 = rep3.read_text()
check("robust - ref" in h3 and "<table" in h3, "with a reference, --methods F,robust: tables and robust - ref")

# 10 minutes at 1 kHz
long = WORK / "long.csv"
run("simulate", "--scenario", "walking", "--seed", "5", "--gyro-range-dps", "400", "--rate-hz", "1000",
    "--duration-s", "600", "-o", long)
long_imu = WORK / "long_imu.csv"
imu_only(long, long_imu)
rep4 = WORK / "long.html"
run("report", long_imu, "--methods", "F,robust", "-o", rep4)
size = rep4.stat().st_size
print(f"10-minute 1 kHz IMU-only report: {size} bytes")
check(size < 1_000_000, f"10-minute 1 kHz report under 1 MB ({size} bytes)")
h4 = rep4.read_text()
for svg in re.findall(r"<svg.*?</svg>", h4, re.S):
    markers = len(re.findall(r"<path d=\"M[-0-9.]+,25 ", svg))
    check(markers <= 2 * 91, f"a plot has {markers} event markers: at most 2 colours x 910 px / 10 px")
check(" x" in h4 and "from" in h4, "aggregated markers say how many events and their span")
m = re.search(r"10-minute 1 kHz IMU-only walking trial with\s+`--methods F,robust` \(600 001 samples, ([0-9 ]+) auto-resets\)"
              r" gives (\d+) kB", DOC)
check(m is not None and abs(size / 1000 - int(m.group(2))) <= 0.05 * int(m.group(2)),
      f"docs/cli.md's size of the 10-minute report ({m and m.group(2)} kB) is the measured {size / 1000:.0f} kB")
resets = int(re.search(r"(\d+) auto-reset", h4).group(1))
check(m is not None and int(m.group(1).replace(" ", "")) == resets, f"docs/cli.md's auto-reset count is {resets}")

# the still 20-minute trial of docs/cli.md (the same rows as tests/reliability's trial_csv(120000))
still = WORK / "still20.csv"
with open(still, "w") as f:
    d = math.pi / 180
    th, sh = 10 * d, 40 * d
    f.write("t_s,thigh_ax_g,thigh_ay_g,thigh_gz_dps,shank_ax_g,shank_ay_g,shank_gz_dps,ref_knee_deg\n")
    for i in range(120000):
        w = 1e-4 * math.sin(0.37 * i)
        f.write("%.10g,%.9f,%.9f,0.4,%.9f,%.9f,-0.3,%.6f\n" % (i / 100.0, math.cos(th) + w, -math.sin(th), math.cos(sh),
                                                             -math.sin(sh) + w, 30.0))
rep5 = WORK / "still20.html"
run("report", still, "--methods", "E,F", "-o", rep5)
h5 = rep5.read_text()
n5 = h5.count("</title></path>")
m = re.search(r"gives (\d+) markers and (\d+) kB, in", DOC)
check(m is not None and int(m.group(1)) == n5, f"docs/cli.md's marker count of the still trial is the measured {n5}")
check(m is not None and abs(len(h5) / 1000 - int(m.group(2))) <= 0.05 * int(m.group(2)),
      f"docs/cli.md's size of the still trial's report is the measured {len(h5) / 1000:.0f} kB")

# headless Chromium
chromium = shutil.which("chromium") or shutil.which("chromium-browser")
if not chromium:
    print("SKIP headless Chromium checks: chromium is not installed (apt-get install chromium; docs/cli.md)")
else:
    def load(page):
        cmd = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
               "--enable-logging=stderr", "--v=0", "--virtual-time-budget=5000", "--dump-dom", page.resolve().as_uri()]
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        return r, [l for l in r.stderr.splitlines() if "CONSOLE" in l or "Uncaught" in l]

    # positive control: a page that throws is caught by the same check
    bad = WORK / "throws.html"
    bad.write_text('<!DOCTYPE html><html><body><script>throw new Error("boom")</script></body></html>\n')
    _, errs = load(bad)
    check(any("boom" in l for l in errs), "control: a page that throws shows its error to this check")
    for rep in [rep1, rep2, rep3, rep4]:
        cmd = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
               "--enable-logging=stderr", "--v=0", "--virtual-time-budget=5000", "--dump-dom", rep.resolve().as_uri()]
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        console_errors = [l for l in r.stderr.splitlines() if "CONSOLE" in l or "Uncaught" in l]
        n_svg_file = rep.read_text().count("<svg")
        n_svg_dom = r.stdout.count("<svg")
        check(r.returncode == 0, f"chromium loads {rep.name} (exit {r.returncode})")
        check(not console_errors, f"{rep.name}: no console or JavaScript error ({console_errors[:2]})")
        check(n_svg_dom == n_svg_file and n_svg_file > 0, f"{rep.name}: the DOM has all {n_svg_file} SVGs ({n_svg_dom})")
    png = WORK / "long.png"
    subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                    f"--screenshot={png}", "--window-size=1100,1400", rep4.resolve().as_uri()],
                   capture_output=True, timeout=120)
    check(png.exists() and png.stat().st_size > 10_000, "a screenshot of the long report is drawn")

if failures:
    print(f"{len(failures)} check(s) failed", file=sys.stderr)
    sys.exit(1)
print("all checks passed")
