#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Not a test: the "Starting in motion" table of docs/robust.md. Simulates walking, pendulum (3 min,
no rest) and sit-stand-sit, each started still and cut mid-motion (simulate --start-s), runs `robust`
and prints the knee RMS against truth from 10 s after the cut, scored with the still start's mounting
offset, for three seeds.

    start_table.py [--set tuning|evaluation] NEW_GYROGONIO [OLD_GYROGONIO] WORK_DIR

--set tuning (the default): seeds 1, 2, 3 with the simulator's default body and sensors (the set
robust's defaults were chosen on). --set evaluation: the trials of `gyrogonio simulate --set
evaluation` (legs drawn from adult anthropometry, the sensor model measured on real recordings):
walking and pendulum from that set's line with seeds +0, +1, +2, sit-stand-sit its first three lines;
the rate, duration and start are this table's. The first cell names the trial and the rate, so that
tests/readme/check_tables.py can hold each row.
"""
import io
import os
import shlex
import subprocess
import sys

import numpy as np

RANGES = ["--gyro-range-dps", "100", "--accel-range-g", "2"]  # the simulated sensors' full scales


def setopt(tokens, name, value):
    """tokens with option `name` set to `value` (replaced where present, else appended)."""
    out = list(tokens)
    if name in out:
        out[out.index(name) + 1] = str(value)
    else:
        out += [name, str(value)]
    return out


def evaluation_lines(exe, work):
    """scenario -> [simulate arguments] of the evaluation set, three per scenario of this table."""
    d = os.path.join(work, "evaluation-set")
    subprocess.run([exe, "simulate", "--set", "evaluation", "--out", d], check=True, capture_output=True)
    lines = {}
    with open(os.path.join(d, "manifest.txt")) as f:
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            t = shlex.split(line)[2:]  # drop "gyrogonio simulate"
            t = [x for i, x in enumerate(t) if x != "-o" and (i == 0 or t[i - 1] != "-o")]
            scn = t[t.index("--scenario") + 1]
            if scn == "sit-stand-sit" and t[t.index("--profile") + 1] != "able":
                continue
            lines.setdefault(scn, []).append(t)
    out = {}
    for scn in ("walking", "pendulum", "sit-stand-sit"):
        got = lines[scn]
        if len(got) >= 3:
            out[scn] = got[:3]
        else:
            seed = int(got[0][got[0].index("--seed") + 1])
            out[scn] = [setopt(got[0], "--seed", seed + k) for k in range(3)]
    return out


def sim(exe, work, scn, rate, start, dur, args):
    """args: the trial's simulate arguments (a seed or an evaluation-set line)."""
    f = f"{work}/{scn}_{rate}_{start}_{args[args.index('--seed') + 1]}.csv"
    a = setopt(setopt(setopt(args, "--rate-hz", rate), "--duration-s", dur), "--start-s", start)
    subprocess.run([exe, "simulate", *a, "-o", f], check=True)
    return f


def est(exe, f):
    r = subprocess.run([exe, "estimate", f, "-m", "robust", "-o", "-", *RANGES], capture_output=True, text=True,
                       check=True)
    return np.genfromtxt(io.StringIO(r.stdout), delimiter=",", names=True)


def main():
    argv = sys.argv[1:]
    which = "tuning"
    if argv and argv[0] == "--set":
        which, argv = argv[1], argv[2:]
    if which not in ("tuning", "evaluation") or len(argv) not in (2, 3):
        sys.exit("usage: start_table.py [--set tuning|evaluation] NEW_GYROGONIO [OLD_GYROGONIO] WORK_DIR")
    new, work = argv[0], argv[-1]
    old = argv[1] if len(argv) == 3 else None
    os.makedirs(work, exist_ok=True)
    if which == "evaluation":
        trials = evaluation_lines(new, work)
    else:
        trials = {scn: [["--scenario", scn, "--seed", str(k)] for k in (1, 2, 3)]
                  for scn in ("walking", "pendulum", "sit-stand-sit")}
    cols = ["still start", "started in motion" + (", before" if old else "")] + (["started in motion, now"] if old else [])
    print("| trial | " + " | ".join(cols) + " |")
    print("|---|" + "---|" * len(cols))
    for scn, start, dur in [("walking", 40, 180), ("pendulum", 40, 180), ("sit-stand-sit", 4.6, 0)]:
        for rate in [100, 1000]:
            rows = []
            for args in trials[scn]:
                fs, fm = sim(new, work, scn, rate, 0, dur, args), sim(new, work, scn, rate, start, dur, args)
                ts = np.genfromtxt(fs, delimiter=",", names=True)
                tm = np.genfromtxt(fm, delimiter=",", names=True)
                es, en = est(new, fs), est(new, fm)
                t0 = start + 10
                s, m = es["t_s"] >= t0, en["t_s"] >= t0
                off = np.mean(es["knee_deg"][s] - ts["true_knee_deg"][s])
                rms = lambda e, t, sel: np.sqrt(np.mean((e["knee_deg"][sel] - t["true_knee_deg"][sel] - off) ** 2))
                v = [rms(es, ts, s)]
                if old:
                    v.append(rms(est(old, fm), tm, m))
                v.append(rms(en, tm, m))
                rows.append(v)
            a = np.array(rows)
            print(f"| {scn} from {start} s, {rate} Hz | " +
                  " | ".join(" / ".join("%.2f" % x for x in a[:, i]) for i in range(a.shape[1])) + " |")


if __name__ == "__main__":
    main()
