#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The simulator's measured sensor model is what the real recordings measure, and applies as documented.

    sensor_model.py GYROGONIO SOURCE_DIR

1. `scripts/measure-sensor-model --table preset` on ../shared/real-data/broad-6axis (the source's
   sibling `shared`): every value it prints equals, to the three significant digits the code keeps
   (0.6 %), what `simulate --set evaluation` (whose sensors are `--sensor-model broad`) writes in its
   manifest. Skipped (exit 77) without the recordings unless GYROGONIO_REQUIRE_SHARED=1.
2. `--sensor-model broad` sets exactly those values and leaves an option given on the same command
   line alone: a trial with `--sensor-model broad --gyro-noise-dps 0.2` is byte-identical to one with
   every value spelled out and 0.2.
"""
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path


def main():
    g, src = sys.argv[1], Path(sys.argv[2])
    shared = (src / ".." / "shared" / "real-data" / "broad-6axis").resolve()
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        subprocess.run([g, "simulate", "--set", "evaluation", "--out", str(tmp / "e")], check=True,
                       stdout=subprocess.DEVNULL)
        line = next(l for l in (tmp / "e" / "manifest.txt").read_text().splitlines() if l.startswith("gyrogonio"))
        manifest = dict(re.findall(r"(--[a-z0-9-]+) (\S+)", line))
        # 2: precedence and completeness of the preset, without the recordings
        flags = ["--accel-noise-g", "--gyro-noise-dps", "--gyro-null-dps", "--gyro-between-days-dps",
                 "--gyro-rw-dps-per-sqrt-s", "--gyro-thermal-dps", "--accel-offset-g", "--gyro-scale-error"]
        common = ["simulate", "--scenario", "quiet-standing", "--seed", "5", "--duration-s", "5"]
        spelled = [x for f in flags if f != "--gyro-noise-dps" for x in (f, manifest[f])]
        subprocess.run([g, *common, "--sensor-model", "broad", "--gyro-noise-dps", "0.2", "-o", str(tmp / "a.csv")],
                       check=True, stderr=subprocess.DEVNULL)
        subprocess.run([g, *common, *spelled, "--gyro-noise-dps", "0.2", "-o", str(tmp / "b.csv")], check=True,
                       stderr=subprocess.DEVNULL)
        subprocess.run([g, *common, "-o", str(tmp / "c.csv")], check=True, stderr=subprocess.DEVNULL)
        a, b, c = ((tmp / n).read_bytes() for n in ("a.csv", "b.csv", "c.csv"))
        if a != b:
            print("FAIL: --sensor-model broad with --gyro-noise-dps 0.2 differs from the values spelled out")
            failures += 1
        if a == c:
            print("FAIL: --sensor-model broad changed nothing against the defaults")
            failures += 1
        # 1: the preset against the measurement
        if not shared.is_dir():
            if os.environ.get("GYROGONIO_REQUIRE_SHARED") == "1":
                print(f"FAIL: {shared} is absent and GYROGONIO_REQUIRE_SHARED=1")
                return 1
            print(f"skipped: {shared} is absent")
            return 77 if failures == 0 else 1
        out = subprocess.run([str(src / "scripts" / "measure-sensor-model"), "--table", "preset", str(shared)],
                             check=True, capture_output=True, text=True).stdout
        measured = dict(re.findall(r"\| `(--[a-z0-9-]+)` \| (\S+) \|", out))
        if len(measured) < 6:
            print(f"FAIL: the measurement printed {len(measured)} values:\n{out}")
            return 1
        for flag, value in measured.items():
            m, k = float(value), float(manifest[flag])
            ok = abs(m - k) <= 0.006 * abs(m)
            print(f"{'ok' if ok else 'FAIL'} {flag}: measured {m:.6g}, the simulator's broad model {k:.6g}")
            failures += not ok
    print(f"{'FAILED' if failures else 'passed'}: {failures} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
