#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The bridge's diagnostics (issue 17, item 3), each on a file:// log written here, through the real
binary:

  rate        a 1 kHz stream at the default nominal 100 Hz: STATUS2 warns (WARN_RATE, the words) and so
              does stderr; the last STATUS after the end of the log keeps the measured rate (not 0)
  rate0       --sample-rate-hz 0 takes the measured 1000 Hz: no warning, STATUS2.nominal_rate_hz 1000,
              and every sample is estimated (the messages held back while measuring are not lost)
  period      per-period counters: 7 drops and 2 malformed messages in one period only; the period
              counts add up to the totals
  resync      a sequence jump of 10^15 is one re-synchronisation, not 10^15 drops; a real loss of 5 is
              still 5 drops
  prefix      a log of GYROGONIO_* channels bridged with --prefix LEFT: exit 3 naming GYROGONIO
  help        `bridge --help` lists every method, and -m robust runs
  multi       --prefix LEFT --prefix RIGHT on a log of both legs: each prefix's KNEE equals a bridge of that
              prefix alone, each has its own STATUS and STATUS2 (prefix named)
  knee2       every KNEE has its KNEE2 (same seq and values; on a file:// log the receive times are the
              log clock: the newest raw utime when the sample arrived)
  input       estimate's unit and axis-map options: a log in m/s^2 and rad/s with swapped, negated axes
              and a tilt offset, bridged with --accel-unit mps2 --gyro-unit rads --thigh-axes ... gives
              the KNEE messages of the plain log; `estimate` on that log with the same options agrees
  plausible   the plausibility check on the bridge (issue 16 item 2): m/s^2 read as g warns once (naming
              --accel-unit) over a 35 s stream, a board turned 90 deg once (--thigh-axes), a plausible stream
              not at all; every sample is still estimated
  input6      the same for 6-axis messages (raw_imu_t on RAW6_*, two boards at arbitrary mountings): m/s^2,
              rad/s, a 3-axis map (x=ay,y=-az,z=-ax) and tilt offsets give the plain log's KNEE (-m robust,
              the hinge axes found online); --calibration on the messages' six raw counts agrees to their
              quantisation; `estimate` on the log with the same options agrees; a planar-only map is exit 2

    diagnostics.py GYROGONIO WORKDIR   (the .venv's python; PYTHONPATH = the generated types)
"""
import math
import os
import subprocess
import sys

import lcm
from gyrogonio_lcm import bridge_status2_t, bridge_status_t, knee2_t, knee_t, raw_cluster_t, raw_imu_t

T0 = 1_700_000_000_000_000
FAIL = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    if not cond:
        FAIL.append(what)


def motion(t):
    """A still second, then a swing; thigh and shank (tilt deg, rate deg/s)."""
    m = 1.0 if t > 1.0 else 0.0
    w = 2 * math.pi * 0.8
    th = 10 + m * 20 * math.sin(w * (t - 1))
    sh = th + 30 + m * 25 * math.sin(w * (t - 1) - 0.7)
    dth = m * 20 * w * math.cos(w * (t - 1))
    dsh = dth + m * 25 * w * math.cos(w * (t - 1) - 0.7)
    return (th, dth + 0.7), (sh, dsh - 0.4)


def cluster_msg(utime, seq, tilt_deg, rate_dps, accel_scale=1.0, gyro_scale=1.0, swap=False, offset_deg=0.0):
    m = raw_cluster_t()
    m.utime, m.seq = utime, seq
    r = math.radians(tilt_deg + offset_deg)
    ax, ay = math.cos(r), -math.sin(r)
    if swap:  # the sensor's ax is the segment's -y, its ay the segment's x: x=ay, y=-ax
        ax, ay = -ay, ax
    m.ax_g, m.ay_g, m.gz_dps = ax * accel_scale, ay * accel_scale, rate_dps * gyro_scale
    m.raw_counts = [0, 0, 0]
    return m.encode()


def write_log(path, prefix, rate_hz, seconds, seq_of=lambda k: k, skip=lambda k: False, extra=lambda k: [],
              **kw):
    if os.path.exists(path):
        os.remove(path)
    log = lcm.EventLog(path, "w", overwrite=True)
    period = round(1e6 / rate_hz)
    for k in range(int(seconds * rate_hz)):
        u = T0 + k * period
        for ch, data in extra(k):
            log.write_event(u, ch, data)
        if skip(k):
            continue
        (th, dth), (sh, dsh) = motion(k / rate_hz)
        log.write_event(u, prefix + "_RAW_THIGH", cluster_msg(u, seq_of(k), th, dth, **kw))
        log.write_event(u + 100, prefix + "_RAW_SHANK", cluster_msg(u, seq_of(k), sh, dsh, **kw))
    log.close()


def rot(axis, deg):
    r = math.radians(deg)
    c, s_ = math.cos(r), math.sin(r)
    m = [[1.0 if i == j else 0.0 for j in range(3)] for i in range(3)]
    i, j = (axis + 1) % 3, (axis + 2) % 3
    m[i][i], m[i][j], m[j][i], m[j][j] = c, -s_, s_, c
    return m


def mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def in_board(m, v):  # M^T v
    return [sum(m[k][i] * v[k] for k in range(3)) for i in range(3)]


MOUNT = [mul(rot(0, 35.0), mul(rot(1, -20.0), rot(2, 50.0))), mul(rot(0, -60.0), mul(rot(1, 15.0), rot(2, -110.0)))]
MAP6 = ([1, 2, 0], [1.0, -1.0, -1.0])  # x=ay, y=-az, z=-ax


def imu_values(tilt_deg, rate_dps, mount):
    """A board at `mount` on a segment at `tilt_deg` (world: x up, z lateral; the segment is Rz(tilt)),
    still but for the rotation about the hinge: (ax, ay, az) in g, (gx, gy, gz) in deg/s."""
    m = mul(rot(2, tilt_deg), mount)
    return in_board(m, [1.0, 0.0, 0.0]) + in_board(m, [0.0, 0.0, rate_dps])


def imu_msg(utime, seq, v, counts=None):
    m = raw_imu_t()
    m.utime, m.seq = utime, seq
    m.ax_g, m.ay_g, m.az_g, m.gx_dps, m.gy_dps, m.gz_dps = v
    m.has_raw = counts is not None
    m.raw_counts = counts if counts is not None else [0] * 6
    return m.encode()


def write_log6(path, prefix, seconds, kind="plain", offset_deg=5.0):
    """kind: plain (g, deg/s, the board's axes), odd (m/s^2, rad/s, axes such that MAP6 and the tilt
    offset give back the plain values) or counts (raw counts: 1e6 per g, 1e3 per deg/s, offset 100)."""
    if os.path.exists(path):
        os.remove(path)
    log = lcm.EventLog(path, "w", overwrite=True)
    c, s_ = math.cos(math.radians(offset_deg)), math.sin(math.radians(offset_deg))
    for k in range(int(seconds * 100)):
        u = T0 + k * 10_000
        for b, ((tilt, rate), channel) in enumerate(zip(motion(k / 100.0), ("_RAW6_THIGH", "_RAW6_SHANK"))):
            p = imu_values(tilt, rate, MOUNT[b])
            if kind == "odd":
                v = []
                for q in (p[0:3], p[3:6]):
                    mapped = [q[0] * c + q[1] * s_, q[1] * c - q[0] * s_, q[2]]  # turned back by the offset
                    sensor = [0.0] * 3
                    for i in range(3):
                        sensor[MAP6[0][i]] = MAP6[1][i] * mapped[i]
                    v.append(sensor)
                data = imu_msg(u, k, [x * 9.80665 for x in v[0]] + [x * math.pi / 180 for x in v[1]])
            elif kind == "counts":
                counts = [round(100 + 1e6 * x) for x in p[0:3]] + [round(100 + 1e3 * x) for x in p[3:6]]
                data = imu_msg(u, k, [0.0] * 6, counts)
            else:
                data = imu_msg(u, k, p)
            log.write_event(u + 100 * b, prefix + channel, data)
    log.close()


def bridge(g, work, name, raw, args):
    est = os.path.join(work, name + ".est.lcmlog")
    if os.path.exists(est):
        os.remove(est)
    r = subprocess.run([g, "bridge", "--lcm-url", f"file://{raw}?mode=r&speed=0", "--publish-url",
                        f"file://{est}?mode=w"] + args, capture_output=True, text=True)
    out = {"rc": r.returncode, "stderr": r.stderr, "knee": [], "status": [], "status2": [], "knee2": [], "by": {}}
    if os.path.exists(est):
        for ev in lcm.EventLog(est, "r"):
            out["by"].setdefault(ev.channel, []).append(ev.data)
            if ev.channel.endswith("_KNEE2"):
                out["knee2"].append(knee2_t.decode(ev.data))
            elif ev.channel.endswith("_KNEE"):
                out["knee"].append(knee_t.decode(ev.data))
            elif ev.channel.endswith("_STATUS2"):
                out["status2"].append(bridge_status2_t.decode(ev.data))
            elif ev.channel.endswith("_STATUS"):
                out["status"].append(bridge_status_t.decode(ev.data))
    return out


def main():
    g, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)

    # rate: 1 kHz at the default nominal 100 Hz
    raw = os.path.join(work, "khz.lcmlog")
    write_log(raw, "D", 1000, 4)
    r = bridge(g, work, "khz", raw, ["--prefix", "D"])
    check(r["rc"] == 0, f"rate: bridge exit 0 ({r['rc']})")
    warned = [s for s in r["status2"] if s.warnings & bridge_status2_t.WARN_RATE]
    check(len(warned) >= 2 and "1000.0 Hz" in warned[0].warning and "--sample-rate-hz 1000" in warned[0].warning,
          f"rate: STATUS2 warns with the measured rate ({len(warned)} of {len(r['status2'])})")
    check(all(s.nominal_rate_hz == 100 for s in r["status2"]), "rate: STATUS2.nominal_rate_hz 100")
    check("warning: measured rate 1000.0 Hz" in r["stderr"], "rate: stderr warns")
    last = r["status"][-1]
    check(last.state == bridge_status_t.RUNNING and abs(last.thigh.rate_hz - 1000) < 20,
          f"rate: the last STATUS keeps the measured rate ({last.thigh.rate_hz:.1f} Hz), not 0")

    # rate0: --sample-rate-hz 0
    r0 = bridge(g, work, "khz0", raw, ["--prefix", "D", "--sample-rate-hz", "0"])
    check(r0["rc"] == 0 and "measured 1000 Hz" in r0["stderr"], "rate0: stderr says the measured 1000 Hz")
    check(not any(s.warnings for s in r0["status2"]) and "warning" not in r0["stderr"], "rate0: no warning")
    check(r0["status2"] and all(abs(s.nominal_rate_hz - 1000) < 1e-6 for s in r0["status2"]), "rate0: STATUS2.nominal_rate_hz 1000")
    check(len(r0["knee"]) == 4000, f"rate0: every sample estimated ({len(r0['knee'])} of 4000)")
    r1 = bridge(g, work, "khz1", raw, ["--prefix", "D", "--sample-rate-hz", "1000"])
    worst = max(abs(x.knee_deg - y.knee_deg) for x, y in zip(r0["knee"], r1["knee"])) if r1["knee"] else 1e9
    check(len(r1["knee"]) == 4000 and worst < 1e-6, f"rate0: the estimates equal --sample-rate-hz 1000's ({worst:.1e} deg)")

    # period: 7 drops in [2 s, 3 s), 2 malformed messages in [3 s, 4 s)
    raw = os.path.join(work, "period.lcmlog")
    garbage = lambda k: [("P_RAW_THIGH", b"\x01\x02\x03")] if k in (320, 350) else []
    write_log(raw, "P", 100, 6, skip=lambda k: 230 <= k < 237, extra=garbage)
    r = bridge(g, work, "period", raw, ["--prefix", "P"])
    s2 = r["status2"]
    drops = [s.thigh.dropped_period for s in s2]
    mal = [s.malformed_period for s in s2]
    check(sorted(drops)[-1] == 7 and sum(drops) == 7 and s2[-1].thigh.dropped == 7,
          f"period: 7 drops in one period ({drops})")
    check(sorted(mal)[-1] == 2 and sum(mal) == 2 and s2[-1].malformed == 2, f"period: 2 malformed in one period ({mal})")
    check(sum(s.thigh.received_period for s in s2) == s2[-1].thigh.received == 593,
          "period: the received counts of the periods add up to the total (593)")

    # resync: seq jumps by 10^15 at k = 200; 5 samples lost at k = 400
    raw = os.path.join(work, "resync.lcmlog")
    write_log(raw, "R", 100, 6, seq_of=lambda k: k if k < 200 else k + 10**15, skip=lambda k: 400 <= k < 405)
    r = bridge(g, work, "resync", raw, ["--prefix", "R"])
    last = r["status2"][-1]
    check(last.thigh.resyncs == 1 and last.shank.resyncs == 1, f"resync: one re-synchronisation ({last.thigh.resyncs})")
    check(last.thigh.dropped == 5 and r["status"][-1].thigh.dropped == 5,
          f"resync: drops 5, not 10^15 ({last.thigh.dropped})")
    check("re-synchronisations 1" in r["stderr"], "resync: the summary counts it")

    # prefix: GYROGONIO_* bridged as LEFT
    raw = os.path.join(work, "gyro.lcmlog")
    write_log(raw, "GYROGONIO", 100, 1)
    r = bridge(g, work, "prefix", raw, ["--prefix", "LEFT"])
    check(r["rc"] == 3 and "LEFT_RAW_THIGH" in r["stderr"] and "prefix(es) GYROGONIO" in r["stderr"],
          f"prefix: exit 3 naming the prefix found ({r['rc']}: {r['stderr'].strip().splitlines()[-1:]})")
    r = bridge(g, work, "prefix0", raw, ["--prefix", "LEFT", "--sample-rate-hz", "0"])
    check(r["rc"] == 3 and "prefix(es) GYROGONIO" in r["stderr"], "prefix: the same with --sample-rate-hz 0")

    # help: every method, and robust runs
    h = subprocess.run([g, "bridge", "--help"], capture_output=True, text=True).stdout
    for m in ["A", "B", "C", "D", "E", "F", "acc", "robust"]:
        check(f"{m}: " in h, f"help: lists method {m}")
    r = bridge(g, work, "robust", raw, ["--prefix", "GYROGONIO", "-m", "robust"])
    check(r["rc"] == 0 and len(r["knee"]) == 100 and r["knee"][0].method == "robust", "help: -m robust runs")

    # multi: two legs in one log, one bridge process
    both = os.path.join(work, "both.lcmlog")
    write_log(os.path.join(work, "left.lcmlog"), "LEFT", 100, 4)
    write_log(os.path.join(work, "right.lcmlog"), "RIGHT", 100, 4, offset_deg=12.0, skip=lambda k: 150 <= k < 153)
    log = lcm.EventLog(both, "w", overwrite=True)
    evs = []
    for name in ("left", "right"):
        for ev in lcm.EventLog(os.path.join(work, name + ".lcmlog"), "r"):
            evs.append((ev.timestamp, ev.channel, ev.data))
    for t, ch, data in sorted(evs, key=lambda e: (e[0], e[1])):
        log.write_event(t, ch, data)
    log.close()
    r = bridge(g, work, "both", both, ["--prefix", "LEFT", "--prefix", "RIGHT"])
    left = bridge(g, work, "leftonly", os.path.join(work, "left.lcmlog"), ["--prefix", "LEFT"])
    right = bridge(g, work, "rightonly", os.path.join(work, "right.lcmlog"), ["--prefix", "RIGHT"])
    check(r["rc"] == 0, f"multi: exit 0 ({r['rc']})")
    check(r["by"].get("LEFT_KNEE") == left["by"].get("LEFT_KNEE") and len(left["by"]["LEFT_KNEE"]) == 400,
          "multi: LEFT_KNEE equals the LEFT-only bridge's (400)")
    check(r["by"].get("RIGHT_KNEE") == right["by"].get("RIGHT_KNEE") and len(right["by"]["RIGHT_KNEE"]) == 397,
          "multi: RIGHT_KNEE equals the RIGHT-only bridge's (397)")
    ls = [bridge_status2_t.decode(d) for d in r["by"].get("LEFT_STATUS2", [])]
    rs = [bridge_status2_t.decode(d) for d in r["by"].get("RIGHT_STATUS2", [])]
    check(ls and rs and ls[-1].prefix == "LEFT" and rs[-1].prefix == "RIGHT" and ls[-1].thigh.dropped == 0
          and rs[-1].thigh.dropped == 3 and "LEFT_STATUS" in r["by"] and "RIGHT_STATUS" in r["by"],
          "multi: a STATUS and STATUS2 per prefix, each with its own counts")
    ini = os.path.join(work, "multi.ini")
    with open(ini, "w", encoding="utf-8") as f:
        f.write('[bridge]\nprefix = ["LEFT", "RIGHT"]\n')
    rc = bridge(g, work, "bothcfg", both, ["--config", ini])
    check(rc["rc"] == 0 and rc["by"].get("LEFT_KNEE") == r["by"].get("LEFT_KNEE")
          and rc["by"].get("RIGHT_KNEE") == r["by"].get("RIGHT_KNEE"), "multi: a prefix list in --config does the same")
    r2 = bridge(g, work, "dup", both, ["--prefix", "LEFT", "--prefix", "LEFT"])
    check(r2["rc"] == 2, "multi: a prefix given twice is a usage error")

    # knee2: beside every KNEE
    k1, k2 = left["knee"], left["knee2"]
    same = len(k1) == len(k2) and all(a.seq == b.seq and a.utime == b.utime and a.knee_deg == b.knee_deg
                                      and a.flags == b.flags for a, b in zip(k1, k2))
    check(same, f"knee2: one KNEE2 per KNEE, same seq, utime and values ({len(k1)}, {len(k2)})")
    check(all(b.thigh_recv_utime == b.utime and b.shank_recv_utime == b.utime and b.publish_utime == b.utime
              for b in k2), "knee2: on a file:// log the receive and publish times are the log clock")

    # input: units, axes, tilt offset
    plain = os.path.join(work, "plain.lcmlog")
    odd = os.path.join(work, "odd.lcmlog")
    write_log(plain, "I", 100, 5)
    write_log(odd, "I", 100, 5, accel_scale=9.80665, gyro_scale=math.pi / 180, swap=True, offset_deg=5.0)
    opts = ["--accel-unit", "mps2", "--gyro-unit", "rads", "--thigh-axes", "x=ay,y=-ax,z=gz", "--shank-axes",
            "x=ay,y=-ax,z=gz", "--thigh-tilt-offset-deg", "5", "--shank-tilt-offset-deg", "5"]
    a = bridge(g, work, "plain", plain, ["--prefix", "I"])
    b = bridge(g, work, "odd", odd, ["--prefix", "I"] + opts)
    worst = max(abs(x.knee_deg - y.knee_deg) for x, y in zip(a["knee"], b["knee"])) if b["knee"] else 1e9
    check(b["rc"] == 0 and len(a["knee"]) == len(b["knee"]) == 500 and worst < 1e-9,
          f"input: the converted log gives the plain log's knee ({worst:.2e} deg)")
    check(abs(b["knee"][-1].knee_deg - b["knee"][-1].knee_deg) == 0, "input: finite")
    e = subprocess.run([g, "estimate", odd, "-m", "F", "--sample-rate-hz", "100"] + opts, capture_output=True, text=True)
    rows = e.stdout.splitlines()[1:]
    worst = max(abs(float(row.split(",")[1]) - k.knee_deg) for row, k in zip(rows, b["knee"])) if rows else 1e9
    check(e.returncode == 0 and len(rows) == 500 and worst <= 5e-7,
          f"input: estimate on the log with the same options agrees ({worst:.2e} deg)")
    plain_bad = bridge(g, work, "nomap", plain, ["--prefix", "I", "--map", "t_s=time"])
    check(plain_bad["rc"] == 2, "input: --map is not a bridge option (exit 2)")
    check("warning" not in a["stderr"] and "warning" not in b["stderr"],
          "plausible: a plausible stream, and the converted one, give no warning")

    # plausible: m/s^2 read as g over 35 s (the check asks at 1 s and again after its 30 s horizon: one
    # warning); a board turned 90 deg: the tilt at rest named with --thigh-axes; the estimates still flow.
    mps2 = os.path.join(work, "mps2.lcmlog")
    write_log(mps2, "P", 100, 35, accel_scale=9.80665)
    r = bridge(g, work, "mps2", mps2, ["--prefix", "P"])
    n = r["stderr"].count("the accelerometer magnitude")
    check(r["rc"] == 0 and n == 1 and "--accel-unit" in r["stderr"] and "P: the accelerometer magnitude" in r["stderr"],
          f"plausible: m/s^2 as g warns once, naming --accel-unit ({n}; {r['stderr'].strip()[:300]})")
    check(len(r["knee"]) == 3500, f"plausible: every sample is still estimated ({len(r['knee'])} of 3500)")
    turned = os.path.join(work, "turned.lcmlog")
    write_log(turned, "P", 100, 5, offset_deg=90.0)  # thigh 100 deg, shank 130 deg at rest
    r = bridge(g, work, "turned", turned, ["--prefix", "P"])
    check(r["rc"] == 0 and r["stderr"].count("segment tilt at rest") == 1 and "--thigh-axes" in r["stderr"],
          f"plausible: a board turned 90 deg warns once about the tilt at rest ({r['stderr'].strip()[:300]})")

    # input6: the 6-axis forms of the input options on raw_imu_t
    plain6, odd6, counts6 = (os.path.join(work, n + ".lcmlog") for n in ("plain6", "odd6", "counts6"))
    write_log6(plain6, "S", 14)  # long enough for the online hinge identification
    write_log6(odd6, "S", 14, kind="odd")
    write_log6(counts6, "S", 14, kind="counts")
    cal = os.path.join(work, "cal6.csv")
    with open(cal, "w") as f:
        f.write("cluster,axis,offset,scale\n")
        for seg in ("thigh", "shank"):
            for ax in ("ax", "ay", "az"):
                f.write(f"{seg},{ax},100,1000000\n")
            for ax in ("gx", "gy", "gz"):
                f.write(f"{seg},{ax},100,1000\n")
    six = ["--prefix", "S", "-m", "robust", "--hinge-online"]
    opts6 = ["--accel-unit", "mps2", "--gyro-unit", "rads", "--thigh-axes", "x=ay,y=-az,z=-ax", "--shank-axes",
             "x=ay,y=-az,z=-ax", "--thigh-tilt-offset-deg", "5", "--shank-tilt-offset-deg", "5"]
    a6 = bridge(g, work, "plain6", plain6, six)
    b6 = bridge(g, work, "odd6", odd6, six + opts6)
    c6 = bridge(g, work, "counts6", counts6, six + ["--calibration", cal])
    found = a6["knee"] and a6["knee"][-1].flags & (256 | 256 << 16) == 0  # kUncertain clear: axes found
    check(a6["rc"] == 0 and "6-axis input" in a6["stderr"] and len(a6["knee"]) == 1400 and found,
          f"input6: the plain 6-axis log is bridged as 6-axis, the hinge axes found online "
          f"({len(a6['knee'])} estimates)\n{a6['stderr']}")
    last = a6["knee"][-300:]
    moved = max(k.knee_deg for k in last) - min(k.knee_deg for k in last) if last else 0.0
    worst = max(abs(x.knee_deg - y.knee_deg) for x, y in zip(a6["knee"], b6["knee"])) if b6["knee"] else 1e9
    check(b6["rc"] == 0 and len(b6["knee"]) == 1400 and worst < 1e-6 and moved > 10,
          f"input6: m/s^2, rad/s, a 3-axis map and tilt offsets give the plain log's knee ({worst:.2e} deg; "
          f"the knee moves over {moved:.1f} deg in the last 3 s)\n{b6['stderr']}")
    worst = max(abs(x.knee_deg - y.knee_deg) for x, y in zip(a6["knee"], c6["knee"])) if c6["knee"] else 1e9
    check(c6["rc"] == 0 and len(c6["knee"]) == 1400 and worst < 0.01,
          f"input6: --calibration on the six raw counts gives the plain log's knee to their quantisation "
          f"({worst:.2e} deg)\n{c6['stderr']}")
    e6 = subprocess.run([g, "estimate", odd6, "-m", "robust", "--hinge-online", "--sample-rate-hz", "100"] + opts6,
                        capture_output=True, text=True)
    rows = e6.stdout.splitlines()[1:]
    worst = max(abs(float(row.split(",")[1]) - k.knee_deg) for row, k in zip(rows, b6["knee"])) if rows else 1e9
    check(e6.returncode == 0 and len(rows) == 1400 and worst <= 5e-7,
          f"input6: estimate on the 6-axis log with the same options agrees ({worst:.2e} deg)\n{e6.stderr}")
    bad6 = bridge(g, work, "badmap6", plain6, six + ["--thigh-axes", "x=-ay,y=ax,z=-gz"])
    check(bad6["rc"] == 2 and "6-axis" in bad6["stderr"] and "x=-ay,y=ax,z=-gz" in bad6["stderr"],
          f"input6: a planar-only axis map on a 6-axis stream is exit 2 naming it\n{bad6['stderr']}")
    f6 = bridge(g, work, "f6", plain6, ["--prefix", "S", "-m", "F"])
    check(f6["rc"] == 2 and "--thigh-hinge-axis" in f6["stderr"],
          f"input6: method F on a 6-axis stream without stated axes is exit 2 naming the options\n{f6['stderr']}")

    if FAIL:
        sys.exit(f"FAIL: {len(FAIL)} check(s)")
    print("diagnostics: all checks passed")


if __name__ == "__main__":
    main()
