# SPDX-License-Identifier: MIT
"""The generated Python types carry the pinned wire fingerprints of tests/lcm/fingerprints.txt.

    fingerprints.py FINGERPRINTS_TXT   (PYTHONPATH: the generated types, or an installed site-packages)
"""
import importlib
import sys


def main() -> None:
    pinned = {}
    for line in open(sys.argv[1], encoding="utf-8"):
        if line.strip() and not line.startswith("#"):
            name, fp = line.split()
            pinned[name] = fp
    bad = []
    for name, fp in pinned.items():
        cls = getattr(importlib.import_module(f"gyrogonio_lcm.{name}"), name)
        got = cls._get_packed_fingerprint().hex()
        if got != fp:
            bad.append(f"{name}: {got}, pinned {fp}")
    if bad:
        sys.exit("FAIL: fingerprints changed:\n  " + "\n  ".join(bad))
    print(f"fingerprints: {len(pinned)} types as pinned")


if __name__ == "__main__":
    main()
