# SPDX-License-Identifier: MIT
"""The Python package against the command line, run by tests/python/run.sh inside a fresh venv.

    python test_package.py GYROGONIO_BINARY SOURCE_DIR

Checks, on every shipped trial in data/ and every method: gyrogonio.estimate() equals what
`gyrogonio estimate` prints, to its printed precision (the same %.6f text, the same flags); the
KneeEstimator sample by sample and in blocks equals estimate() exactly (bit for bit); the option names
are the command line's; errors are ValueErrors with the library's message; help() documents every
option; simulate() equals `gyrogonio simulate`. Prints 'N passed, M failed' and exits non-zero on a failure.
"""
import csv
import io
import re
import subprocess
import sys
import tempfile
import traceback
from pathlib import Path

import numpy as np

import gyrogonio

BIN = sys.argv[1]
SRC = Path(sys.argv[2])
DATA = SRC / "data"
METHODS = [m[0] for m in gyrogonio.methods()]
COLS = gyrogonio.OUTPUT_COLUMNS

passed = 0
failed = 0


def check(name, fn):
    global passed, failed
    try:
        fn()
        passed += 1
        print(f"ok   {name}")
    except Exception:  # noqa: BLE001 - a test runner reports every failure
        failed += 1
        print(f"FAIL {name}")
        traceback.print_exc()


