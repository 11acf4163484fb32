#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""docs/architecture.md and the README's layout section against the tree (issue 11: "the README's layout
section and docs/architecture.md match the tree"). Fails, naming each, when:
  - a folder of tools/, include/gyrogonio/, tests/ or a script in scripts/ is not named (a new room
    nobody described), or a header of the library or of tools/ is not named in architecture.md;
  - architecture.md or the layout names a path under include/, tools/, tests/, scripts/ or docs/ that
    does not exist (a room that was moved or removed).
    check_architecture.py SOURCE_DIR"""
import re
import sys
from pathlib import Path

root = Path(sys.argv[1])
arch = (root / "docs/architecture.md").read_text()
readme = (root / "README.md").read_text()
m = re.search(r"^## Layout\n(.*?)(?=^## |\Z)", readme, re.S | re.M)
if not m:
    sys.exit("README.md: no '## Layout' section")
layout = m.group(1)
problems = []


def dirs(p):
    return sorted(d.name for d in p.iterdir() if d.is_dir() and not d.name.startswith((".", "_")))


for d in dirs(root / "tools"):
    if f"`tools/{d}/`" not in arch:
        problems.append(f"docs/architecture.md: no row for tools/{d}/")
    if f"`{d}/`" not in layout:
        problems.append(f"README.md layout: tools/ folder {d}/ not named")
for d in dirs(root / "tests"):
    if not re.search(rf"`{re.escape(d)}`", layout):
        problems.append(f"README.md layout: tests/{d} not named")
for s in sorted(p.name for p in (root / "scripts").iterdir() if p.is_file()):
    for name, text in (("docs/architecture.md", arch), ("README.md layout", layout)):
        if f"`{s}`" not in text:
            problems.append(f"{name}: scripts/{s} not named")

# Every header: the library's by its path below include/gyrogonio/ (a header in a folder may be named
# by its file name in the row that names the folder), the tools' by file name.
rows = arch.splitlines()
inc = root / "include/gyrogonio"
for h in sorted(inc.rglob("*.hpp")):
    rel = h.relative_to(inc).as_posix()
    if f"`{rel}`" in arch or f"`gyrogonio/{rel}`" in arch:
        continue
    folder = rel.rsplit("/", 1)[0] if "/" in rel else None
    ok = folder is not None and any(f"`{folder}/" in r and h.name in r for r in rows)
    ok = ok or (folder is None and f"`{h.name}`" in arch)
    if not ok:
        problems.append(f"docs/architecture.md: include/gyrogonio/{rel} not named")
for h in sorted((root / "tools").rglob("*.hpp")):
    area = h.parent.relative_to(root / "tools").as_posix()
    if not any(f"`tools/{area}/`" in r and h.name in r for r in rows) and f"{area}/{h.name}" not in arch:
        problems.append(f"docs/architecture.md: tools/{area}/{h.name} not named in the tools/{area}/ row")

# Paths the two texts name must exist.
for name, text in (("docs/architecture.md", arch), ("README.md layout", layout)):
    for p in sorted(set(re.findall(r"`((?:include|tools|tests|scripts|docs|bench|fuzz|python|lcmtypes)/[\w./-]*)`", text))):
        if not (root / p.rstrip("/")).exists():
            problems.append(f"{name}: names {p}, which does not exist")

for p in problems:
    print(p)
print(f"check_architecture: {len(problems)} problem(s)")
sys.exit(1 if problems else 0)
