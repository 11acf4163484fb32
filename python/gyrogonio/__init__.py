# SPDX-License-Identifier: MIT
"""gyrogonio: absolute knee angle and angular velocity from two accelerometer + rate-gyro clusters.

After R. Williamson and B. J. Andrews, "Detecting absolute human knee angle and angular velocity using
accelerometers and rate gyroscopes", Med. Biol. Eng. Comput. 39:1-9, 2001, with the paper's methods
A-F, the accelerometers alone ("acc") and "robust". The numbers are those of the command line
(``gyrogonio estimate``), computed by the same C++ code.

    >>> import gyrogonio, pandas as pd
    >>> trial = pd.read_csv("data/able_sit_stand_sit_01.csv")
    >>> out = gyrogonio.estimate(trial, method="F")
    >>> out["knee_deg"][:3]

Columns, frames and signs: docs/conventions.md (cluster x along the segment pointing proximally,
knee flexion = shank tilt - thigh tilt). Flags: bits 0-15 the thigh's, 16-31 the shank's.
"""
from __future__ import annotations

import io as _io
import json as _json
import os as _os
from typing import Any, Iterable, Mapping

import numpy as _np

from . import _gyrogonio

__all__ = ["estimate", "KneeEstimator", "simulate", "evaluate", "methods", "options", "INPUT_COLUMNS", "OUTPUT_COLUMNS",
           "SIX_AXIS_COLUMNS",
           "__version__"]
__version__ = "0.1.0"

#: The input columns every method needs (docs/conventions.md), in the order update() takes them.
INPUT_COLUMNS = ("t_s", "thigh_ax_g", "thigh_ay_g", "thigh_gz_dps", "shank_ax_g", "shank_ay_g", "shank_gz_dps")
#: The output columns, as ``gyrogonio estimate`` writes them.
OUTPUT_COLUMNS = ("t_s", "knee_deg", "knee_vel_dps", "thigh_tilt_deg", "shank_tilt_deg", "thigh_rate_dps",
                  "shank_rate_dps", "thigh_null_dps", "shank_null_dps", "flags")


def methods() -> list[tuple[str, str, str]]:
    """The method table: (name, label, summary) of every method, in order."""
    return [tuple(m) for m in _gyrogonio.methods()]


def options() -> dict[str, str]:
    """Every option of estimate() and KneeEstimator, with its meaning and unit (the CLI's long option
    names with '_' for '-')."""
    return dict(_gyrogonio.options())


def _column(data: Mapping[str, Any], name: str) -> _np.ndarray:
    try:
        col = data[name]
    except (KeyError, IndexError):
        have = list(data.keys()) if hasattr(data, "keys") else []
        raise ValueError(f"missing column '{name}'; the data has: {', '.join(map(str, have))}") from None
    a = _np.ascontiguousarray(_np.asarray(col, dtype=_np.float64))
    if a.ndim != 1:
        raise ValueError(f"column '{name}' must be one-dimensional, not of shape {a.shape}")
    return a


def _option_values(kw: Mapping[str, Any]) -> dict[str, Any]:
    out = {}
    for k, v in kw.items():
        if isinstance(v, (bool, _np.bool_)):
            out[k] = bool(v)
        elif isinstance(v, (int, _np.integer)):
            out[k] = int(v)
        elif isinstance(v, (float, _np.floating)):
            out[k] = float(v)
        elif isinstance(v, str):
            out[k] = v
        else:
            raise ValueError(f"option {k}: expected a number, a bool or a string, not {type(v).__name__}")
    return out


#: The extra columns of a 6-axis knee trial (docs/conventions.md): data with all six is a 6-axis trial.
SIX_AXIS_COLUMNS = ("thigh_az_g", "thigh_gx_dps", "thigh_gy_dps", "shank_az_g", "shank_gx_dps", "shank_gy_dps")

_AXIS_OPTIONS = ("thigh_hinge_axis", "shank_hinge_axis")