def read_trial(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    return {h: np.array([float(r[i]) for r in rows[1:]]) for i, h in enumerate(header)}


def sidecar_nulls(path):
    side = path.with_suffix(".nulls.csv")
    if not side.exists():
        return {}
    rows = list(csv.reader(open(side)))
    out = {}
    for r in rows[1:]:
        if len(r) >= 2 and r[0] in ("thigh", "shank"):
            out[f"{r[0]}_previous_null_dps"] = float(r[1])
    return out


def cli_estimate(path, method, *extra):
    r = subprocess.run([BIN, "estimate", str(path), "-m", method, *extra], capture_output=True, text=True, check=True)
    lines = r.stdout.splitlines()
    assert lines[0].split(",") == list(COLS), lines[0]
    return [line.split(",") for line in lines[1:]]


def fixed6(v):
    # As the CLI prints: %.6f, except that a value rounding to zero is 0.000000, never -0.000000 (issue 16).
    s = "%.6f" % v
    return "0.000000" if s == "-0.000000" else s


TRIALS = sorted(p for p in DATA.glob("*.csv") if not p.name.endswith(".nulls.csv"))


def test_estimate_equals_cli():
    assert len(TRIALS) >= 20, TRIALS
    for path in TRIALS:
        trial = read_trial(path)
        nulls = sidecar_nulls(path)
        for m in METHODS:
            want = cli_estimate(path, m)
            got = gyrogonio.estimate(trial, method=m, **nulls)
            assert len(want) == len(got["t_s"]), (path.name, m)
            for k, row in enumerate(want):
                assert float(row[0]) == got["t_s"][k], (path.name, m, k)
                for j, c in enumerate(COLS[1:-1], start=1):
                    assert fixed6(got[c][k]) == row[j], (path.name, m, k, c, got[c][k], row[j])
                assert int(row[-1]) == int(got["flags"][k]), (path.name, m, k)


def test_sidecar_rule_matches_cli_for_a_and_d():
    # The CLI takes methods A/D's previous-day nulls from the sidecar; without them estimate() uses 0,
    # which is what the CLI prints when told so explicitly.
    path = DATA / "able_sit_stand_sit_01.csv"
    want = cli_estimate(path, "A", "--thigh-previous-null-dps", "0", "--shank-previous-null-dps", "0")
    got = gyrogonio.estimate(read_trial(path), method="A")
    assert [fixed6(v) for v in got["knee_deg"]] == [r[1] for r in want]


def test_options_and_convention_equal_cli():
    path = DATA / "walking.csv"
    trial = read_trial(path)
    cases = [("F", {"init_window_s": 1.0, "still_sigma_deg": 0.2, "velocity_lowpass_hz": 10.0},
              ["--init-window-s", "1", "--still-sigma-deg", "0.2", "--velocity-lowpass-hz", "10"]),
             ("E", {"convention": "included", "reset_rule": "cumulative", "fast_atan2": True},
              ["--convention", "included", "--fast-atan2"]),
             ("robust", {"robust_chain": "none", "robust_tau_motion_s": 2.0, "sample_rate_hz": 100.0},
              ["--robust-chain", "none", "--robust-tau-motion-s", "2", "--sample-rate-hz", "100"]),
             ("acc", {"accel_cutoff_hz": 2.5, "accel_order": 2}, ["--accel-cutoff-hz", "2.5"])]
    for m, kw, flags in cases:
        want = cli_estimate(path, m, *flags)
        got = gyrogonio.estimate(trial, method=m, **kw)
        for j, c in enumerate(COLS[1:-1], start=1):
            assert [fixed6(v) for v in got[c]] == [r[j] for r in want], (m, c)


def test_dataframe_input():
    try:
        import pandas as pd
    except ImportError:
        raise AssertionError("pandas is installed by run.sh: it must import")
    path = DATA / "pendulum.csv"
    df = pd.read_csv(path)
    a = gyrogonio.estimate(df, method="F")
    b = gyrogonio.estimate(read_trial(path), method="F")
    for c in COLS:
        assert np.array_equal(a[c], b[c]), c


def test_stateful_estimator_equals_estimate_exactly():
    for path in TRIALS[::3]:
        trial = read_trial(path)
        for m in METHODS:
            ref = gyrogonio.estimate(trial, method=m)
            rate = float(ref["sample_rate_hz"])
            est = gyrogonio.KneeEstimator(m, rate)
            n = len(trial["t_s"])
            cols = [trial[c] for c in gyrogonio.INPUT_COLUMNS]
            for k in range(n):
                o = est.update(*(c[k] for c in cols))
                for c in COLS:
                    assert o[c] == ref[c][k], (path.name, m, k, c, o[c], ref[c][k])
            # In blocks: the state carries over between calls.
            blocks = gyrogonio.KneeEstimator(m, rate)
            cut = n // 3
            first = blocks.update_batch({c: trial[c][:cut] for c in gyrogonio.INPUT_COLUMNS})
            second = blocks.update_batch(**{c: trial[c][cut:] for c in gyrogonio.INPUT_COLUMNS})
            for c in COLS:
                assert np.array_equal(np.concatenate([first[c], second[c]]), ref[c]), (path.name, m, c)
            blocks.reset()
            again = blocks.update_batch(trial)
            assert np.array_equal(again["knee_deg"], ref["knee_deg"]), (path.name, m)


def test_state_continues_bit_for_bit_and_matches_the_cli():
    path = DATA / "walking.csv"
    trial = read_trial(path)
    n = len(trial["t_s"])
    cut = n // 2
    for m in METHODS:
        ref = gyrogonio.estimate(trial, method=m, sample_rate_hz=100.0)
        a = gyrogonio.KneeEstimator(m, 100.0)
        a.update_batch({c: trial[c][:cut] for c in gyrogonio.INPUT_COLUMNS})
        state = a.get_state()
        b = gyrogonio.KneeEstimator(m, 100.0)
        b.set_state(state)
        rest = b.update_batch({c: trial[c][cut:] for c in gyrogonio.INPUT_COLUMNS})
        for c in COLS:
            assert np.array_equal(rest[c], ref[c][cut:]), (m, c)
    # A state of other parameters is refused with the parameter's name.
    other = gyrogonio.KneeEstimator("F", 100.0, null_window_s=0.5)
    try:
        other.set_state(gyrogonio.KneeEstimator("F", 100.0).get_state())
    except ValueError as e:
        assert "null_window_s" in str(e), str(e)
    else:
        raise AssertionError("a state of other parameters was accepted")
    # The CLI's --state-out file continues in Python, and vice versa.
    with tempfile.TemporaryDirectory() as d:
        first = Path(d) / "first.csv"
        lines = path.read_text().splitlines()
        first.write_text("\n".join(lines[:cut + 1]) + "\n")
        st = Path(d) / "s.json"
        subprocess.run([BIN, "estimate", str(first), "-m", "F", "--sample-rate-hz", "100", "--state-out", str(st),
                        "-o", str(Path(d) / "o.csv")], check=True, capture_output=True)
        b = gyrogonio.KneeEstimator("F", 100.0)
        b.set_state(st.read_text())
        rest = b.update_batch({c: trial[c][cut:] for c in gyrogonio.INPUT_COLUMNS})
        ref = gyrogonio.estimate(trial, method="F", sample_rate_hz=100.0)
        assert np.array_equal(rest["knee_deg"], ref["knee_deg"][cut:])


def test_option_names_are_the_cli_long_options():
    text = subprocess.run([BIN, "estimate", "--help"], capture_output=True, text=True, check=True).stdout
    cli = {o[2:].replace("-", "_") for o in re.findall(r"--[a-z0-9][a-z0-9-]*", text)}
    py = set(gyrogonio.options())
    assert py <= cli, sorted(py - cli)
    # What the command line has beyond them is about files, columns and units, not the estimator.
    input_only = {"help", "output", "method", "map", "accel_unit", "gyro_unit", "thigh_axes", "shank_axes",
                  "thigh_tilt_offset_deg", "shank_tilt_offset_deg", "calibration", "config",
                  }
    missing = {o for o in cli - py if o not in input_only and not o.startswith(("delimiter", "units", "time",
                                                                                 "repeated", "state", "format",
                                                                                 "jobs", "thigh_hinge",
                                                                                 "shank_hinge"))}
    assert not missing, sorted(missing)


def test_help_documents_every_option():
    doc = gyrogonio.estimate.__doc__
    for name in gyrogonio.options():
        assert name in doc, name
    assert "robust_tau_motion_s" in gyrogonio.KneeEstimator.__doc__


def test_errors_are_value_errors_with_the_library_message():
    trial = read_trial(DATA / "walking.csv")
    cases = [(dict(method="F", init_window_s=-1.0), "init_window_s"),
             (dict(method="Z"), "expected one of A, B, C, D, E, F, acc, robust"),
             (dict(method="F", no_such_option=1.0), "unknown option 'no_such_option'"),
             (dict(method="robust", robust_chain="knee"), "expected none, hip or ankle"),
             (dict(method="F", reset_rule=3.0), "expected a string")]
    for kw, text in cases:
        try:
            gyrogonio.estimate(trial, **kw)
        except ValueError as e:
            assert text in str(e), (kw, str(e))
        else:
            raise AssertionError(f"no ValueError for {kw}")
    bad = dict(trial)
    del bad["shank_gz_dps"]
    try:
        gyrogonio.estimate(bad)
    except ValueError as e:
        assert "shank_gz_dps" in str(e)
    else:
        raise AssertionError("no ValueError for a missing column")
    try:
        gyrogonio.KneeEstimator("F", 0.0)
    except ValueError as e:
        assert "sample_rate_hz" in str(e)
    else:
        raise AssertionError("no ValueError for a zero rate")


def test_simulate_equals_cli():
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "w.csv"
        subprocess.run([BIN, "simulate", "--scenario", "walking", "--seed", "3", "--duration-s", "6", "-o", str(out)],
                       check=True, capture_output=True)
        want = read_trial(out)
    got = gyrogonio.simulate("walking", seed=3, duration_s=6)
    assert set(want) == set(got), (sorted(want), sorted(got))
    for c in want:
        assert np.array_equal(want[c], got[c]), c
    try:
        gyrogonio.simulate("walking", no_such=1)
    except ValueError as e:
        assert "no-such" in str(e)
    else:
        raise AssertionError("no ValueError for an unknown simulator parameter")


def test_evaluate_equals_cli():
    paths = [str(DATA / f"able_sit_stand_sit_0{i}.csv") for i in (1, 2, 3)]
    args = ["--methods", "B,E,F,acc,robust", "--cutoffs", "none,2.5"]
    r = subprocess.run([BIN, "eval", *paths, *args, "--format", "json"], capture_output=True, text=True, check=True)
    want_json = __import__("json").loads(r.stdout)
    want_text = subprocess.run([BIN, "eval", *paths, *args], capture_output=True, text=True, check=True).stdout
    got = gyrogonio.evaluate(paths, methods=["B", "E", "F", "acc", "robust"], cutoffs=["none", 2.5])
    assert got["json"] == want_json
    assert got["text"] == want_text
    # The same trials as DataFrames named by their paths (the sidecar nulls matter only for A/D).
    import pandas as pd
    frames = [(p, pd.read_csv(p)) for p in paths]
    again = gyrogonio.evaluate(frames, methods=["B", "E", "F", "acc", "robust"], cutoffs=["none", 2.5])
    assert again["json"] == want_json
    r2 = subprocess.run([BIN, "eval", *paths, *args, "--format", "json", "--velocity-diff", "central", "--p-adjust",
                         "holm"], capture_output=True, text=True, check=True)
    holm = gyrogonio.evaluate(paths, methods=["B", "E", "F", "acc", "robust"], cutoffs=["none", 2.5],
                              velocity_diff="central", p_adjust="holm")
    assert holm["json"] == __import__("json").loads(r2.stdout)
    summary = got["summary"]
    row = summary[(summary["row"] == "F") & (summary["metric"] == "angle_ref")]
    assert len(row) == 1 and abs(float(row["mean"].iloc[0]) - want_json["summary"][2]["angle_ref"]["mean"]) == 0.0
    try:
        gyrogonio.evaluate([{"t_s": [0.0, 0.01]}])
    except ValueError as e:
        assert "thigh_ax_g" in str(e)
    else:
        raise AssertionError("no ValueError for a trial without its columns")



def test_six_axis_trials():
    # A 6-axis knee trial: evaluate() reads it as `gyrogonio eval` does; estimate() returns what
    # `gyrogonio estimate` prints for the same file and options (robust: the 6-axis knee with the hinge
    # axes identified over the trial, online, or stated; F and acc on the hinge-plane projections).
    import pandas as pd
    with tempfile.TemporaryDirectory() as d:
        path = str(Path(d) / "walk6.csv")
        subprocess.run([BIN, "simulate", "--imu", "6axis", "--scenario", "walking", "--seed", "2", "--duration-s",
                        "20", "--mounting", "random", "-o", path], check=True)
        r = subprocess.run([BIN, "eval", path, "--methods", "F,robust", "--cutoffs", "none", "--robust-align",
                            "--format", "json"], capture_output=True, text=True, check=True)
        got = gyrogonio.evaluate([path], methods=["F", "robust"], cutoffs=["none"], robust_align=True)
        assert got["json"] == __import__("json").loads(r.stdout)
        trial = read_trial(path)  # Python's float(), correctly rounded as the CLI's reader
        axes = {seg: [float(trial[f"true_{seg}_hinge_{c}"][0]) for c in "xyz"] for seg in ("thigh", "shank")}
        stated = ["--thigh-hinge-axis", ",".join(repr(x) for x in axes["thigh"]),
                  "--shank-hinge-axis", ",".join(repr(x) for x in axes["shank"])]
        cases = [
            ("robust", [], {}),
            ("robust", ["--hinge-online"], {"hinge_online": True}),
            ("robust", ["--robust-align", "--tau-acc-s", "2.5"], {"robust_align": True, "tau_acc_s": 2.5}),
            ("robust", stated, {"thigh_hinge_axis": axes["thigh"], "shank_hinge_axis": axes["shank"]}),
            ("F", [], {}),
            ("F", ["--robust-align", "--convention", "included"], {"robust_align": True, "convention": "included"}),
            ("B", stated, {"thigh_hinge_axis": ",".join(repr(x) for x in axes["thigh"]),
                           "shank_hinge_axis": ",".join(repr(x) for x in axes["shank"])}),
            ("acc", ["--sample-rate-hz", "100"], {"sample_rate_hz": 100.0}),
        ]
        for method, args, kw in cases:
            want = cli_estimate(path, method, *args)
            got = gyrogonio.estimate(trial, method=method, **kw)
            assert len(want) == len(got["t_s"]) == len(trial["t_s"]), (method, args)
            assert "6-axis input" in got["note"], got["note"]
            for k, row in enumerate(want):
                assert float(row[0]) == got["t_s"][k], (method, args, k)
                for j, c in enumerate(COLS[1:-1], start=1):
                    assert fixed6(got[c][k]) == row[j], (method, args, k, c, got[c][k], row[j])
                assert int(row[-1]) == int(got["flags"][k]), (method, args, k)
        # Some but not all of the six axes: an error naming the missing ones, not the planar estimate.
        try:
            gyrogonio.estimate(pd.DataFrame(trial).drop(columns=["shank_gy_dps"]), method="robust")
        except ValueError as e:
            assert "shank_gy_dps" in str(e) and "missing" in str(e), str(e)
        else:
            raise AssertionError("estimate() read a trial with five of the six extra axes")
        # The 6-axis options are for 6-axis trials: KneeEstimator (planar) refuses them.
        try:
            gyrogonio.KneeEstimator("robust", 100.0, hinge_online=True)
        except ValueError as e:
            assert "hinge_online" in str(e), str(e)
        else:
            raise AssertionError("KneeEstimator took a 6-axis option")


for name, fn in list(globals().items()):
    if name.startswith("test_") and callable(fn):
        check(name, fn)
print(f"{passed} passed, {failed} failed")
sys.exit(1 if failed else 0)
