#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Writes a simulator trial as a lab's own recording would look (issue 16), and its canonical twin.

    lab_csv.py CANONICAL.csv LAB.csv TWIN.csv

LAB.csv: `time;ThighAccX;ThighAccY;ThighGyroZ;ShankAccX;ShankAccY;ShankGyroZ;Goniometer`, a units row under
the header, `;` between fields, CRLF line ends, accelerations in m/s², rates in rad/s, the thigh board
rotated 90° about its z axis (ThighAccX = -ay, ThighAccY = ax of the segment's axes: read back with
`--thigh-axes x=ay,y=-ax,z=gz`), one row repeated with the same time stamp written differently
(`2.999000` after `2.999`), and empty cells: three in Goniometer and one in each of two sensor columns.

TWIN.csv: the canonical layout of the same samples (the repeated row once, the same sensor cells empty), so
`estimate` on either must give the same angles. Only the standard library: the fixture is made in the
test from the simulator's output, never committed.
"""
import csv
import math
import sys

G = 9.80665
RAD_PER_DEG = math.pi / 180.0
# Rows (0-based data rows of the input) whose cells are emptied, and which column.
EMPTY_GONIO = (40, 1200, 5000)
EMPTY_SENSOR = {2500: "shank_gz_dps", 7000: "thigh_ax_g"}
REPEAT_AFTER_T = 2.999  # this row is written twice, the second time as "2.999000"


def main() -> int:
    src, lab_path, twin_path = sys.argv[1:4]
    with open(src, newline="") as f:
        rows = list(csv.DictReader(f))
    repeated = [i for i, r in enumerate(rows) if abs(float(r["t_s"]) - REPEAT_AFTER_T) < 1e-9]
    if len(repeated) != 1:
        sys.exit(f"lab_csv.py: no sample at t = {REPEAT_AFTER_T} s in {src} (a 1 kHz trial of at least 3 s?)")
    lab_header = ["time", "ThighAccX", "ThighAccY", "ThighGyroZ", "ShankAccX", "ShankAccY", "ShankGyroZ", "Goniometer"]
    twin_header = ["t_s", "thigh_ax_g", "thigh_ay_g", "thigh_gz_dps", "shank_ax_g", "shank_ay_g", "shank_gz_dps",
                   "ref_knee_deg"]
    with open(lab_path, "w", newline="") as lab, open(twin_path, "w", newline="") as twin:
        lab.write(";".join(lab_header) + "\r\n")
        lab.write(";".join(["s", "m/s^2", "m/s^2", "rad/s", "m/s^2", "m/s^2", "rad/s", "deg"]) + "\r\n")
        twin.write(",".join(twin_header) + "\n")
        for i, r in enumerate(rows):
            v = {k: r[k] for k in twin_header}
            if i in EMPTY_SENSOR:
                v[EMPTY_SENSOR[i]] = ""
            if i in EMPTY_GONIO:
                v["ref_knee_deg"] = ""
            twin.write(",".join(v[k] for k in twin_header) + "\n")

            def acc(name: str) -> str:
                return "" if v[name] == "" else repr(float(v[name]) * G)

            def gyro(name: str) -> str:
                return "" if v[name] == "" else repr(float(v[name]) * RAD_PER_DEG)

            # Rotated thigh board: sensor x = -(segment y), sensor y = segment x.
            thigh_x = "" if v["thigh_ay_g"] == "" else repr(-float(v["thigh_ay_g"]) * G)
            thigh_y = acc("thigh_ax_g")
            cells = [v["t_s"], thigh_x, thigh_y, gyro("thigh_gz_dps"), acc("shank_ax_g"), acc("shank_ay_g"),
                     gyro("shank_gz_dps"), v["ref_knee_deg"]]
            lab.write(";".join(cells) + "\r\n")
            if i == repeated[0]:
                cells[0] = repr(float(v["t_s"]))
                lab.write(";".join(cells) + "\r\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
