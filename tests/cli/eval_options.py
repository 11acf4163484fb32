#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""eval --velocity-diff and --p-adjust against independent truths (ctest eval_velocity_diff_p_adjust).

    eval_options.py GYROGONIO SOURCE_DIR WORK_DIR

--velocity-diff central: on simulated trials with ground truth, the reference velocity comes closer to
the truth, so each method's RMS against the reference moves toward its RMS against the truth; the
results line and the footnote say which difference was used; summarize refuses to mix the two.
--p-adjust holm: every p-value equals Holm's adjustment, computed here from its definition, of the
unadjusted family (a column's comparisons with its best; a metric's pairs), and the marks follow.
"""
import json
import subprocess
import sys
from pathlib import Path

G, SRC, WORK = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
WORK.mkdir(parents=True, exist_ok=True)
failures = []
passed = []


def run(*args, ok=True):
    r = subprocess.run([G, *map(str, args)], cwd=SRC, capture_output=True, text=True)
    if ok and r.returncode != 0:
        raise SystemExit(f"{args}: exit {r.returncode}: {r.stderr}")
    return r


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what)
    (passed if cond else failures).append(what)


# Rhythmic motion, where eq. (10)'s half-sample lag is the reference's visible velocity error. (On the
# slow stand_to_sit transfer the zero-phase 2.5 Hz filter dominates and central is not nearer: there
# vel_ref moves from 1.42 to 1.49 deg/s for B, measured, so it is not claimed.)
trials = ["data/walking.csv", "data/pendulum.csv"]
methods = "B,E,F,robust"
back = json.loads(run("eval", *trials, "--methods", methods, "--cutoffs", "none", "--format", "json").stdout)
cent = json.loads(run("eval", *trials, "--methods", methods, "--cutoffs", "none", "--format", "json",
                      "--velocity-diff", "central").stdout)
closer = 0
total = 0
for tb, tc in zip(back["trials"], cent["trials"]):
    for rb, rc in zip(tb["rows"], tc["rows"]):
        if rb["row"] not in methods.split(","):
            continue
        total += 1
        gap_b = abs(rb["vel_ref"] - rb["vel_true"])
        gap_c = abs(rc["vel_ref"] - rc["vel_true"])
        closer += gap_c < gap_b
        check(rb["vel_true"] == rc["vel_true"] and rb["angle_ref"] == rc["angle_ref"],
              f"{tb['trial']} {rb['row']}: only the reference velocity changes")
check(closer == total and total == 8, f"central reference velocity nearer the truth for {closer} of {total} method rows")
gonio = [r for r in cent["trials"][0]["rows"] if r["row"] == "gonio"][0]
check(gonio["vel_raw"] == 0.0, "the unfiltered goniometer row still equals the unfiltered reference (same difference)")
check("velocity by the central difference" in run("eval", *trials, "--methods", methods, "--cutoffs", "none",
                                                  "--velocity-diff", "central").stdout, "footnote names it")
res_c, res_b = WORK / "c.jsonl", WORK / "b.jsonl"
for p in (res_c, res_b):
    p.unlink(missing_ok=True)
run("eval", trials[0], "--methods", "F", "--cutoffs", "none", "--velocity-diff", "central", "--results", res_c)
run("eval", trials[1], "--methods", "F", "--cutoffs", "none", "--results", res_b)
check('"velocity_diff":"central"' in res_c.read_text(), "the results line records it")
mixed = run("summarize", res_c, res_b, ok=False)
check(mixed.returncode == 3 and "different reference velocities" in mixed.stderr, "summarize refuses to mix them")
again = json.loads(run("summarize", res_c, "--format", "json").stdout)
check("velocity_diff" in json.dumps(again["trials"][0]), "summarize reads it back and keeps it")
check(run("eval", trials[0], "--velocity-diff", "forward", ok=False).returncode == 2, "a bad choice is a usage error")


def holm(ps):
    """Holm's step-down adjustment from its definition (None stays None)."""
    idx = sorted((i for i, p in enumerate(ps) if p is not None), key=lambda i: ps[i])
    m = len(idx)
    out = list(ps)
    running = 0.0
    for j, i in enumerate(idx):
        running = max(running, min(1.0, (m - j) * ps[i]))
        out[i] = running
    return out


plain = json.loads(run("eval", "data/", "--methods", "A,B,C,D,E,F,acc,robust", "--cutoffs", "none", "--jobs", "2",
                       "--format", "json").stdout)
adj = json.loads(run("eval", "data/", "--methods", "A,B,C,D,E,F,acc,robust", "--cutoffs", "none", "--jobs", "2",
                     "--format", "json", "--p-adjust", "holm").stdout)
check(adj.get("p_adjust") == "holm" and "p_adjust" not in plain, "the JSON says which adjustment")
metrics = ["angle_ref", "vel_ref", "angle_raw", "vel_raw", "angle_true", "vel_true"]
rows_p = [r for r in plain["summary"] if r["row"] in ("A", "B", "C", "D", "E", "F", "acc", "robust")]
rows_a = [r for r in adj["summary"] if r["row"] in ("A", "B", "C", "D", "E", "F", "acc", "robust")]
ok = True
for m in metrics:
    fam = [r[m]["p_vs_best"] for r in rows_p if m in r]
    want = holm(fam)
    got = [r[m]["p_vs_best"] for r in rows_a if m in r]
    for w, g, r in zip(want, got, rows_a):
        if (w is None) != (g is None) or (w is not None and abs(w - g) > 1e-12 * max(1.0, w)):
            ok = False
            print("  column", m, r["row"], w, g)
        if g is not None and r[m]["significant"] != (g < adj["alpha"]):
            ok = False
check(ok, "each column's p_vs_best is Holm's adjustment of its unadjusted family, and the marks follow")
ok = True
for m in ("angle_ref", "vel_ref"):
    fam = [t["p"] for t in plain["ttests"] if t["metric"] == m]
    got = [t["p"] for t in adj["ttests"] if t["metric"] == m]
    for w, g in zip(holm(fam), got):
        if (w is None) != (g is None) or (w is not None and abs(w - g) > 1e-12 * max(1.0, w)):
            ok = False
n_rows = len({t["a"] for t in plain["ttests"]} | {t["b"] for t in plain["ttests"]})
check(ok and len(fam) == n_rows * (n_rows - 1) // 2 and n_rows >= 7,
      f"the pairwise p-values are Holm-adjusted over the {len(fam)} pairs of a metric ({n_rows} rows)")
n_plain = sum(t["significant"] for t in plain["ttests"])
n_adj = sum(t["significant"] for t in adj["ttests"])
check(n_adj <= n_plain, f"fewer pairs significant after Holm ({n_plain} -> {n_adj})")
text = run("eval", "data/", "--methods", "B,E,F,robust", "--cutoffs", "none", "--p-adjust", "holm").stdout
check("Holm-adjusted" in text, "the text footnotes say it")
print(f"{len(passed)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
