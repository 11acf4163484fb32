#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Publishes a faulty raw stream on udpm (inside the private namespace of udpm_faults_netns.sh)
and checks the bridge's STATUS and EVENT messages: the shank's silence is reported (TIMEOUT, state
TIMEOUT) and recovered from (RESUMED, REINIT, RUNNING), malformed messages are counted, and a burst
at 10x the rate keeps estimates flowing."""
import argparse
import math
import sys
import time

import lcm
from gyrogonio_lcm import bridge_status_t, knee_event_t, knee_t, raw_cluster_t

ap = argparse.ArgumentParser()
ap.add_argument("--lcm-url", required=True)
ap.add_argument("--prefix", required=True)
a = ap.parse_args()
lc = lcm.LCM(a.lcm_url)
P = a.prefix
statuses, events, knees = [], [], []
lc.subscribe(P + "_STATUS", lambda c, d: statuses.append(bridge_status_t.decode(d)))
lc.subscribe(P + "_EVENT", lambda c, d: events.append(knee_event_t.decode(d)))
lc.subscribe(P + "_KNEE", lambda c, d: knees.append(knee_t.decode(d)))

T0 = 1_700_000_000_000_000
seq = 0


def cluster(channel, utime, s, tilt, rate):
    m = raw_cluster_t()
    m.utime, m.seq = utime, s
    m.ax_g, m.ay_g, m.gz_dps = math.cos(math.radians(tilt)), -math.sin(math.radians(tilt)), rate
    m.has_raw, m.raw_counts = False, [0, 0, 0]
    lc.publish(channel, m.encode())


def pump(seconds):
    end = time.time() + seconds
    while True:
        left = end - time.time()
        if left <= 0:
            break
        lc.handle_timeout(max(1, int(left * 1000)))


def stream(n, period_us, shank=True, pace=0.01):
    global seq
    for _ in range(n):
        u = T0 + seq * 10_000 if period_us == 10_000 else stream.u + period_us
        stream.u = u
        cluster(P + "_RAW_THIGH", u, seq, 10.0, 0.4)
        if shank:
            cluster(P + "_RAW_SHANK", u, seq, 40.0, -0.2)
        seq += 1
        pump(pace)


stream.u = T0
stream(150, 10_000)                       # 1.5 s normal at 100 Hz
stream(80, 10_000, shank=False)           # shank silent for 0.8 s (timeout 0.3 s)
for k in range(30):                       # malformed and wrong-type messages on every raw channel
    lc.publish(P + ["_RAW_THIGH", "_RAW_SHANK", "_RAW"][k % 3], bytes([0xA5] * (k + 1)))
    pump(0.002)
stream(100, 10_000)                       # back to normal, 1 s
stream(500, 1_000, pace=0.001)            # 0.5 s at 1 kHz (10x)
stream(100, 10_000)                       # normal again
pump(0.5)

types = [e.type for e in events]
checks = {
    "estimates flowed": len(knees) > 200,
    "shank TIMEOUT event": any(e.type == knee_event_t.TIMEOUT and e.cluster == knee_event_t.CLUSTER_SHANK for e in events),
    "RESUMED event": knee_event_t.RESUMED in types,
    "REINIT event": knee_event_t.REINIT in types,
    "status reported TIMEOUT": any(s.state == bridge_status_t.TIMEOUT and s.shank.timed_out for s in statuses),
    "malformed counted": bool(statuses) and statuses[-1].malformed >= 20,
    "RUNNING again after the re-initialisation": any(s.state == bridge_status_t.RUNNING and s.reinits >= 1 for s in statuses),
    "burst seen in status": any(s.thigh.rate_hz > 400 for s in statuses),
    "estimates finite": all(math.isfinite(k.knee_deg) for k in knees),
}
last = statuses[-1] if statuses else None
print(f"udpm faults: {len(knees)} estimates, {len(events)} events, {len(statuses)} statuses"
      + (f", malformed {last.malformed}, thigh received {last.thigh.received}, shank received {last.shank.received}"
         if last else ""))
bad = [k for k, ok in checks.items() if not ok]
for k, ok in checks.items():
    print(("  ok      " if ok else "  FAILED  ") + k)
sys.exit(1 if bad else 0)
