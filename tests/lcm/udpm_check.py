#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Checks of the real-bus (udpm, private namespace) session recorded by lcm-logger.

udpm may drop datagrams by design, so counts are reported, not asserted exactly. Asserted:
 - the log holds raw, KNEE and STATUS traffic, decodable with lcm.EventLog and the generated types;
 - every logged KNEE up to the first raw sample the bridge missed (its seq, the bridge's estimate
   count, no longer equals the sample index) prints exactly as `gyrogonio estimate` on the same
   CSV; after a loss the estimator has integrated over a longer step, so it differs. KNEE messages
   the logger itself missed are just absent;
 - at least 90% of the trial's samples were estimated (a paced replay on loopback loses ~none);
 - every estimate the Python subscriber received equals the logged KNEE with the same seq.
"""
import argparse
import csv
import sys

import lcm
from gyrogonio_lcm import bridge_status_t, knee_t, raw_cluster_t

FIELDS = ["knee_deg", "knee_vel_dps", "thigh_tilt_deg", "shank_tilt_deg", "thigh_rate_dps", "shank_rate_dps",
          "thigh_null_dps", "shank_null_dps"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--log", required=True)
    ap.add_argument("--offline", required=True)
    ap.add_argument("--subscriber", required=True)
    ap.add_argument("--prefix", required=True)
    a = ap.parse_args()
    p = a.prefix
    knees, statuses, raw = [], [], {"thigh": 0, "shank": 0}
    for ev in lcm.EventLog(a.log, "r"):
        if ev.channel == p + "_KNEE":
            knees.append(knee_t.decode(ev.data))
        elif ev.channel == p + "_STATUS":
            statuses.append(bridge_status_t.decode(ev.data))
        elif ev.channel in (p + "_RAW_THIGH", p + "_RAW_SHANK"):
            raw_cluster_t.decode(ev.data)
            raw["thigh" if ev.channel.endswith("THIGH") else "shank"] += 1
    rows = list(csv.DictReader(open(a.offline)))
    n = len(rows)
    print(f"log: {raw['thigh']} + {raw['shank']} raw, {len(knees)} KNEE, {len(statuses)} STATUS; trial {n} samples")
    if not knees or not statuses or raw["thigh"] == 0:
        sys.exit("FAILED: the log lacks raw, KNEE or STATUS messages")

    by_t = {round(float(r["t_s"]) * 1e6): i for i, r in enumerate(rows)}
    compared = 0
    for k in knees:
        i = by_t.get(k.utime)
        if i is None:
            sys.exit(f"FAILED: KNEE utime {k.utime} is no sample time of the trial")
        if k.seq != i:
            print(f"  the bridge missed a sample before t = {k.utime * 1e-6:.2f} s: exact comparison stops there")
            break
        for f in FIELDS:
            if f"{getattr(k, f):.6f}" != rows[i][f]:
                sys.exit(f"FAILED at sample {i}: {f} {getattr(k, f)!r} vs estimate {rows[i][f]}")
        if k.flags != int(rows[i]["flags"]):
            sys.exit(f"FAILED at sample {i}: flags {k.flags} vs {rows[i]['flags']}")
        compared += 1
    print(f"  {compared} of {len(knees)} logged KNEE messages print exactly as `gyrogonio estimate`")
    estimated = max(k.seq for k in knees) + 1
    if estimated < 0.9 * n:
        sys.exit(f"FAILED: only {estimated} of {n} samples estimated")
    s = statuses[-1]
    print(f"  last STATUS: {s.estimates} estimates; thigh received {s.thigh.received} dropped {s.thigh.dropped} "
          f"unpaired {s.thigh.unpaired}; shank received {s.shank.received} dropped {s.shank.dropped} "
          f"unpaired {s.shank.unpaired}")

    by_seq = {k.seq: k for k in knees}
    sub = list(csv.DictReader(open(a.subscriber)))
    if not sub:
        sys.exit("FAILED: the Python subscriber received nothing")
    for r in sub:
        k = by_seq.get(int(r["seq"]))
        if k is not None and (float(r["knee_deg"]) != k.knee_deg or int(r["utime"]) != k.utime):
            sys.exit(f"FAILED: subscriber's estimate {r['seq']} differs from the logged one")
    print(f"  Python subscriber: {len(sub)} estimates, all equal to the logged ones")


if __name__ == "__main__":
    main()
