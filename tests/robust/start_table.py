#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Not a test: the "Starting in motion" table of docs/robust.md. Simulates walking, pendulum (3 min,
no rest) and sit-stand-sit, each started still and cut mid-motion (simulate --start-s), runs `robust`
and prints the knee RMS against truth from 10 s after the cut, scored with the still start's mounting
offset, for three seeds.

    start_table.py NEW_GYROGONIO [OLD_GYROGONIO] WORK_DIR
"""
import io
import subprocess
import sys

import numpy as np

RANGES = ["--gyro-range-dps", "100", "--accel-range-g", "2"]  # the simulated sensors' full scales


def sim(exe, work, scn, rate, start, dur, seed):
    f = f"{work}/{scn}_{rate}_{start}_{seed}.csv"
    subprocess.run([exe, "simulate", "--scenario", scn, "--rate-hz", str(rate), "--duration-s", str(dur),
                    "--seed", str(seed), "--start-s", str(start), "-o", f], check=True)
    return f


def est(exe, f):
    r = subprocess.run([exe, "estimate", f, "-m", "robust", "-o", "-", *RANGES], capture_output=True, text=True,
                       check=True)
    return np.genfromtxt(io.StringIO(r.stdout), delimiter=",", names=True)


def main():
    new, work = sys.argv[1], sys.argv[-1]
    old = sys.argv[2] if len(sys.argv) == 4 else None
    cols = ["still start", "started in motion" + (", before" if old else "")] + (["started in motion, now"] if old else [])
    print("| trial | rate | " + " | ".join(cols) + " |")
    print("|---|---|" + "---|" * len(cols))
    for scn, start, dur in [("walking", 40, 180), ("pendulum", 40, 180), ("sit-stand-sit", 4.6, 0)]:
        for rate in [100, 1000]:
            rows = []
            for seed in [1, 2, 3]:
                fs, fm = sim(new, work, scn, rate, 0, dur, seed), sim(new, work, scn, rate, start, dur, seed)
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
            print(f"| {scn} from {start} s | {rate} Hz | " +
                  " | ".join(" / ".join("%.2f" % x for x in a[:, i]) for i in range(a.shape[1])) + " |")


if __name__ == "__main__":
    main()
