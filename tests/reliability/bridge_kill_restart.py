#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""A bridge killed with SIGKILL mid-gait and restarted on the same stream resumes with the saved nulls
and tilts (issue 13, item 5). No network: file:// logs only.

1. A simulated walk (20 min, in motion from 3 s on) is replayed into a raw log; an uninterrupted
   bridge on it is the reference.
2. A bridge with --state S --state-period-s 0.02 runs on the same log and is killed with SIGKILL once
   its saved state is past 100 s of the walk (mid-gait). The state file left behind must be complete
   (saved atomically) and the bridge must not have finished.
3. The stream continues after the last saved sample (the rows after the state's time, replayed into a
   second log); a bridge restarted on it with --state S reports STATUS.state_loaded = 1 and publishes,
   for every sample, exactly the reference's estimate (knee, velocity, tilts, nulls, flags): nulls
   and tilts resumed. A bridge started on the continuation without a state reports state_loaded = 0,
   re-initialises (kInitialising) in motion (kInitInMotion) and loses the nulls (its method E null is
   the mean gyro of a window in motion).

    bridge_kill_restart.py GYROGONIO WORKDIR   (the .venv python; PYTHONPATH = the generated types)
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import lcm
from gyrogonio_lcm import bridge_status_t, knee_t

K_INITIALISING, K_INIT_IN_MOTION, SHANK = 1, 1 << 10, 16


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"FAIL ({r.returncode}): {' '.join(cmd)}\n{r.stderr}")
    return r


def read_log(path):
    knees, statuses = [], []
    for ev in lcm.EventLog(path, "r"):
        if ev.channel == "GYROGONIO_KNEE":
            knees.append(knee_t.decode(ev.data))
        elif ev.channel == "GYROGONIO_STATUS":
            statuses.append(bridge_status_t.decode(ev.data))
    return knees, statuses


def fields(k):
    return (k.utime, k.knee_deg, k.knee_vel_dps, k.thigh_tilt_deg, k.shank_tilt_deg, k.thigh_null_dps,
            k.shank_null_dps, k.flags)