def _axis_option(name: str, v: Any) -> Any:
    """A hinge axis given as three numbers becomes the command line's "X,Y,Z"."""
    if isinstance(v, str):
        return v
    try:
        xyz = [float(x) for x in v]
    except TypeError:
        raise ValueError(f"option {name}: expected \"X,Y,Z\" or three numbers") from None
    if len(xyz) != 3:
        raise ValueError(f"option {name}: expected three numbers, got {len(xyz)}")
    return ",".join(repr(x) for x in xyz)


def estimate(data: Mapping[str, Any], method: str = "F", **options: Any) -> dict[str, _np.ndarray]:
    """Knee angle and angular velocity of one trial, sample by sample: ``gyrogonio estimate`` in Python.

    data: a mapping from the canonical column names (INPUT_COLUMNS: t_s, thigh_ax_g, thigh_ay_g,
        thigh_gz_dps, shank_ax_g, shank_ay_g, shank_gz_dps) to 1-D arrays; a pandas DataFrame works
        as it is. Other columns are ignored.
    method: "A".."F" (the paper's), "acc" (the accelerometers alone) or "robust".
    options: the command line's long options with '_' for '-' (see options()), e.g. init_window_s=0.5,
        still_sigma_deg=0.1, robust_tau_motion_s=1.0, thigh_previous_null_dps=0.4, convention="included".
        The sample rate is 1 / the median step of the first 256 samples unless sample_rate_hz is given.

    A 6-axis trial (data with all of SIX_AXIS_COLUMNS as well: each board's six axes, in its own axes at
    any mounting, docs/six-axis.md) is estimated as ``gyrogonio estimate`` estimates a 6-axis file, by the
    same code: "robust" the 6-axis knee, the other methods on each board's projection onto its hinge
    plane; the hinge axes stated (thigh_hinge_axis, shank_hinge_axis: "X,Y,Z" or three numbers) or
    identified over the trial (hinge_online=True: online, as the live bridge does); tau_acc_s,
    bias_motion_tau_s, output_lead_s, align_window_s as on the command line. The sample rate is then
    1 / the median step of the whole trial, as the CLI takes it for a 6-axis file.

    Returns a dict of numpy arrays with the keys of OUTPUT_COLUMNS (flags as uint32) and
    "sample_rate_hz" (the rate used); for a 6-axis trial also "note", the line ``gyrogonio estimate``
    prints on stderr (the path taken and the hinge axes). The values equal those ``gyrogonio
    estimate`` prints, before printing (it rounds to six decimals).

    Raises ValueError with the library's message for a bad parameter, an unknown option or method, a
    missing column, or some but not all of the 6-axis columns.
    """
    opts = dict(options)
    for k in _AXIS_OPTIONS:
        if k in opts:
            opts[k] = _axis_option(k, opts[k])
    six = [c for c in SIX_AXIS_COLUMNS if c in data]
    if six:
        missing = [c for c in SIX_AXIS_COLUMNS if c not in data]
        if missing:
            # The planar columns alone would give the planar estimate without a word.
            raise ValueError("a 6-axis trial needs all six of " + ", ".join(SIX_AXIS_COLUMNS) + "; missing: " +
                             ", ".join(missing) + " (has " + ", ".join(six) + ")")
        names = ("t_s",) + tuple(c for seg in ("thigh", "shank") for c in
                                  (f"{seg}_ax_g", f"{seg}_ay_g", f"{seg}_az_g", f"{seg}_gx_dps", f"{seg}_gy_dps",
                                   f"{seg}_gz_dps"))
        cols = {c: _column(data, c) for c in names}
        return dict(_gyrogonio.estimate_six_axis(method, _option_values(opts), cols))
    cols = [_column(data, c) for c in INPUT_COLUMNS]
    return _gyrogonio.estimate(method, _option_values(opts), *cols)


