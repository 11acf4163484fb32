#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""6-axis knee files through the command line (issue 14), scored here from the files' own columns.

1. Simulated knees (`simulate --imu 6axis`, walking, 20 seeds): the boards at a random mounting
   against the same motion measured with aligned boards (the same sensor errors in segment axes,
   --errors-frame segment): knee within 0.2 deg RMS for -m robust and method F, the hinge axes
   identified within 2 deg of the truth columns; a control reading the mounted boards with z as
   the hinge is far off. The aligned boards against the true knee angle are held too.
2. One 6-axis file end to end through `gyrogonio estimate`: the columns, one stderr line naming the
   axes, --map / units / 3-axis maps / calibration giving the same knee, bad and mixed input
   refused with the file and the missing columns, bad hinge axes refused, `eval` on 6-axis files.
3. Real data (the BROAD 6-axis trials, a real hand-held IMU with its real noise, bias and 3-D
   motion): a knee whose thigh board is the real IMU and whose shank board is the same IMU turned
   about a stated hinge axis by a known flexion angle and mounted at another orientation. Scored
   against that known angle, and (mounted against aligned) as in 1; the planar path as a control.

Usage: knee_cli.py GYROGONIO SHARED_REAL_DATA_DIR WORK_DIR
"""
import csv
import gzip
import math
import os
import re
import subprocess
import sys
from pathlib import Path

G, REAL, WORK = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
WORK.mkdir(parents=True, exist_ok=True)
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        failures.append(what)


def run(args, expect=0):
    p = subprocess.run([G] + [str(a) for a in args], capture_output=True, text=True)
    if expect is not None and p.returncode != expect:
        sys.exit(f"FAIL: gyrogonio {' '.join(map(str, args))}: exit {p.returncode}, expected {expect}\n{p.stderr}")
    return p


def read(path):
    with open(path, newline="") as f:
        r = csv.reader(f)
        head = next(r)
        cols = {h: [] for h in head}
        for row in r:
            for h, v in zip(head, row):
                cols[h].append(float(v))
    return cols


def write(path, cols, order):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(order)
        for i in range(len(cols[order[0]])):
            w.writerow([repr(cols[h][i]) if isinstance(cols[h][i], float) else cols[h][i] for h in order])


def rms(a, b, keep):
    d = [math.remainder(x - y, 360.0) ** 2 for x, y, k in zip(a, b, keep) if k]
    return math.sqrt(sum(d) / len(d))


def angle(u, v):
    c = sum(x * y for x, y in zip(u, v)) / math.sqrt(sum(x * x for x in u) * sum(y * y for y in v))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


AXES = re.compile(r"thigh \(([-0-9.]+), ([-0-9.]+), ([-0-9.]+)\), shank \(([-0-9.]+), ([-0-9.]+), ([-0-9.]+)\)")

# --- 1. simulated mountings -------------------------------------------------------------------
worst = {"robust": 0.0, "F": 0.0}
worst_early = 0.0
figures = {}
worst_axis = worst_truth = worst_board = 0.0
for seed in range(1, 21):
    files = {}
    for mount in ("aligned", "random"):
        f = WORK / f"sim_{seed}_{mount}.csv"
        run(["simulate", "--imu", "6axis", "--scenario", "walking", "--seed", seed, "--duration-s", 40,
             "--mounting", mount, "--errors-frame", "segment", "-o", f])
        files[mount] = f
    truth = read(files["random"])
    knee0 = truth["true_knee_deg"][0]  # the walking scenario's start pose: the knee's angle there
    # Scored from 15 s on: the walk starts after 2 s of standing, too short a rest for the gyro bias
    # (2 deg/s per axis at most), which the inclination estimator then learns in motion (tau 10 s);
    # the 5-15 s transient is reported, not held to the bar.
    keep = [t >= 15.0 for t in truth["t_s"]]
    early = [5.0 <= t < 15.0 for t in truth["t_s"]]
    out = {}
    for mount, f in files.items():
        for m in ("robust", "F"):
            o = WORK / f"sim_{seed}_{mount}_{m}.out.csv"
            p = run(["estimate", f, "-m", m, "--robust-align", "--robust-align-knee-deg", knee0, "-o", o])
            out[mount, m] = read(o)["knee_deg"]
            lines = [l for l in p.stderr.splitlines() if "6-axis input" in l]
            if mount == "random" and m == "robust":
                check(len(lines) == 1, f"seed {seed}: stderr names the 6-axis path once")
                a = [float(x) for x in AXES.search(lines[0]).groups()]
                et = angle(a[:3], [truth[f"true_thigh_hinge_{c}"][0] for c in "xyz"])
                es = angle(a[3:], [truth[f"true_shank_hinge_{c}"][0] for c in "xyz"])
                worst_axis = max(worst_axis, et, es)
                check(et < 2.0 and es < 2.0, f"seed {seed}: hinge axes {et:.3f}, {es:.3f} deg from the truth")
    for m in ("robust", "F"):
        r = rms(out["random", m], out["aligned", m], keep)
        worst[m] = max(worst[m], r)
        check(r < 0.2, f"seed {seed}: {m} at a random mounting {r:.4f} deg RMS from aligned boards")
    worst_early = max(worst_early, rms(out["random", "robust"], out["aligned", "robust"], early))
    tr = rms(out["aligned", "robust"], truth["true_knee_deg"], keep)
    worst_truth = max(worst_truth, tr)
    check(tr < 1.0, f"seed {seed}: robust, aligned boards, {tr:.3f} deg RMS from the true knee angle")
    if seed <= 5:
        # the same seeds with the sensor errors in each board's own axes (physical): reported
        fb = {}
        for mount in ("aligned", "random"):
            f = WORK / f"simb_{seed}_{mount}.csv"
            run(["simulate", "--imu", "6axis", "--scenario", "walking", "--seed", seed, "--duration-s", 40,
                 "--mounting", mount, "-o", f])
            o = WORK / f"simb_{seed}_{mount}.out.csv"
            run(["estimate", f, "-m", "robust", "--robust-align", "--robust-align-knee-deg", knee0, "-o", o])
            fb[mount] = read(o)["knee_deg"]
        worst_board = max(worst_board, rms(fb["random"], fb["aligned"], keep))
    if seed == 1:
        o = WORK / "sim_1_random_z.out.csv"
        run(["estimate", files["random"], "-m", "robust", "--robust-align", "--robust-align-knee-deg", knee0,
             "--thigh-hinge-axis", "0,0,1", "--shank-hinge-axis", "0,0,1", "-o", o])
        c = rms(read(o)["knee_deg"], out["aligned", "robust"], keep)
        check(c > 3.0, f"control: the mounted boards read with z as the hinge are {c:.2f} deg off")
figures.update(robust=worst["robust"], F=worst["F"], axis=worst_axis, truth=worst_truth, early=worst_early,
               board=worst_board)
print(f"simulated, 20 random mountings: worst RMS vs aligned boards robust {worst['robust']:.4f} deg, "
      f"F {worst['F']:.4f} deg (robust at 5-15 s {worst_early:.3f} deg); worst hinge axis error {worst_axis:.3f} deg; aligned boards vs truth (robust) "
      f"worst {worst_truth:.3f} deg; errors in board axes (seeds 1-5) worst {worst_board:.3f} deg")

# The simulator's truth columns agree with each other and with its sensors (independently of the
# estimators): up = Rᵀ·x_world from the quaternion; the gyro = the body rate of the quaternions
# (2·vec(q_k* ⊗ q_k+1)/dt); at the standing start the accelerometer reads up. Sensor errors off (--ideal).
def qmul(a, b):
    return [a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3], a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
            a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1], a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]]


run(["simulate", "--imu", "6axis", "--scenario", "walking", "--seed", 1, "--duration-s", 20, "--mounting", "random",
     "--ideal", "-o", WORK / "ideal_random.csv"])
sim1 = read(WORK / "ideal_random.csv")
worst_up = worst_rate = worst_rest = 0.0
for seg in ("thigh", "shank"):
    q = [[sim1[f"true_{seg}_q{c}"][i] for c in "wxyz"] for i in range(len(sim1["t_s"]))]
    for i in range(0, len(q) - 1):
        w, x, y, z = q[i]
        up = [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)]  # first row of R: Rᵀ·(1, 0, 0)
        worst_up = max(worst_up, angle(up, [sim1[f"true_{seg}_up_{c}"][i] for c in "xyz"]))
        d = qmul([q[i][0], -q[i][1], -q[i][2], -q[i][3]], q[i + 1])
        if d[0] < 0:
            d = [-v for v in d]
        dt = sim1["t_s"][i + 1] - sim1["t_s"][i]
        rate = [math.degrees(2 * v / dt) for v in d[1:]]
        gyro = [(sim1[f"{seg}_g{c}_dps"][i] + sim1[f"{seg}_g{c}_dps"][i + 1]) / 2 for c in "xyz"]
        worst_rate = max(worst_rate, max(abs(a - b) for a, b in zip(rate, gyro)))
    for i in range(0, 100):  # the first second: standing
        worst_rest = max(worst_rest, max(abs(sim1[f"{seg}_a{c}_g"][i] - sim1[f"true_{seg}_up_{c}"][i]) for c in "xyz"))
check(worst_up < 1e-4, f"simulator: true up = the quaternion's R^T x_world within {worst_up:.2g} deg")
check(worst_rate < 0.5, f"simulator: gyro = the quaternions' body rate within {worst_rate:.3f} deg/s (the "
                         f"interval's mean rate against its finite rotation)")
check(worst_rest < 0.005, f"simulator: standing, the accelerometer reads the true up within {worst_rest:.4f} g")

# the projection of a sagittal board in planar motion is the planar data: method F as on a planar trial
for imu, extra in (("planar", []), ("6axis", ["--hip-abduction-deg", 0, "--hip-rotation-deg", 0])):
    run(["simulate", "--imu", imu, "--scenario", "walking", "--seed", 3, "--duration-s", 30, "--ideal", *extra,
         "-o", WORK / f"eq_{imu}.csv"])
    run(["estimate", WORK / f"eq_{imu}.csv", "-m", "F", "-o", WORK / f"eq_{imu}.out.csv"])
kp, k6 = read(WORK / "eq_planar.out.csv")["knee_deg"], read(WORK / "eq_6axis.out.csv")["knee_deg"]
eq = max(abs(a - b) for a, b in zip(kp, k6))
f_truth = rms(k6, read(WORK / "eq_6axis.csv")["true_knee_deg"], [t >= 5.0 for t in read(WORK / "eq_6axis.csv")["t_s"]])
check(len(kp) == len(k6) and eq < 0.01, f"method F: a 6-axis sagittal walk gives the planar knee within {eq:.2g} deg "
                                        f"({f_truth:.2f} deg RMS from the truth, t >= 5 s)")
figures["F_planar"] = f_truth

# --- 2. end to end ---------------------------------------------------------------------------
f = WORK / "sim_1_random.csv"
base = WORK / "e2e_base.csv"
p = run(["estimate", f, "-m", "robust", "-o", base])
check(sum("6-axis input" in l for l in p.stderr.splitlines()) == 1, "estimate: one stderr line for the 6-axis path")
with open(base) as fh:
    head = fh.readline().strip()
    n_out = sum(1 for _ in fh)
check(head == "t_s,knee_deg,knee_vel_dps,thigh_tilt_deg,shank_tilt_deg,thigh_rate_dps,shank_rate_dps,"
              "thigh_null_dps,shank_null_dps,flags", "estimate: the output columns of a planar trial")
sim = read(f)
check(n_out == len(sim["t_s"]), "estimate: one output row per input row")
base_text = base.read_text()

SIX = ["ax_g", "ay_g", "az_g", "gx_dps", "gy_dps", "gz_dps"]
order = ["t_s"] + [f"{s}_{c}" for s in ("thigh", "shank") for c in SIX]

# the thigh board turned by -90 deg about its z, read back with a 3-axis map
turned = dict(sim)
for kind in ("a", "g"):
    u = "g" if kind == "a" else "dps"
    x, y = sim[f"thigh_{kind}x_{u}"], sim[f"thigh_{kind}y_{u}"]
    turned[f"thigh_{kind}x_{u}"] = y
    turned[f"thigh_{kind}y_{u}"] = [-v for v in x]
write(WORK / "e2e_turned.csv", turned, order)
o = WORK / "e2e_turned.out.csv"
run(["estimate", WORK / "e2e_turned.csv", "-m", "robust", "--thigh-axes", "x=-ay,y=ax,z=az", "-o", o])
check(o.read_text() == base_text, "--thigh-axes x=-ay,y=ax,z=az undoes a board turned about z, byte for byte")
p = run(["estimate", WORK / "e2e_turned.csv", "--thigh-axes", "x=-ay,y=ax,z=-gz"], expect=2)
check("reflection" in p.stderr, "a reflection as a 6-axis map is refused (exit 2): " + p.stderr.strip()[:120])

# --map, units
renamed = {("gyro_z" if k == "shank_gz_dps" else k): v for k, v in sim.items()}
write(WORK / "e2e_renamed.csv", renamed, [("gyro_z" if h == "shank_gz_dps" else h) for h in order])
o = WORK / "e2e_renamed.out.csv"
run(["estimate", WORK / "e2e_renamed.csv", "-m", "robust", "--map", "shank_gz_dps=gyro_z", "-o", o])
check(o.read_text() == base_text, "--map shank_gz_dps=gyro_z reads a renamed 6-axis column, byte for byte")
si = dict(sim)
for s in ("thigh", "shank"):
    for c in SIX:
        k = f"{s}_{c}"
        si[k] = [v * 9.80665 for v in sim[k]] if c.endswith("_g") else [math.radians(v) for v in sim[k]]
write(WORK / "e2e_si.csv", si, order)
o = WORK / "e2e_si.out.csv"
run(["estimate", WORK / "e2e_si.csv", "-m", "robust", "--accel-unit", "mps2", "--gyro-unit", "rads", "-o", o])
d = max(abs(a - b) for a, b in zip(read(o)["knee_deg"], read(base)["knee_deg"]))
check(d < 1e-3, f"--accel-unit mps2 --gyro-unit rads on all twelve columns: knee within {d:.2g} deg")

# calibration of the extra axes
cal = WORK / "e2e.cal.csv"
lines = ["cluster,axis,offset,scale"]
raw = dict(sim)
for s in ("thigh", "shank"):
    for i, ax in enumerate(["ax", "ay", "gz", "az", "gx", "gy"]):
        off, sc = 100.0 + 10 * i, 2.0 + i
        lines.append(f"{s},{ax},{off},{sc}")
        col = next(c for c in SIX if c.startswith(ax))
        raw[f"{s}_{col}"] = [v * sc + off for v in sim[f"{s}_{col}"]]
cal.write_text("\n".join(lines) + "\n")
write(WORK / "e2e_raw.csv", raw, order)
o = WORK / "e2e_raw.out.csv"
run(["estimate", WORK / "e2e_raw.csv", "-m", "robust", "--calibration", cal, "-o", o])
d = max(abs(a - b) for a, b in zip(read(o)["knee_deg"], read(base)["knee_deg"]))
check(d < 1e-3, f"--calibration with az, gx, gy rows: knee within {d:.2g} deg")

# mixed and bad input
mixed = WORK / "e2e_mixed.csv"
write(mixed, sim, [h for h in order if h not in ("shank_gy_dps", "thigh_az_g")])
p = run(["estimate", mixed], expect=3)
check(str(mixed) in p.stderr and "missing: thigh_az_g, shank_gy_dps" in p.stderr,
      "some extra columns only: exit 3 naming the file and the missing columns: " + p.stderr.strip()[:160])
p = run(["estimate", f, "--thigh-hinge-axis", "1,2", "--shank-hinge-axis", "0,0,1"], expect=2)
check("--thigh-hinge-axis" in p.stderr, "a hinge axis of two numbers: exit 2 naming the option")
p = run(["estimate", f, "--thigh-hinge-axis", "0,0,1"], expect=2)
check("--shank-hinge-axis" in p.stderr, "one hinge axis without the other: exit 2")
p = run(["estimate", f, "--thigh-hinge-axis", "0,0,0", "--shank-hinge-axis", "0,0,1"], expect=2)
check("length" in p.stderr, "a zero hinge axis: exit 2")
still = WORK / "e2e_still.csv"
st = {k: v[:150] for k, v in sim.items()}  # 1.5 s: too few samples to identify the axes from
write(still, st, order)
p = run(["estimate", still], expect=3)
check("--thigh-hinge-axis" in p.stderr, "no motion: exit 3, saying to state the axes")
o = WORK / "e2e_stated.out.csv"
aligned_id = WORK / "e2e_identified_aligned.out.csv"
run(["estimate", f, "-m", "robust", "--robust-align", "-o", aligned_id])
run(["estimate", f, "-m", "robust", "--robust-align", "-o", o, "--thigh-hinge-axis",
     ",".join(str(sim[f"true_thigh_hinge_{c}"][0]) for c in "xyz"), "--shank-hinge-axis",
     ",".join(str(sim[f"true_shank_hinge_{c}"][0]) for c in "xyz")])
d = rms(read(o)["knee_deg"], read(aligned_id)["knee_deg"], [t >= 15.0 for t in sim["t_s"]])
check(d < 0.2, f"the true axes stated: {d:.4f} deg RMS from the identified ones (t >= 15 s)")
o = WORK / "e2e_online.out.csv"
p = run(["estimate", f, "-m", "robust", "--hinge-online", "-o", o])
check("online" in p.stderr, "--hinge-online says so")
p = run(["estimate", f, "-m", "F", "--hinge-online"], expect=2)
check("--hinge-online" in p.stderr, "--hinge-online with method F: exit 2")
p = run(["eval", WORK / "sim_1_aligned.csv", WORK / "sim_2_random.csv", "--methods", "F,robust", "--cutoffs", "none",
         "--robust-align", "--format", "csv"])
check("Robust" in p.stdout or "robust" in p.stdout, "eval reads 6-axis trials")

# --- 3. real data: a knee from a real IMU -----------------------------------------------------


def rotz_about(j, a):
    """Rotation matrix (row-major, 3x3 lists) about unit axis j by a radians."""
    x, y, z = j
    c, s, C = math.cos(a), math.sin(a), 1 - math.cos(a)
    return [[c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C]]


def mt(m, v):  # m^T v
    return [m[0][i] * v[0] + m[1][i] * v[1] + m[2][i] * v[2] for i in range(3)]


def euler(ax, ay, az):
    def r(axis, a):
        c, s = math.cos(a), math.sin(a)
        return {0: [[1, 0, 0], [0, c, -s], [0, s, c]], 1: [[c, 0, s], [0, 1, 0], [-s, 0, c]],
                2: [[c, -s, 0], [s, c, 0], [0, 0, 1]]}[axis]

    def mul(a, b):
        return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    return mul(r(0, math.radians(ax)), mul(r(1, math.radians(ay)), r(2, math.radians(az))))


if not (REAL / "broad-6axis").is_dir():
    if os.environ.get("GYROGONIO_REQUIRE_SHARED", "0") not in ("", "0"):
        failures.append("the shared BROAD data is missing and GYROGONIO_REQUIRE_SHARED is set")
    else:
        print("skip: the real-data part (../shared/real-data/broad-6axis not present)")
else:
    n = math.sqrt(0.3 ** 2 + 0.9 ** 2 + 0.3 ** 2)
    j = [0.3 / n, 0.9 / n, 0.3 / n]              # the hinge, in the thigh (real) board's axes
    mount = euler(40, -25, 70)                    # the shank board's mounting
    for trial, bar in (("10_undisturbed_slow_translation_A", 0.4), ("21_undisturbed_fast_combined", 0.4)):
        with gzip.open(REAL / "broad-6axis" / f"{trial}.csv.gz", "rt") as fh:
            rows = list(csv.DictReader(fh))
        t = [float(r["t_s"]) for r in rows]
        # flexion: 0 for the first 5 s (the trial's rest: the static pose), then 30 + 30 sin
        ramp = [0.0 if x < 5 else min(1.0, (x - 5) / 2) for x in t]
        kappa = [rp * (30 - 30 * math.cos(2 * math.pi * 0.4 * (x - 5))) for rp, x in zip(ramp, t)]
        kdot = [0.0] + [(kappa[i + 1] - kappa[i - 1]) / (t[i + 1] - t[i - 1]) for i in range(1, len(t) - 1)] + [0.0]
        knees = {}
        for name, m in (("aligned", euler(0, 0, 0)), ("mounted", mount)):
            cols = {h: [] for h in order}
            cols["ref_knee_deg"] = []
            for i, r in enumerate(rows):
                f_t = [float(r["ax_g"]), float(r["ay_g"]), float(r["az_g"])]
                w_t = [float(r["gx_dps"]), float(r["gy_dps"]), float(r["gz_dps"])]
                K = rotz_about(j, math.radians(kappa[i]))
                f_s = mt(m, mt(K, f_t))
                w_s = mt(m, [a + b * kdot[i] for a, b in zip(mt(K, w_t), j)])
                cols["t_s"].append(t[i])
                for c, v in zip(SIX, f_t + w_t):
                    cols[f"thigh_{c}"].append(v)
                for c, v in zip(SIX, f_s + w_s):
                    cols[f"shank_{c}"].append(v)
                cols["ref_knee_deg"].append(kappa[i])
            path = WORK / f"broad_{trial[:2]}_{name}.csv"
            write(path, cols, order + ["ref_knee_deg"])
            o = WORK / f"broad_{trial[:2]}_{name}.out.csv"
            run(["estimate", path, "-m", "robust", "--robust-align", "--output-lead-s", "0.004",
                 "--thigh-hinge-axis", ",".join(map(str, j)), "--shank-hinge-axis", ",".join(map(str, mt(m, j))),
                 "-o", o])
            knees[name] = read(o)["knee_deg"]
        # rows in motion where the hinge is at least 30 deg from vertical (about a vertical hinge the
        # flexion is unobservable without a magnetometer), from the optical reference's up vector
        up = [[float(r[f"ref_up_{c}"]) for c in "xyz"] for r in rows]
        keep = [r["movement"] == "1" and not math.isnan(u[0]) and abs(sum(a * b for a, b in zip(u, j))) < math.cos(
            math.radians(30)) for r, u in zip(rows, up)]
        e = rms(knees["mounted"], kappa, keep)
        d = rms(knees["mounted"], knees["aligned"], keep)
        figures["broad" + trial[:2]] = e
        check(e < bar, f"BROAD {trial[:2]}: real IMU knee, mounted shank board: {e:.3f} deg RMS from the known "
                       f"flexion (bar {bar}), {sum(keep)} rows")
        check(d < 0.2, f"BROAD {trial[:2]}: mounted against aligned shank board {d:.4f} deg RMS")
        o = WORK / f"broad_{trial[:2]}_planar.out.csv"
        # control: the planar columns alone (the same file without the extra axes) by the planar robust
        cols = read(WORK / f"broad_{trial[:2]}_mounted.csv")
        write(WORK / f"broad_{trial[:2]}_planar.csv", cols,
              ["t_s", "thigh_ax_g", "thigh_ay_g", "thigh_gz_dps", "shank_ax_g", "shank_ay_g", "shank_gz_dps"])
        run(["estimate", WORK / f"broad_{trial[:2]}_planar.csv", "-m", "robust", "--robust-align", "-o", o])
        c = rms(read(o)["knee_deg"], kappa, keep)
        check(c > 3 * e, f"BROAD {trial[:2]}: control, the planar method on the same boards {c:.2f} deg")

# docs/six-axis.md shows these figures (two decimals): they cannot drift from what is measured here
if len(sys.argv) > 4:
    doc = Path(sys.argv[4]).read_text()
    for name, v in figures.items():
        check(f"{v:.2f}°" in doc, f"docs/six-axis.md shows {name} = {v:.2f}°")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
