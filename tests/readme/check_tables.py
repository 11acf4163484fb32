#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Every figure table in a Markdown file that names its command is what that command prints today.

    check_tables.py GYROGONIO_BINARY SOURCE_DIR [NAME=PATH...] [--update] FILE.md...

A Markdown table (consecutive lines starting with `|`) directly under a comment
`<!-- table-of: COMMAND -->` is checked: COMMAND runs in bash in SOURCE_DIR with $G the binary and
$TMP a fresh empty directory (and each NAME=PATH as $NAME, e.g. a test binary), and the table rows it prints are matched to the documented rows by
their first cell. Each documented number may differ from the printed one by at most two units of
its own last digit (0.88 allows 0.86..0.90, 6.4 allows 6.2..6.6): the stated tolerance of every
documented figure. A documented row the command does not print, a different number of figures in a
row, or a figure outside its tolerance fails, naming the file, the line and both texts. Exit 1 on
any failure or when no table was found; a command that exits 77 (its data is absent) skips its table,
and the run exits 77 when every table was skipped. `--update` rewrites each documented row that has a printed
twin with the printed figures (the documented header and first cells stay), for re-measuring on
purpose; the prose around the tables is still the author's to re-read.
"""
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

NUMBER = re.compile(r"-?\d+(?:\.\d+)?")


def tables(text):
    """(line number, command, [(line number, row text)]) of every checkable table."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        m = re.match(r"\s*<!-- table-of: (.*) -->\s*$", line)
        if not m:
            continue
        j = i + 1
        while j < len(lines) and not lines[j].strip():
            j += 1
        rows = []
        while j < len(lines) and lines[j].startswith("|"):
            rows.append((j + 1, lines[j]))
            j += 1
        yield i + 1, m.group(1), rows


def cells(row):
    return [c.strip() for c in row.strip().strip("|").split("|")]


def figures(cell_list):
    return [n for c in cell_list for n in NUMBER.findall(c.replace("**", ""))]


def within(documented, printed):
    decimals = len(documented.split(".")[1]) if "." in documented else 0
    return abs(float(documented) - float(printed)) <= 2 * 10.0 ** -decimals + 1e-12


_runs = {}


def run_once(command, binary, src, extra):
    """A command named above several tables runs once."""
    if command not in _runs:
        with tempfile.TemporaryDirectory() as tmp:
            env = dict(os.environ, G=binary, TMP=tmp, LC_ALL="C", **extra)
            _runs[command] = subprocess.run(["bash", "-c", command], cwd=src, capture_output=True, text=True, env=env)
    return _runs[command]


def check(command, rows, binary, src, extra):
    run = run_once(command, binary, src, extra)
    if run.returncode == 77:
        return None
    if run.returncode != 0:
        return [f"`{command}` failed (exit {run.returncode}): {run.stderr.strip()[-400:]}"]
    printed = {}
    for line in run.stdout.splitlines():
        if line.startswith("|") and not set(line) <= set("|-: "):
            c = cells(line)
            printed[c[0]] = line
    problems = []
    for line_no, row in rows:
        c = cells(row)
        if set(row) <= set("|-: ") or c[0] == "scenario (trials)" or not figures(c[1:]):
            continue
        if c[0] not in printed:
            problems.append(f"line {line_no}: row '{c[0]}' is not printed by the command")
            continue
        doc, out = figures(c[1:]), figures(cells(printed[c[0]])[1:])
        if len(doc) != len(out) or not all(within(d, o) for d, o in zip(doc, out)):
            problems.append(f"line {line_no}: figures drifted beyond two units of their last digit\n"
                            f"  documented: {row.strip()}\n  printed:    {printed[c[0]].strip()}")
    return problems


def update(path, binary, src, extra):
    lines = path.read_text().split("\n")
    changed = 0
    for _, command, rows in tables(path.read_text()):
        run = run_once(command, binary, src, extra)
        if run.returncode != 0:
            print(f"{path}: `{command}` failed (exit {run.returncode})")
            return 1
        printed = {cells(l)[0]: l for l in run.stdout.splitlines() if l.startswith("|")}
        for line_no, row in rows:
            c = cells(row)
            if c[0] in printed and figures(c[1:]) and lines[line_no - 1] != printed[c[0]]:
                lines[line_no - 1] = "| " + " | ".join([c[0]] + cells(printed[c[0]])[1:]) + " |"
                changed += 1
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text("\n".join(lines))
    os.replace(tmp, path)
    print(f"{path}: {changed} rows updated")
    return 0


def main():
    binary, src = sys.argv[1], Path(sys.argv[2])
    args = [a for a in sys.argv[3:] if a != "--update"]
    extra = dict(a.split("=", 1) for a in args if "=" in a)
    files = [a for a in args if "=" not in a]
    if "--update" in sys.argv[3:]:
        return max(update(src / f, binary, src, extra) for f in files)
    failures = checked = skipped = 0
    for f in files:
        for line_no, command, rows in tables((src / f).read_text()):
            checked += 1
            problems = check(command, rows, binary, src, extra)
            if problems is None:
                skipped += 1
                print(f"skipped {f}:{line_no}: `{command}` exited 77 (its data is absent)")
            elif problems:
                failures += 1
                print(f"{f}:{line_no}: `{command}`")
                for p in problems:
                    print("  " + p)
            else:
                print(f"ok {f}:{line_no}: {len(rows)} rows of `{command}`")
    print(f"{checked - failures - skipped} passed, {failures} failed, {skipped} skipped")
    if failures or checked == 0:
        return 1
    return 77 if skipped == checked else 0


if __name__ == "__main__":
    sys.exit(main())
