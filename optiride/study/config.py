"""A study written down: ``optiride run --config study.toml`` (or a run's run.json).

A study file (TOML; every table optional, every value in the unit its name says)::

    problem = "paper"                  # paper, grid, or profile (with [[profile]])
    vessel = "bigfoil.toml"            # optional; relative to this file

    [sea]                              # the realisations each condition is scored on
    seeds = 2                          # (each left out: optiride.sea_settings "default",
    wave_seed = 0                      #  the values here)
    duration_s = 300.0                 # scored record per realisation [s]
    transient_s = 25.0                 # discarded start [s]
    dt_s = 0.05                        # time step [s]
    period = "record"                  # the sea periodic on the record, or "simulation"

    [objectives]
    sickness = "msi"                   # msi or msdv
    cavitation = "fraction"            # fraction or smooth
    cavitation_combine = "max"         # max or mean over the foils
    aggregation = "mean"               # mean or worst over conditions

    [constraints]
    max_amp_limit_frac = 0.2           # fractions of time steps, in [0, 1]
    max_rate_limit_frac = 0.2

    [bounds]                           # natural units (problems.base.DEFAULT_BOUNDS);
    tf_kp_rad_per_ms2 = [0.001, 1.0]   # a deg name is in degrees: fl_mean_deg = [0, 15]

    [algorithm]
    name = "nsga2"                     # nsga2, nsga3 or smsemoa
    pop_size = 64
    seed = 1

    [budget]
    n_gen = 1000                       # and/or time_s [s]
    checkpoint_every = 5               # generations; and/or checkpoint_s [s]
                                       # (neither: at most every 30 s)

An operating profile (``problems.profile``) replaces the problem's fixed conditions:
one ``[[profile]]`` table per condition, each with its share of time at sea (weights
are normalised; the "mean" aggregation is then the expected value over the profile)::

    [[profile]]
    speed_kn = 40.0
    ssn = 5                            # or hs = 3.25 [m] and tp = 9.7 [s]
    heading_deg = 180.0                # 0-360: 180 head seas, 0 following
    weight = 0.6                       # share of time at sea

    [[profile]]
    speed_kn = 30.0
    hs = 4.0
    tp = 10.0
    heading_deg = 150.0
    weight = 0.4

(``problem`` may then be left out, or be ``"profile"``.)

A run's ``run.json`` is accepted too: its problem is rebuilt from the configuration it
recorded (the same wave realisations, vessel and settings) with its algorithm, seed and
budget, so the new run reproduces it exactly.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

try:  # Python 3.11+
    import tomllib
except ModuleNotFoundError:  # pragma: no cover - Python 3.10
    import tomli as tomllib

TABLES = {
    "sea": {"seeds": ("n_seeds", int), "wave_seed": ("wave_seed", int),
            "duration_s": ("duration_s", float), "transient_s": ("transient_s", float),
            "dt_s": ("dt_s", float), "period": ("sea_period", str)},
    "objectives": {"sickness": ("sickness", str), "cavitation": ("cavitation", str),
                   "cavitation_combine": ("cavitation_combine", str),
                   "aggregation": ("aggregation", str)},
    "constraints": {"max_amp_limit_frac": ("max_amp_limit_frac", float),
                    "max_rate_limit_frac": ("max_rate_limit_frac", float)},
    "algorithm": {"name": ("algorithm", str), "pop_size": ("pop_size", int),
                  "seed": ("seed", int)},
    "budget": {"n_gen": ("n_gen", int), "time_s": ("time_s", float),
               "checkpoint_every": ("checkpoint_every", int),
               "checkpoint_s": ("checkpoint_s", float)},
}
TOP = ("problem", "vessel", "bounds", "profile") + tuple(TABLES)
DEFAULTS = {"algorithm": "nsga2", "pop_size": 64, "seed": 1, "checkpoint_every": None,
            "checkpoint_s": None}


def _typed(value, kind, where):
    if kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{where} must be an integer, got {value!r}")
        return value
    if kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)) \
                or not math.isfinite(value):
            raise ValueError(f"{where} must be a finite number, got {value!r}")
        return float(value)
    if not isinstance(value, str):
        raise ValueError(f"{where} must be a string, got {value!r}")
    return value


def read_study(path):
    """The plan of a study file or run.json: {"problem" (built, checked), "algorithm",
    "pop_size", "seed", "n_gen", "time_s", "checkpoint_every", "checkpoint_s" (None: not
    given), "source"}; ``ValueError``
    names the file and the bad field."""
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"--config {path}: no such file")
    try:
        text = path.read_text()
        data = json.loads(text) if path.suffix.lower() == ".json" else tomllib.loads(text)
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise ValueError(f"--config {path}: cannot parse ({exc})") from None
    if not isinstance(data, dict):
        raise ValueError(f"--config {path}: the top level must be a table")
    try:
        if "config" in data and "algorithm" in data and "budget" in data:
            return _from_run_record(data, path)
        return _from_study(data, path)
    except ValueError as exc:
        text = str(exc)
        raise ValueError(text if text.startswith("--config") else f"--config {path}: {text}") \
            from None


def _from_run_record(record, path):
    from optiride.problems import problem_from_config

    problem = problem_from_config(record["config"])
    algo, budget = record["algorithm"], record["budget"]
    return {"problem": problem, "algorithm": algo["name"], "pop_size": algo["pop_size"],
            "seed": algo["seed"], "n_gen": budget.get("n_gen"), "time_s": budget.get("time_s"),
            "checkpoint_every": record.get("checkpoint_every", 5),
            "checkpoint_s": record.get("checkpoint_s", 0.0),
            "source": str(path)}


def _from_study(data, path):
    from optiride.problems import make_problem

    unknown = sorted(set(data) - set(TOP))
    if unknown:
        raise ValueError(f"unknown field(s) {unknown}; expected {', '.join(TOP)}")
    extra = {}
    if "profile" in data:
        name = data.get("problem", "profile")
        if name != "profile":
            raise ValueError(f"problem = {name!r} has its own conditions; with [[profile]] "
                             f"leave 'problem' out or set it to \"profile\"")
        data = dict(data, problem="profile")
        extra["profile"] = data["profile"]
    values = {}
    for table, fields in TABLES.items():
        t = data.get(table, {})
        if not isinstance(t, dict):
            raise ValueError(f"'{table}' must be a table")
        bad = sorted(set(t) - set(fields))
        if bad:
            raise ValueError(f"{table}: unknown field(s) {bad}; expected {', '.join(fields)}")
        for key, (name, kind) in fields.items():
            if key in t:
                values[name] = _typed(t[key], kind, f"{table}.{key}")
    bounds = data.get("bounds", {})
    if not isinstance(bounds, dict):
        raise ValueError("'bounds' must be a table of NAME = [LO, HI]")
    vessel = data.get("vessel")
    if vessel is not None:
        vessel = Path(_typed(vessel, str, "vessel"))
        vessel = vessel if vessel.is_absolute() else path.parent / vessel
    if values.get("n_gen") is None and values.get("time_s") is None:
        raise ValueError("budget: give n_gen and/or time_s")
    if values.get("checkpoint_every", 1) < 1:
        raise ValueError(f"budget.checkpoint_every must be >= 1, got {values['checkpoint_every']}")
    if values.get("checkpoint_s", 0.0) < 0:
        raise ValueError(f"budget.checkpoint_s must be >= 0 s, got {values['checkpoint_s']}")
    objectives = {k: values.pop(k) for k in ("sickness", "cavitation", "cavitation_combine",
                                             "aggregation", "max_amp_limit_frac",
                                             "max_rate_limit_frac") if k in values}
    sea = {k: values.pop(k) for k in ("n_seeds", "wave_seed", "duration_s", "transient_s",
                                      "dt_s", "sea_period") if k in values}
    from optiride.sea_settings import SETTINGS

    sea.setdefault("n_seeds", SETTINGS["default"].n_seeds)    # as the command line's
    from .units import internal_name

    converted = {}
    for k, v in bounds.items():               # a deg name: the rad gain, converted
        name, factor = internal_name(k)
        if name in converted:
            raise ValueError(f"bounds: '{k}' and another name are the same gain: give it once")
        converted[name] = (tuple(x * factor if isinstance(x, (int, float))
                                 and not isinstance(x, bool) else x for x in v)
                           if isinstance(v, list) else v)
    problem = make_problem(_typed(data.get("problem", "paper"), str, "problem"), **sea,
                           **extra, objectives=objectives, bounds=converted,
                           vessel_file=None if vessel is None else str(vessel))
    plan = dict(DEFAULTS, n_gen=None, time_s=None)
    plan.update(values)
    plan.update(problem=problem, source=str(path))
    return plan
