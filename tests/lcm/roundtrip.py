#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""file:// round trip: `gyrogonio replay` writes a trial into an LCM log, `gyrogonio bridge` reads
that log and writes its estimates into another, and the logged KNEE messages must equal
`gyrogonio estimate` on the same CSV sample for sample (to the 1e-6 of estimate's CSV). Also:
`gyrogonio estimate raw.lcmlog` (the .lcmlog trial loader) must print exactly what it prints for
the CSV, and the bridge's last STATUS must count every sample with no drops.

A 6-axis trial (all six axes per board) goes out as raw_imu_t / raw_imu_pair_t on RAW6_*; the bridge
hears them (--imu auto) and runs the 6-axis knee. --extra adds options to bridge and estimate alike
(e.g. --hinge-online: the bridge identifies the hinge axes online, so estimate must too);
--stated-axes states the trial's true hinge axes (its true_thigh_hinge_* / true_shank_hinge_*
columns, first row) to both.

No network: only file:// URLs. Run with the .venv's python (the wheel's `lcm` module) and the
generated Python types on PYTHONPATH.
"""
import argparse
import csv
import os
import subprocess
import sys

import lcm
from gyrogonio_lcm import bridge_status_t, knee_t

TOL = 0.5e-6 + 1e-9  # estimate prints 6 decimals


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"FAILED ({r.returncode}): {' '.join(cmd)}\n{r.stderr}")
    return r


def read_log(path, prefix):
    knees, statuses = [], []
    for ev in lcm.EventLog(path, "r"):
        if ev.channel == prefix + "_KNEE":
            knees.append(knee_t.decode(ev.data))
        elif ev.channel == prefix + "_STATUS":
            statuses.append(bridge_status_t.decode(ev.data))
    return knees, statuses


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gyrogonio", required=True)
    ap.add_argument("--trial", required=True)
    ap.add_argument("--workdir", required=True)
    ap.add_argument("--method", default="F")
    ap.add_argument("--layout", default="clusters")
    ap.add_argument("--rate", default="100")
    ap.add_argument("--prefix", default="RT")
    ap.add_argument("--extra", action="append", default=[], help="an option for bridge and estimate (repeatable)")
    ap.add_argument("--stated-axes", action="store_true", help="state the trial's true hinge axes")
    a = ap.parse_args()
    os.makedirs(a.workdir, exist_ok=True)
    g = a.gyrogonio
    method = ["--method", a.method, "--sample-rate-hz", a.rate] + a.extra
    if a.stated_axes:
        with open(a.trial, newline="") as f:
            first = next(csv.DictReader(f))
        for seg in ("thigh", "shank"):
            axis = ",".join(first[f"true_{seg}_hinge_{c}"] for c in "xyz")
            method += [f"--{seg}-hinge-axis", axis]
    tag = f"{a.method}_{a.layout}" + ("_six" if a.extra or a.stated_axes else "")
    raw = os.path.join(a.workdir, f"raw_{tag}.lcmlog")
    est = os.path.join(a.workdir, f"est_{tag}.lcmlog")
    for p in (raw, est):
        if os.path.exists(p):
            os.remove(p)

    run([g, "replay", a.trial, "--speed", "0", "--time-base", "trial", "--layout", a.layout,
         "--prefix", a.prefix, "--lcm-url", f"file://{raw}?mode=w", "-q"])
    run([g, "bridge", "--lcm-url", f"file://{raw}?mode=r&speed=0", "--publish-url", f"file://{est}?mode=w",
         "--prefix", a.prefix, "-q"] + method)
    offline = run([g, "estimate", a.trial] + method).stdout
    from_log = run([g, "estimate", raw] + method).stdout

    rows = list(csv.DictReader(offline.splitlines()))
    knees, statuses = read_log(est, a.prefix)
    print(f"{a.trial} method {a.method} layout {a.layout} {' '.join(method[4:])}: {len(rows)} offline rows, "
          f"{len(knees)} KNEE messages")
    if len(rows) == 0 or len(knees) != len(rows):
        sys.exit(f"FAILED: {len(knees)} KNEE messages for {len(rows)} rows")
    fields = [("knee_deg", "knee_deg"), ("knee_vel_dps", "knee_vel_dps"), ("thigh_tilt_deg", "thigh_tilt_deg"),
              ("shank_tilt_deg", "shank_tilt_deg"), ("thigh_rate_dps", "thigh_rate_dps"),
              ("shank_rate_dps", "shank_rate_dps"), ("thigh_null_dps", "thigh_null_dps"),
              ("shank_null_dps", "shank_null_dps")]
    worst = 0.0
    mismatched = 0
    for i, (r, k) in enumerate(zip(rows, knees)):
        if k.utime != round(float(r["t_s"]) * 1e6) or k.seq != i or k.method != a.method:
            sys.exit(f"FAILED at sample {i}: utime {k.utime} seq {k.seq} method {k.method} vs t_s {r['t_s']}")
        if k.flags != int(r["flags"]):
            sys.exit(f"FAILED at sample {i}: flags {k.flags} vs {r['flags']}")
        for col, attr in fields:
            v = getattr(k, attr)
            worst = max(worst, abs(float(r[col]) - v))
            # The same double printed as estimate prints it (fmt "{:.6f}", correctly rounded).
            if f"{v:.6f}" != r[col]:
                mismatched += 1
                if abs(float(r[col]) - v) > TOL:
                    sys.exit(f"FAILED at sample {i} (t_s {r['t_s']}): {col} {v!r} vs {r[col]}")
    if mismatched:
        sys.exit(f"FAILED: {mismatched} values print differently from estimate's")
    print(f"  KNEE == estimate: all {len(rows)} x {len(fields)} values print identically "
          f"(max |KNEE - printed| {worst:.1e})")
    if from_log != offline:
        a_lines, b_lines = from_log.splitlines(), offline.splitlines()
        first = next((j for j, (x, y) in enumerate(zip(a_lines, b_lines)) if x != y), min(len(a_lines), len(b_lines)))
        sys.exit(f"FAILED: estimate on the .lcmlog differs from the CSV at line {first + 1}")
    print("  estimate raw.lcmlog == estimate trial.csv, byte for byte")
    if not statuses:
        sys.exit("FAILED: no STATUS message")
    s = statuses[-1]
    for name, h in (("thigh", s.thigh), ("shank", s.shank)):
        if (h.received, h.dropped, h.duplicates, h.late, h.unpaired) != (len(rows), 0, 0, 0, 0):
            sys.exit(f"FAILED: {name} health {h.received} received, {h.dropped} dropped, {h.duplicates} duplicates, "
                     f"{h.late} late, {h.unpaired} unpaired")
    if s.estimates != len(rows):
        sys.exit(f"FAILED: STATUS counts {s.estimates} estimates")
    print(f"  STATUS: {s.estimates} estimates, no drops, state {s.state}")


if __name__ == "__main__":
    main()
