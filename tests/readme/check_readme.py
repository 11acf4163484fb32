#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Every command output shown in a Markdown file is the real output of that command today.

    check_readme.py GYROGONIO_BINARY SOURCE_DIR FILE.md...

A fenced block whose first line is `$ $G COMMAND...` is run (bash, in SOURCE_DIR, with $G the binary);
so is `COMMAND` of a `<!-- output-of: $G COMMAND -->` comment on the line before a fenced block, whose
whole content is then the expected output. The block's lines must equal the output's lines in order;
`...` in a line of the block stands for any text, and a line that starts (after spaces) with `...`
ends the comparison (the block shows only the first part). Exit 1 on any difference, naming the file,
the line and both texts: a figure in the docs cannot drift from what the command prints.
"""
import re
import subprocess
import sys
from pathlib import Path


def blocks(text):
    """(line number, command, expected lines) of every checkable block."""
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("```"):
            start = i
            j = i + 1
            while j < len(lines) and not lines[j].startswith("```"):
                j += 1
            body = lines[i + 1:j]
            prev = lines[start - 1] if start > 0 else ""
            m = re.match(r"\s*<!-- output-of: \$G (.*) -->\s*$", prev)
            if body and body[0].startswith("$ $G "):
                yield start + 2, body[0][len("$ $G "):], body[1:]
            elif m:
                yield start + 1, m.group(1), body
            i = j + 1
        else:
            i += 1


def matches(expected, actual):
    if "..." not in expected:
        return expected.rstrip() == actual.rstrip()
    parts = [re.escape(p) for p in expected.rstrip().split("...")]
    return re.fullmatch(".*".join(parts), actual.rstrip()) is not None


def main():
    binary, src, files = sys.argv[1], Path(sys.argv[2]), sys.argv[3:]
    failures = checked = 0
    for f in files:
        path = src / f
        for line_no, command, expected in blocks(path.read_text()):
            run = subprocess.run(["bash", "-c", "\"$G\" " + command], cwd=src, capture_output=True,
                                 text=True, env={"G": binary, "PATH": "/usr/bin:/bin", "LC_ALL": "C"})
            out = run.stdout.splitlines()
            checked += 1
            k = 0
            bad = None
            for e in expected:
                if e.lstrip().startswith("..."):
                    break
                if k >= len(out):
                    bad = (e, "<end of output>")
                    break
                if not matches(e, out[k]):
                    bad = (e, out[k])
                    break
                k += 1
            if bad:
                failures += 1
                print(f"{f}:{line_no}: `{command}` no longer prints what the block shows\n"
                      f"  block:  {bad[0]}\n  output: {bad[1]}")
            else:
                print(f"ok {f}:{line_no}: {command}")
    print(f"{checked - failures} passed, {failures} failed")
    return 1 if failures or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
