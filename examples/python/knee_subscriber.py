#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Subscribe to the bridge's knee estimates (<PREFIX>_KNEE, gyrogonio_lcm.knee_t) and its events, and
print them; optionally plot the knee angle live (needs matplotlib, which is not in the .venv).

Uses the LCM wheel's `lcm` module and the Python types lcm-gen made at build time:

    PYTHONPATH=build/release/lcmtypes .venv/bin/python examples/python/knee_subscriber.py \\
        --lcm-url 'udpm://239.255.76.67:7667?ttl=0'

The URL defaults to $LCM_DEFAULT_URL, then LCM's own default. Stops on Ctrl-C / SIGTERM, after
--count estimates or after --duration seconds. --csv FILE also writes every estimate to FILE.
"""
import argparse
import os
import select
import signal
import sys
import time

import lcm

try:
    from gyrogonio_lcm import bridge_status_t, knee_event_t, knee_t
except ImportError:
    sys.exit("knee_subscriber: cannot import the generated types: put the build's lcmtypes directory "
             "on PYTHONPATH (e.g. PYTHONPATH=build/release/lcmtypes)")

EVENT_NAMES = {knee_event_t.AUTO_NULL: "auto-null", knee_event_t.AUTO_RESET: "auto-reset",
               knee_event_t.GAP: "gap", knee_event_t.GYRO_SATURATION: "gyro saturation",
               knee_event_t.ACCEL_SATURATION: "accel saturation", knee_event_t.REINIT: "re-initialisation",
               knee_event_t.TIMEOUT: "timeout", knee_event_t.RESUMED: "resumed"}
CLUSTERS = {knee_event_t.CLUSTER_BOTH: "both", knee_event_t.CLUSTER_THIGH: "thigh",
            knee_event_t.CLUSTER_SHANK: "shank"}
STATES = {bridge_status_t.WAITING: "waiting", bridge_status_t.INITIALISING: "initialising",
          bridge_status_t.RUNNING: "running", bridge_status_t.TIMEOUT: "timeout"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--lcm-url", default=os.environ.get("LCM_DEFAULT_URL", ""))
    ap.add_argument("--prefix", default="GYROGONIO")
    ap.add_argument("--count", type=int, default=0, help="stop after this many estimates (0: never)")
    ap.add_argument("--duration", type=float, default=0.0, help="stop after this many seconds (0: never)")
    ap.add_argument("--every", type=int, default=10, help="print every n-th estimate")
    ap.add_argument("--csv", help="write every estimate to this file")
    ap.add_argument("--plot", action="store_true", help="plot the knee angle (needs matplotlib)")
    a = ap.parse_args()

    lc = lcm.LCM(a.lcm_url) if a.lcm_url else lcm.LCM()
    out = open(a.csv, "w") if a.csv else None
    if out:
        out.write("utime,seq,knee_deg,knee_vel_dps,thigh_tilt_deg,shank_tilt_deg,flags,recv_utime\n")
    n = {"knee": 0}
    t0 = {}  # utime of the first message: times are printed from there
    trace_t, trace_knee = [], []

    def on_knee(channel, data):
        m = knee_t.decode(data)
        n["knee"] += 1
        if out:
            out.write(f"{m.utime},{m.seq},{m.knee_deg!r},{m.knee_vel_dps!r},{m.thigh_tilt_deg!r},"
                      f"{m.shank_tilt_deg!r},{m.flags},{int(time.time() * 1e6)}\n")
        if a.plot:
            trace_t.append(m.utime * 1e-6)
            trace_knee.append(m.knee_deg)
        if a.every > 0 and m.seq % a.every == 0:
            print(f"{(m.utime - t0.setdefault('u', m.utime)) * 1e-6:8.3f} s  knee {m.knee_deg:7.2f} deg  {m.knee_vel_dps:8.2f} deg/s  "
                  f"method {m.method} flags 0x{m.flags:08x}", flush=True)

    def on_event(channel, data):
        e = knee_event_t.decode(data)
        print(f"{(e.utime - t0.setdefault('u', e.utime)) * 1e-6:8.3f} s  event {EVENT_NAMES.get(e.type, e.type)} ({CLUSTERS.get(e.cluster, e.cluster)})"
              f" value {e.value:g}", flush=True)

    def on_status(channel, data):
        s = bridge_status_t.decode(data)
        print(f"status {STATES.get(s.state, s.state)}: {s.estimate_rate_hz:.1f} Hz, {s.estimates} estimates; "
              f"thigh {s.thigh.rate_hz:.1f} Hz dropped {s.thigh.dropped}; shank {s.shank.rate_hz:.1f} Hz "
              f"dropped {s.shank.dropped}", flush=True)

    lc.subscribe(a.prefix + "_KNEE", on_knee)
    lc.subscribe(a.prefix + "_EVENT", on_event)
    lc.subscribe(a.prefix + "_STATUS", on_status)

    stop = {"now": False}
    signal.signal(signal.SIGTERM, lambda *_: stop.update(now=True))
    signal.signal(signal.SIGINT, lambda *_: stop.update(now=True))
    fig = None
    if a.plot:
        import matplotlib.pyplot as plt
        plt.ion()
        fig, ax = plt.subplots()
        (line,) = ax.plot([], [])
        ax.set_xlabel("t (s)")
        ax.set_ylabel("knee flexion (deg)")
    t_end = time.monotonic() + a.duration if a.duration > 0 else None
    last_draw = 0.0
    while not stop["now"]:
        if t_end is not None and time.monotonic() >= t_end:
            break
        if a.count and n["knee"] >= a.count:
            break
        try:
            ready, _, _ = select.select([lc.fileno()], [], [], 0.1)
        except InterruptedError:
            continue
        if ready:
            lc.handle()
        if fig is not None and time.monotonic() - last_draw > 0.2 and trace_t:
            line.set_data(trace_t[-2000:], trace_knee[-2000:])
            ax.relim()
            ax.autoscale_view()
            plt.pause(0.001)
            last_draw = time.monotonic()
    if out:
        out.close()
    print(f"knee_subscriber: {n['knee']} estimates received", file=sys.stderr)


if __name__ == "__main__":
    main()