def main():
    exe, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    p = lambda name: os.path.join(work, name)
    method = "E"  # its null comes from the start of the trial only: what a restart in motion loses
    run([exe, "simulate", "--scenario", "walking", "--duration-s", "1200", "--seed", "3", "-o", p("walk.csv")])
    run([exe, "replay", p("walk.csv"), "--lcm-url", f"file://{p('walk.lcmlog')}?mode=w", "--time-base", "trial",
         "--speed", "0", "-q"])
    bridge = [exe, "bridge", "-m", method, "-q"]
    run(bridge + ["--lcm-url", f"file://{p('walk.lcmlog')}", "--publish-url", f"file://{p('ref.lcmlog')}?mode=w"])
    ref = {k.utime: fields(k) for k in read_log(p("ref.lcmlog"))[0]}

    state = p("state.json")
    proc = subprocess.Popen(bridge + ["--lcm-url", f"file://{p('walk.lcmlog')}", "--publish-url",
                                      f"file://{p('killed.lcmlog')}?mode=w", "--state", state,
                                      "--state-period-s", "0.02"], stderr=subprocess.PIPE, text=True)
    t_saved = -1.0
    deadline = time.time() + 60
    while time.time() < deadline and proc.poll() is None:
        if os.path.exists(state):
            try:
                t_saved = json.load(open(state))["state"]["thigh"]["t_prev_s"]
            except (ValueError, KeyError):
                sys.exit("FAIL: the saved state was not complete JSON (not written atomically)")
            if t_saved > 100.0:
                break
        time.sleep(0.002)
    if proc.poll() is not None:
        sys.exit(f"FAIL: the bridge finished (exit {proc.returncode}) before it could be killed mid-gait; "
                 f"state at {t_saved} s")
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    if proc.returncode != -signal.SIGKILL:
        sys.exit(f"FAIL: the bridge was not killed by SIGKILL: {proc.returncode}")
    saved = json.load(open(state))  # whatever the kill interrupted, the file is a whole state
    t_saved = saved["state"]["thigh"]["t_prev_s"]
    if not (100.0 < t_saved < 1190.0):
        sys.exit(f"FAIL: the state left by the killed bridge is at {t_saved} s, not mid-gait")
    # Walking since 3 s: the state is mid-gait (the thigh swings: no rest flag, a large rate)
    print(f"bridge_kill_restart: killed at {t_saved:.2f} s of the walk; saved thigh null "
          f"{saved['state']['thigh']['null_dps']:.4f} deg/s, tilt {saved['state']['thigh']['tilt_deg']:.3f} deg")

    # The stream goes on after the last saved sample.
    lines = open(p("walk.csv")).read().splitlines(keepends=True)
    rest = [r for r in lines[1:] if float(r.split(",", 1)[0]) > t_saved + 1e-9]
    open(p("cont.csv"), "w").write(lines[0] + "".join(rest))
    run([exe, "replay", p("cont.csv"), "--lcm-url", f"file://{p('cont.lcmlog')}?mode=w", "--time-base", "trial",
         "--speed", "0", "-q"])
    r = run(bridge[:-1] + ["--lcm-url", f"file://{p('cont.lcmlog')}", "--publish-url",
                           f"file://{p('resumed.lcmlog')}?mode=w", "--state", state])
    if "loaded" not in r.stderr:
        sys.exit(f"FAIL: the restarted bridge did not say it loaded the state:\n{r.stderr}")
    knees, statuses = read_log(p("resumed.lcmlog"))
    if len(knees) != len(rest):
        sys.exit(f"FAIL: {len(knees)} estimates after the restart for {len(rest)} samples")
    if not statuses or any(s.state_loaded != 1 for s in statuses):
        sys.exit("FAIL: STATUS.state_loaded is not 1 after a restart with a saved state")
    diff = [k.utime for k in knees if ref.get(k.utime) != fields(k)]
    if diff:
        sys.exit(f"FAIL: {len(diff)} of {len(knees)} resumed estimates differ from the uninterrupted bridge "
                 f"(first at utime {diff[0]})")
    if any(k.flags & (K_INITIALISING | K_INITIALISING << SHANK) for k in knees):
        sys.exit("FAIL: the resumed bridge re-initialised")

    # Without the state: a fresh start in motion.
    run(bridge + ["--lcm-url", f"file://{p('cont.lcmlog')}", "--publish-url", f"file://{p('fresh.lcmlog')}?mode=w"])
    fresh, fstat = read_log(p("fresh.lcmlog"))
    if not fstat or fstat[-1].state_loaded != 0:
        sys.exit("FAIL: STATUS.state_loaded is not 0 without a state")
    if not (fresh[0].flags & K_INITIALISING) or not any(k.flags & K_INIT_IN_MOTION for k in fresh):
        sys.exit("FAIL: a fresh bridge mid-gait did not re-initialise in motion")
    # The fresh start's nulls are the mean gyro of a window in motion; the resumed ones are the saved.
    null_err = max(abs(fresh[-1].thigh_null_dps - saved["state"]["thigh"]["null_dps"]),
                   abs(fresh[-1].shank_null_dps - saved["state"]["shank"]["null_dps"]))
    print(f"bridge_kill_restart: {len(knees)} resumed estimates identical to the uninterrupted bridge (nulls "
          f"{knees[0].thigh_null_dps:.4f}, {knees[0].shank_null_dps:.4f} deg/s as saved); a fresh start mid-gait "
          f"takes nulls {null_err:.2f} deg/s away from them")
    if knees[0].thigh_null_dps != saved["state"]["thigh"]["null_dps"] or \
            knees[0].shank_null_dps != saved["state"]["shank"]["null_dps"]:
        sys.exit("FAIL: the resumed nulls are not the saved ones")
    if not null_err > 1.0:
        sys.exit("FAIL: a fresh start mid-gait should have lost the nulls")
    return 0


if __name__ == "__main__":
    sys.exit(main())