class KneeEstimator:
    """A knee estimator that keeps its state between calls: a live stream, sample by sample or in blocks.

        est = gyrogonio.KneeEstimator("F", sample_rate_hz=100.0)
        out = est.update(t, thigh_ax_g, thigh_ay_g, thigh_gz_dps, shank_ax_g, shank_ay_g, shank_gz_dps)

    method: as for estimate(); sample_rate_hz: the nominal rate the windows are sized for (each sample's
    own time step is integrated); options: as for estimate() (sample_rate_hz excepted).
    """

    def __init__(self, method: str = "F", sample_rate_hz: float = 100.0, **options: Any) -> None:
        if "sample_rate_hz" in options:
            raise ValueError("give sample_rate_hz once, as the second argument")
        self._e = _gyrogonio.KneeEstimator(method, float(sample_rate_hz), _option_values(options))

    @property
    def method(self) -> str:
        """The method's name."""
        return self._e.method

    @property
    def sample_rate_hz(self) -> float:
        """The nominal sample rate, Hz."""
        return self._e.sample_rate_hz

    def update(self, t_s: float, thigh_ax_g: float, thigh_ay_g: float, thigh_gz_dps: float, shank_ax_g: float,
               shank_ay_g: float, shank_gz_dps: float) -> dict[str, float]:
        """One sample in; a dict with the keys of OUTPUT_COLUMNS out (flags an int)."""
        return self._e.update(float(t_s), float(thigh_ax_g), float(thigh_ay_g), float(thigh_gz_dps),
                              float(shank_ax_g), float(shank_ay_g), float(shank_gz_dps))

    def update_batch(self, data: Mapping[str, Any] | None = None, **arrays: Any) -> dict[str, _np.ndarray]:
        """Many samples in, in order: the columns of INPUT_COLUMNS as a mapping (a DataFrame) or as keyword
        arrays. Float64 C-contiguous arrays are read in place; the GIL is released while estimating. The
        state carries over to the next call, so blocks give the same numbers as one long call."""
        src = data if data is not None else arrays
        cols = [_column(src, c) for c in INPUT_COLUMNS]
        return self._e.update_batch(*cols)

    def reset(self) -> None:
        """Back to the start: the next sample begins a new initialisation."""
        self._e.reset()

    def get_state(self) -> str:
        """Everything needed to continue bit for bit, as the versioned JSON text of docs/state.md (the
        method, rate and parameters it was made with, then the state); what ``estimate --state-out``
        writes, so the two can be exchanged."""
        return self._e.get_state()

    def set_state(self, state: str) -> None:
        """Continues from a state (the JSON text of get_state() or of a ``--state-out`` file). Raises
        ValueError naming the first differing parameter when it was made with other ones."""
        self._e.set_state(str(state))


def simulate(scenario: str = "sit-stand-sit", seed: int = 1, **options: Any) -> dict[str, _np.ndarray]:
    """A simulated trial with its ground truth: ``gyrogonio simulate --scenario S --seed N`` in Python.

    options: the simulator's parameters with '_' for '-' (``gyrogonio simulate --help``), e.g.
    rate_hz=1000, duration_s=20, gyro_noise_dps=0.2, profile="paraplegic". Returns a dict of numpy
    arrays, one per column of the trial CSV (the canonical inputs, ref_knee_deg, fes and the true_*
    columns). Raises ValueError for an unknown scenario or parameter.
    """
    flags = {"--" + k.replace("_", "-"): (str(v).lower() if isinstance(v, bool) else str(v)) for k, v in options.items()}
    csv = _gyrogonio.simulate_csv(scenario, int(seed), flags)
    header, _, body = csv.partition("\n")
    names = header.strip().split(",")
    table = _np.loadtxt(_io.StringIO(body), delimiter=",", ndmin=2) if body.strip() else _np.empty((0, len(names)))
    return {n: table[:, i].copy() for i, n in enumerate(names)}


_EVAL_COLUMNS = INPUT_COLUMNS + ("ref_knee_deg", "fes", "true_knee_deg", "true_knee_vel_dps", "true_thigh_tilt_deg",
                                 "true_shank_tilt_deg")


def _frame(records: list[dict[str, Any]]):
    try:
        import pandas as pd
    except ImportError:
        keys = list(records[0]) if records else []
        return {k: _np.array([r.get(k) for r in records], dtype=object if k in ("trial", "row", "metric", "a", "b")
                             else float) for k in keys}
    return pd.DataFrame.from_records(records)


