#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Writes the bad-input corpus: one input file and one .expect file per case.

.expect lines: `args: ...` ({file} = the case's input, {out} = an output path in a fresh
directory, {good} = a valid trial), `exit: N`, any number of `stderr: fragment`. When the exit
code is not 0, the test also checks that {out} was not created. Run from this directory.
"""
import math

HEADER = "t_s,thigh_ax_g,thigh_ay_g,thigh_gz_dps,shank_ax_g,shank_ay_g,shank_gz_dps,ref_knee_deg"


def rows(n=80, t0=0.0, dt=0.01):
    out = []
    for k in range(n):
        t = t0 + k * dt
        th, sh = -60.0, 5.0
        out.append([t, math.cos(math.radians(th)), -math.sin(math.radians(th)), 0.3,
                    math.cos(math.radians(sh)), -math.sin(math.radians(sh)), -0.2, sh - th])
    return out


def fmt(r):
    return ",".join(f"{v:.6g}" for v in r)


def case(name, text, expect, ext="csv", binary=False):
    mode = "wb" if binary else "w"
    with open(f"{name}.{ext}", mode, **({} if binary else {"newline": ""})) as f:
        f.write(text)
    with open(f"{name}.expect", "w") as f:
        f.write(expect.strip() + "\n")


good = HEADER + "\n" + "\n".join(fmt(r) for r in rows()) + "\n"
case("good", good, "args: estimate {file} -o {out}\nexit: 0")

lines = [fmt(r) for r in rows()]
case("missing_column", HEADER.replace(",shank_gz_dps", "") + "\n" +
     "\n".join(",".join(l.split(",")[:6] + l.split(",")[7:]) for l in lines) + "\n",
     "args: estimate {file} -o {out}\nexit: 3\nstderr: missing_column.csv:1:1: missing column 'shank_gz_dps'")
case("duplicate_column", HEADER + ",thigh_ax_g\n" + "\n".join(l + ",1" for l in lines) + "\n",
     "args: estimate {file} -o {out}\nexit: 3\nstderr: duplicate column 'thigh_ax_g'")
bad = list(lines)
bad[1] = bad[1].replace(bad[1].split(",")[2], "abc", 1)
col = len(",".join(bad[1].split(",")[:2])) + 2
case("non_numeric", HEADER + "\n" + "\n".join(bad) + "\n",
     f"args: estimate {{file}} -o {{out}}\nexit: 3\nstderr: non_numeric.csv:3:{col}: thigh_ay_g: expected a number, found 'abc'")
nan = list(lines)
nan[10] = nan[10].replace(nan[10].split(",")[3], "nan", 1)
nan[11] = nan[11].replace(nan[11].split(",")[1], "inf", 1)
case("nan_inf", HEADER + "\n" + "\n".join(nan) + "\n",
     "args: estimate {file} -o {out}\nexit: 0\nstderr: nan_inf.csv:12:\nstderr: 2 empty, NaN or Inf sensor value(s)")
empty_cell = list(lines)
empty_cell[5] = ",".join(p if i != 6 else "" for i, p in enumerate(empty_cell[5].split(",")))
case("empty_cell", HEADER + "\n" + "\n".join(empty_cell) + "\n",
     "args: estimate {file} -o {out}\nexit: 0\nstderr: 1 empty, NaN or Inf sensor value(s)")
case("empty", "", "args: estimate {file} -o {out}\nexit: 3\nstderr: empty.csv:1:1: empty file")
case("blank_lines_only", "\n\n  \n", "args: estimate {file} -o {out}\nexit: 3\nstderr: no header row")
case("header_only", HEADER + "\n", "args: estimate {file} -o {out}\nexit: 3\nstderr: header_only.csv:2:1: no data rows")
case("single_row", HEADER + "\n" + lines[0] + "\n",
     "args: estimate {file} -o {out}\nexit: 3\nstderr: single data row gives no sample rate")
case("crlf", (HEADER + "\r\n" + "\r\n".join(lines) + "\r\n"), "args: estimate {file} -o {out}\nexit: 0")
case("bom", "\ufeff" + good, "args: estimate {file} -o {out}\nexit: 0")
case("no_final_newline", good.rstrip("\n"), "args: estimate {file} -o {out}\nexit: 0")
short = list(lines)
short[20] = ",".join(short[20].split(",")[:6])
case("ragged_short", HEADER + "\n" + "\n".join(short) + "\n",
     f"args: estimate {{file}} -o {{out}}\nexit: 3\nstderr: ragged_short.csv:22:{len(short[20]) + 1}: ragged row: 6 field(s), the header has 8")
long_ = list(lines)
long_[30] = long_[30] + ",7"
case("ragged_long", HEADER + "\n" + "\n".join(long_) + "\n",
     "args: estimate {file} -o {out}\nexit: 3\nstderr: ragged_long.csv:32:\nstderr: ragged row: more than the header's 8 fields")
back = [fmt(r) for r in rows()]
r = rows()
r[40][0] = r[38][0]
case("non_increasing_time", HEADER + "\n" + "\n".join(fmt(x) for x in r) + "\n",
     "args: estimate {file} -o {out}\nexit: 3\nstderr: non_increasing_time.csv:42:1: t_s: time must increase strictly")
r = rows()
r[3][0] = float("nan")
case("time_nan", HEADER + "\n" + "\n".join(fmt(x) for x in r) + "\n",
     "args: estimate {file} -o {out}\nexit: 3\nstderr: time_nan.csv:5:1: t_s: time must be a finite number")
gap = rows(40) + rows(40, t0=1000.0)
case("huge_gap", HEADER + "\n" + "\n".join(fmt(x) for x in gap) + "\n",
     "args: estimate {file} -o {out}\nexit: 0\nstderr: huge_gap.csv:42:1: 1 time gap(s) longer than 0.25 s")
r = rows()
r[50][3] = 150.0
case("gyro_out_of_range", HEADER + "\n" + "\n".join(fmt(x) for x in r) + "\n",
     "args: estimate {file} -o {out} --gyro-range-dps 100\nexit: 0\nstderr: gyro_out_of_range.csv:52:\nstderr: at or beyond the sensor range")
r = rows()
for x in r:
    for i in (1, 2, 4, 5):
        x[i] *= 9.80665 * 10
case("implausible_units", HEADER + "\n" + "\n".join(fmt(x) for x in r) + "\n",
     "args: estimate {file} -o {out}\nexit: 0\nstderr: implausible sensor value(s)\nstderr: --accel-unit")
q = list(lines)
q[2] = '"' + q[2]
case("unterminated_quote", HEADER + "\n" + "\n".join(q) + "\n",
     "args: estimate {file} -o {out}\nexit: 3\nstderr: unterminated_quote.csv:4:1: unterminated quoted field")
case("binary_garbage", bytes(range(256)) * 4, "args: estimate {file} -o {out}\nexit: 3\nstderr: binary_garbage.csv:", binary=True)
noref = HEADER.replace(",ref_knee_deg", "") + "\n" + "\n".join(",".join(l.split(",")[:7]) for l in lines) + "\n"
case("eval_no_reference", noref,
     "args: eval {file} -o {out}\nexit: 3\nstderr: missing column 'ref_knee_deg'")
case("bad_map", good, "args: estimate {file} -o {out} --map foo=bar\nexit: 2\nstderr: unknown column name 'foo'")
case("map_to_missing", good, "args: estimate {file} -o {out} --map thigh_gz_dps=gyro1\nexit: 3\nstderr: missing column 'gyro1' (mapped from thigh_gz_dps)")
case("bad_axes", good, "args: estimate {file} -o {out} --thigh-axes x=ax,y=ax\nexit: 2\nstderr: same sensor axis")
case("bad_param", good, "args: estimate {file} -o {out} --null-window-s -1\nexit: 2\nstderr: null_window_s = -1 is out of range")
case("bad_method", good, "args: estimate {file} -o {out} --method Q\nexit: 2\nstderr: unknown method 'Q'")
case("missing_file", good, "args: estimate {file}.does-not-exist -o {out}\nexit: 4\nstderr: cannot open")
case("bad_calibration", "cluster,axis,offset,scale\nthigh,ax,2048,0\n",
     "args: estimate {good} -o {out} --calibration {file}\nexit: 3\nstderr: bad_calibration.csv:2:15: expected a finite non-zero scale")
case("bad_results", '{"trial":"x","samples":3,"rows":[}\n',
     "args: summarize {file} -o {out}\nexit: 3\nstderr: bad_results.jsonl:1:", ext="jsonl")
# 6-axis knee trials (docs/conventions.md): some of the six extra columns only; a reflection as an axis map.
six_header = ("t_s,thigh_ax_g,thigh_ay_g,thigh_az_g,thigh_gx_dps,thigh_gy_dps,thigh_gz_dps,"
              "shank_ax_g,shank_ay_g,shank_az_g,shank_gx_dps,shank_gy_dps,shank_gz_dps")
six_rows = "\n".join(fmt([k * 0.01, 1, 0, 0, 0.1, 0.2, 0.3, 1, 0, 0, 0.1, 0.2, -0.2]) for k in range(80)) + "\n"
mixed_cols = [0, 1, 2, 3, 4, 6, 7, 8, 12]  # drops thigh_gy_dps, shank_az_g, shank_gx_dps, shank_gy_dps
case("six_axis_mixed", ",".join(six_header.split(",")[i] for i in mixed_cols) + "\n" +
     "\n".join(",".join(l.split(",")[i] for i in mixed_cols) for l in six_rows.splitlines()) + "\n",
     "args: estimate {file} -o {out}\nexit: 3\nstderr: six_axis_mixed.csv:1:1: a 6-axis file needs\n"
     "stderr: missing: thigh_gy_dps, shank_az_g, shank_gx_dps, shank_gy_dps")
case("six_axis_reflection", six_header + "\n" + six_rows,
     "args: estimate {file} -o {out} --thigh-axes x=-ay,y=ax,z=-gz\nexit: 2\nstderr: a reflection, not a rotation")
# 0.29 s, less than the 0.5 s initialisation window: nothing to score (issue 16 item 7).
case("eval_short_trial", HEADER + "\n" + "\n".join(fmt(r) for r in rows(n=30)) + "\n",
     "args: eval {file} -o {out}\nexit: 3\nstderr: eval_short_trial.csv:2:1: the trial lasts 0.29 s, less than the "
     "initialisation window\nstderr: nothing to score")
case("estimate_short_trial", HEADER + "\n" + "\n".join(fmt(r) for r in rows(n=30)) + "\n",
     "args: estimate {file} -o {out}\nexit: 0\nstderr: estimate_short_trial.csv: the trial lasts 0.29 s, less than "
     "the initialisation window")