def evaluate(trials: Iterable[Any], methods: Iterable[str] = ("A", "B", "C", "D", "E", "F", "acc"),
             cutoffs: Iterable[Any] = ("none", 10, 5, 2.5, 1.5, 1), alpha: float = 0.01, ref_cutoff_hz: float = 2.5,
             ref_order: int = 2, velocity_diff: str = "backward", p_adjust: str = "none",
             **options: Any) -> dict[str, Any]:
    """The tables of ``gyrogonio eval``: each method's RMS error against the reference, per trial and as
    mean (SD) over the trials with paired t-tests, computed by the command line's own code.

    trials: paths of trial files (read as ``gyrogonio eval`` reads them, sidecar nulls included), or
        mappings of columns (a DataFrame: INPUT_COLUMNS, ref_knee_deg, and optionally fes and the true_*
        columns), or (name, mapping) pairs.
    methods, cutoffs, alpha, ref_cutoff_hz, ref_order, velocity_diff, p_adjust: as ``--methods``,
        ``--cutoffs``, ``--alpha``, ``--ref-cutoff-hz``, ``--ref-order``, ``--velocity-diff`` and
        ``--p-adjust``; options: as for estimate().

    Returns {"per_trial": one row per trial and method/row with the six metrics (angle_ref, vel_ref,
    angle_raw, vel_raw, angle_true, vel_true), "summary": mean, sd, n, p_vs_best and significant per
    row and metric, "ttests": every pairwise paired t-test, "text": the tables as ``eval`` prints them}.
    The tables are pandas DataFrames when pandas is installed, dicts of numpy arrays otherwise.
    """
    items: list[Any] = []
    for i, t in enumerate(trials):
        if isinstance(t, (str, _os.PathLike)):
            items.append(_os.fspath(t))
            continue
        name, data = t if isinstance(t, tuple) and len(t) == 2 else (f"trial_{i + 1}", t)
        cols = {}
        for c in _EVAL_COLUMNS:
            if c in data:
                cols[c] = _column(data, c)
        items.append((str(name), cols))
    js, text = _gyrogonio.evaluate(items, [str(m) for m in methods], [str(c) for c in cutoffs],
                                   _option_values(options), float(alpha), float(ref_cutoff_hz), int(ref_order),
                                   str(velocity_diff), str(p_adjust))
    doc = _json.loads(js)
    per_trial = []
    for t in doc["trials"]:
        for r in t["rows"]:
            rec = {"trial": t["trial"], "samples": t["samples"], "rate_hz": t["rate_hz"]}
            rec.update({k: (_np.nan if v is None else v) for k, v in r.items()})
            per_trial.append(rec)
    summary = []
    for r in doc["summary"]:
        for metric, v in r.items():
            if metric == "row":
                continue
            summary.append({"row": r["row"], "metric": metric, "mean": v["mean"], "sd": v["sd"], "n": v["n"],
                            "p_vs_best": _np.nan if v["p_vs_best"] is None else v["p_vs_best"],
                            "significant": v["significant"]})
    return {"per_trial": _frame(per_trial), "summary": _frame(summary), "ttests": _frame(doc["ttests"]),
            "text": text, "json": doc}


def _document_options() -> None:
    """Appends every option, with its meaning, to the docstrings of estimate() and KneeEstimator."""
    lines = ["", "    Options (the command line's long options with '_' for '-'):", ""]
    for name, text in _gyrogonio.options():
        lines.append(f"    {name}: {text}")
    table = "\n".join(lines) + "\n"
    estimate.__doc__ = (estimate.__doc__ or "") + table
    KneeEstimator.__doc__ = (KneeEstimator.__doc__ or "") + table
    sim = ["", "    Simulator parameters (--flag as name_with_underscores):", ""]
    for flag, text in _gyrogonio.simulate_params():
        sim.append(f"    {flag[2:].replace('-', '_')}: {text}")
    simulate.__doc__ = (simulate.__doc__ or "") + "\n".join(sim) + "\n"


_document_options()

