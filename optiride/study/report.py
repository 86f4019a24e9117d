"""A study report in the browser: one self-contained HTML page per set of run folders.

    optiride report RUN_DIR [RUN_DIR ...] [-o report.html] [--histories N|all]

The page works offline (opened from ``file://``, no server, no network): plotly.js and
the data are written into it. It shows

* the front: a 3-D scatter of the first three objectives and every pairwise projection,
  the two baselines (uncontrolled ship: the bare hull, ``vessel.without_actuators()``;
  fixed actuators: ``optiride.baseline``, feedback 0, actuators at mid-travel) marked,
  several runs overlaid with a legend, and a toggle to the validation-sea scores when front.csv has them (columns named
  ``val_<name>`` or ``<name>_val``, where <name> is an objective column with or
  without its ``obj_`` prefix);
* parallel coordinates over the gains and the objectives: brushing an axis filters the
  table of the selected controllers (gains in natural units with angles and rates in
  degrees, objectives, the tightest constraint, validation scores);
* for a clicked solution, its time histories beside the baselines (the analogue of
  Fig. 22 of seed 000, stacked panels) and its WVA spectrum, and a button that
  downloads its gains as the ``optiride export`` TOML record;
* the hypervolume history, each run's configuration and provenance (``run.json``) and
  the approximations the model used.

Time histories are simulated here, with the run's own problem
(``optiride.problems.problem_from_config``), for the baselines and for the ``N`` front
solutions nearest the knee (``histories``; "all" for every one) and the best one in
each objective (so that the page can show the extremes of the trade-off), on the run's first
sea condition, decimated to ``history_rate_hz`` over the first ``history_window_s`` of
the scored record (decimation by plain subsampling: the WVA carries almost no energy
above 1 Hz, see the spectra). Spectra are computed at the simulator's full rate over the
whole scored record, averaged over the wave realisations of the first condition group.

Size: plotly.js is 4.8 MB as shipped; the page stores it gzip-compressed (about 1.5 MB,
base64) and the browser unpacks it with ``DecompressionStream`` (Chrome/Edge 80+,
Firefox 113+, Safari 16.4+). The reference run's page (100 solutions, histories of 13:
the 10 nearest the knee and the best in each objective) is 3.2 MB.
"""

from __future__ import annotations

import base64
import gzip
import html
import json
import math
import re
from importlib import resources
from pathlib import Path

import numpy as np

from .export import filter_column, fixed_reference, helping, knee_index, run_controller, to_toml
from .interface import problem_class
from .plc import run_layout
from .results import HISTORY_FILE, read_csv, read_front, read_run_json

#: Default number of front solutions (nearest the knee) whose histories are stored.
DEFAULT_HISTORIES = 10
#: Default rate [Hz] and length [s] of the stored time histories (display only).
DEFAULT_HISTORY_RATE_HZ = 10.0
DEFAULT_HISTORY_WINDOW_S = 120.0
#: Welch segment length [s] of the WVA spectra: 0.06 rad/s resolution.
SPECTRUM_SEGMENT_S = 102.4
#: Highest frequency [rad/s] written for the spectra (the WVA peak is near 1.5 rad/s).
SPECTRUM_MAX_RAD_S = 6.0
#: Signals of the history panels, in order, when the simulator records them: the WVA,
#: heave, pitch, then every actuator angle (``*_angle_rad``).
HISTORY_SIGNALS_FIRST = ("wva_ms2", "heave_m", "pitch_rad")
BASELINES = ("uncontrolled", "fixed actuators")
#: The signal whose spectrum the page draws, unless the problem names its own
#: (``spectrum_signal``, see ``optiride.study.interface``).
WVA_SPECTRUM = {"name": "wva_ms2", "label": "WVA", "unit": "(m/s^2)^2 s/rad",
                "key": "psd_ms2sq_s_per_rad"}
#: Files of a run folder the report never overwrites.

_SIG = 4  # significant digits of numbers written for display only


# -- names and units ---------------------------------------------------------------------
def display_column(name):
    """(display name, factor): angles and angular rates in degrees, other units as they
    are. A name's ``rad`` unit token (``fl_mean_rad``, ``tf_kp_rad_per_ms2``,
    ``tf_rate_rms_rad_s``) becomes ``deg`` with the factor 180/pi; a frequency
    (``*_freq_rad_s``) stays in rad/s."""
    from .units import display_name      # the one unit rule (optiride.study.units)

    return display_name(name)


def validation_columns(columns, objective_columns):
    """{objective column: validation column} for the objectives that have one, and the
    list of every validation column (``val_*`` or ``*_val``; not the standard errors
    ``val_se_*``) in ``columns``."""
    vals = [c for c in columns if (c.startswith("val_") and not c.startswith("val_se_"))
            or c.endswith("_val")]
    stem = {}
    for c in vals:
        s = c[4:] if c.startswith("val_") else c[:-4]
        stem[s[4:] if s.startswith("obj_") else s] = c
    mapping = {o: stem[o[4:]] for o in objective_columns if o[4:] in stem}
    return mapping, vals


def tightest_constraint(columns, row):
    """(name, g) of the constraint with the least slack (g <= 0 is satisfied) of one
    front.csv row; ("", nan) if the table has no ``g_`` column."""
    gcols = [c for c in columns if c.startswith("g_")]
    if not gcols:
        return "", math.nan
    g = [row[columns.index(c)] for c in gcols]
    k = int(np.argmax(g))
    return gcols[k][2:], float(g[k])


def _round(values, sig=_SIG):
    """Floats to ``sig`` significant digits (display data only), as a list."""
    out = []
    for v in np.asarray(values, dtype=float).ravel():
        out.append(float(f"{v:.{sig}g}") if math.isfinite(v) else None)
    return out


# -- one run ---------------------------------------------------------------------------------
def nearest_knee(F, feasible, n):
    """Indices of the ``n`` rows of F (n_solutions, n_obj) nearest the knee of the
    feasible front (all rows if none is feasible), on objectives normalised over those
    rows; the knee first. ``n`` None: every row."""
    rows = np.flatnonzero(feasible) if np.any(feasible) else np.arange(len(F))
    if n is None:
        n = len(F)
    if len(rows) == 0 or n <= 0:
        return []
    Fr = F[rows]
    lo, hi = Fr.min(axis=0), Fr.max(axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    N = (F - lo) / span
    knee = int(rows[knee_index(Fr)])
    dist = np.linalg.norm(N - N[knee], axis=1)
    order = [knee] + [int(i) for i in np.argsort(dist, kind="stable") if i != knee]
    return order[:min(n, len(F))]


def wva_spectrum(t_s, wva_ms2_list):
    """One-sided PSD of the WVA [(m/s^2)^2 s/rad] against frequency [rad/s], Welch's
    method (Hann, 50 % overlap, ``SPECTRUM_SEGMENT_S`` segments), averaged over the
    records in ``wva_ms2_list`` (each sampled at the step of ``t_s`` [s]). Its integral
    over frequency is the WVA variance."""
    from scipy.signal import welch

    dt = float(t_s[1] - t_s[0])
    nper = min(int(round(SPECTRUM_SEGMENT_S / dt)), min(len(w) for w in wva_ms2_list))
    psd = []
    for w in wva_ms2_list:
        f_hz, p = welch(np.asarray(w, float), fs=1.0 / dt, nperseg=nper, detrend="constant")
        psd.append(p / (2.0 * math.pi))          # per Hz -> per rad/s
    return 2.0 * math.pi * f_hz, np.mean(psd, axis=0)


def _history_signals(h, problem=None):
    own = None if problem is None else problem.report_signals
    if own is not None:
        return [s for s in own if s in h]
    names = [s for s in HISTORY_SIGNALS_FIRST if s in h]
    return names + sorted(s for s in h if s.endswith("_angle_rad"))


def spectrum_signal(problem):
    """{"name", "label", "unit", "key"} of the signal whose spectrum the page draws."""
    return dict((None if problem is None else problem.spectrum_signal) or WVA_SPECTRUM)


def simulate_histories(problem, gains, rate_hz, window_s, vessel=None, chunk=4):
    """Time histories and spectra (the WVA's, or the problem's ``spectrum_signal``) of
    ``gains`` (n, n_gains) [natural units].

    Returns a list (one per row) of {"t_s": [...], "signals": {display name: [...]},
    "spectrum": {"w_rad_s": [...], "psd_ms2sq_s_per_rad": [...]}} (the PSD's key is the
    spectrum signal's ``key``): the first condition
    of the problem for the histories (the scored record from t = 0, subsampled to
    ``rate_hz`` [Hz] over ``window_s`` [s]); the spectra over every realisation of the
    first condition group."""
    group = np.flatnonzero(np.asarray(problem.group_index) == problem.group_index[0])
    gains = np.atleast_2d(np.asarray(gains, dtype=float))
    spec = spectrum_signal(problem)
    out = []
    for start in range(0, len(gains), chunk):
        sub = gains[start:start + chunk]
        res = problem.simulate(sub, histories=list(range(len(sub))), vessel=vessel)
        for i in range(len(sub)):
            recs = res.histories[i]
            h = recs[int(group[0])]
            t = np.asarray(h["t_s"])
            scored = t >= 0.0
            step = max(1, int(round(1.0 / (rate_hz * (t[1] - t[0])))))
            keep = np.flatnonzero(scored & (t <= window_s))[::step]
            signals = {}
            for s in _history_signals(h, problem):
                name, factor = display_column(s)
                signals[name] = _round(np.asarray(h[s])[keep] * factor)
            w, S = wva_spectrum(t[scored], [np.asarray(recs[c][spec["name"]])[np.asarray(recs[c]["t_s"]) >= 0]
                                            for c in group])
            band = w <= SPECTRUM_MAX_RAD_S
            out.append({"t_s": _round(t[keep], 6), "signals": signals,
                        "spectrum": {"w_rad_s": _round(w[band]),
                                     spec["key"]: _round(S[band])}})
        del res
    return out


def solution_record(folder, record, columns, row, gain_names, layout=None):
    """The ``optiride export`` record (``optiride.study.export.export``'s keys) of one
    front.csv row, for the page's download button (``layout``: the run's closed loop,
    ``optiride.study.plc.run_layout``, rebuilt when not given and the problem's loop is a
    layout)."""
    from .validation import is_validation_column

    values = dict(zip(columns, (float(v) for v in row)))
    gains = {n: values[n] for n in gain_names}
    obj_cols = [c for c in columns if c.startswith("obj_") and not c.endswith("_val")]
    first_metric = columns.index("feasible") + 1 if "feasible" in columns else len(columns)
    config = record["config"]
    rate = 1.0 / config["dt_s"]
    out = {
        "run": str(folder), "problem": record["problem"], "pick": "report",
        "weights": None, "max_effort": None, "front_solution": int(values["solution"]),
        "gains": gains, "objectives": {c: values[c] for c in obj_cols},
        "metrics": {c: values[c] for c in columns[first_metric:]
                    if not is_validation_column(c)},
        "objective_settings": config["objectives"], "conditions": record["conditions"],
        "controller": run_controller(folder, record, gains, rate, layout=layout),
        "git_revision": record.get("git_revision"), "versions": record.get("versions"),
    }
    # as ``optiride export`` has them: the validation's columns apart (an error to 3
    # significant digits)
    val = {c: (_round([values[c]], 3)[0] if c.startswith(("se_", "val_se_")) else values[c])
           for c in columns if is_validation_column(c)}
    if val:
        out["validation"] = val
    return out


def _provenance(folder, record):
    keep = ("run_id", "status", "problem", "algorithm", "budget", "checkpoint_every", "n_gen",
            "n_eval", "hypervolume", "elapsed_s", "created", "updated", "finished",
            "sessions", "versions", "git_revision", "conditions")
    out = {k: record[k] for k in keep if k in record}
    out["folder"] = str(folder)
    return out


def _model_notes(record):
    """The approximations the run's simulator recorded, and the calibration and the
    vessel's stated sources (what the model assumed)."""
    vessel = record.get("vessel") or {}
    return {"approximations": list(record.get("approximations") or []),
            "calibration": vessel.get("calibration"),
            "vessel": vessel.get("name"), "sources": vessel.get("sources") or {}}


def _simulated(problem, gains, rate_hz, window_s):
    """(baselines, histories) of one run: the two baselines' objectives, and time
    histories of the baselines and of each row of ``gains`` (n, n_gains)."""
    from optiride.baseline import problem_fixed_gains

    zero = np.zeros((1, len(problem.gain_names)))
    fixed = problem_fixed_gains(problem)[None, :]
    bare = problem.vessel.without_actuators()
    baselines = []
    for label, vessel, g in zip(BASELINES, (bare, None), (zero, fixed)):
        res = problem.simulate(g, vessel=vessel)
        Fb, _, _ = problem.score(res, vessel)
        baselines.append({"label": label, "objectives": _round(Fb[0], 6)})
    baselines[1]["description"] = problem.fixed_description()
    base_hist = (simulate_histories(problem, zero, rate_hz, window_s, vessel=bare)
                 + simulate_histories(problem, fixed, rate_hz, window_s))
    for s in [s for s in base_hist[0]["signals"] if s.endswith("_angle_deg")]:
        del base_hist[0]["signals"][s]             # the bare hull has no actuators
    sol_hist = simulate_histories(problem, gains, rate_hz, window_s) if len(gains) else []
    return baselines, base_hist, sol_hist


def _histories_picked(F, feasible, histories, candidates=None):
    """Rows whose histories are stored: ``histories`` nearest the knee of the
    ``candidates`` (default: the feasible rows; None: all) and the best feasible row in
    each objective."""
    picked = nearest_knee(F, feasible if candidates is None else candidates, histories)
    if histories is not None and picked:
        rows = np.flatnonzero(feasible) if np.any(feasible) else np.arange(len(F))
        for j in range(F.shape[1]):
            best = int(rows[np.lexsort(np.roll(F[rows], -j, axis=1).T[::-1])[0]])
            if best not in picked:
                picked.append(best)
    return picked


def run_data(run_dir, histories=DEFAULT_HISTORIES, history_rate_hz=DEFAULT_HISTORY_RATE_HZ,
             history_window_s=DEFAULT_HISTORY_WINDOW_S, n_jobs=1, name=None):
    """Everything the page shows of one run folder, JSON-ready (see the module doc).
    histories: number of solutions nearest the knee to simulate, or None for all.

    If the run's problem cannot be rebuilt from run.json (the vessel model or the code
    changed since the run), the page is written without baselines and histories and
    says why (``"simulation_note"``); the gains are then the ``config["bounds"]`` names.
    """
    from optiride.problems import problem_from_config

    folder = Path(run_dir)
    record = read_run_json(folder)
    columns, A = read_front(folder)
    try:
        problem, note = problem_from_config(record["config"], n_jobs=n_jobs), ""
        gain_names = list(problem.gain_names)
    except ValueError as exc:
        problem, note = None, f"{folder}: {exc}"
        gain_names = list(record["config"].get("bounds") or {})
    missing = [g for g in gain_names + ["solution"] if g not in columns]
    if missing or not gain_names:
        raise ValueError(f"{folder}/front.csv: no column {', '.join(missing) or 'of gains'}")
    obj_cols = [c for c in columns if c.startswith("obj_") and not c.endswith("_val")]
    if not obj_cols:
        raise ValueError(f"{folder}/front.csv: no objective column (obj_*)")
    F = A[:, [columns.index(c) for c in obj_cols]]
    feasible = (A[:, columns.index("feasible")] > 0 if "feasible" in columns
                else np.ones(len(A), bool))
    val_map, val_cols = validation_columns(columns, obj_cols)

    table = {"solution": [int(v) for v in A[:, columns.index("solution")]],
             "feasible": [bool(v) for v in feasible]}
    gain_display = []
    for g in gain_names:
        disp, factor = display_column(g)
        gain_display.append(disp)
        table[disp] = [float(v) for v in A[:, columns.index(g)] * factor]
    # standard errors written by the validation (se_<col>, val_se_<col>): error bars
    se_of = {c: "se_" + c for c in obj_cols if "se_" + c in columns}
    se_of.update({c: "val_se_" + c[4:] for c in val_map.values()
                  if "val_se_" + c[4:] in columns})
    for c in obj_cols + val_cols:
        table[c] = [float(v) for v in A[:, columns.index(c)]]
    for c in se_of.values():                  # an error's own digits: 3 are plenty
        table[c] = _round(A[:, columns.index(c)], 3)
    tight = [tightest_constraint(columns, r) for r in A]
    table["tightest_constraint"] = [n for n, _ in tight]
    table["tightest_g"] = [g for _, g in tight]
    knee_note = None                  # the knee among the solutions beating the fixed ship
    candidates = feasible
    sick = filter_column(record)
    if problem is not None and feasible.any() and sick is not None and sick in columns:
        candidates, knee_note = helping(columns, A, feasible, record,
                                        fixed_reference(record, problem))
    knee_rows = nearest_knee(F, candidates, 1) if knee_note is None else []

    baselines, hist, history_condition, spectrum_condition = [], {}, "", ""
    if problem is not None:
        picked = _histories_picked(F, feasible, histories,
                                   candidates if knee_note is None else None)
        gains = A[picked][:, [columns.index(g) for g in gain_names]]
        baselines, base_hist, sol_hist = _simulated(problem, gains, history_rate_hz,
                                                    history_window_s)
        hist = dict(zip(BASELINES, base_hist))
        hist.update({str(table["solution"][i]): h for i, h in zip(picked, sol_hist)})
        c0 = problem.conditions[0]
        n_real = int(np.sum(np.asarray(problem.group_index) == problem.group_index[0]))
        history_condition = (f"{c0.speed_kn:g} kn, SSN{c0.ssn}, heading {c0.heading_deg:g} "
                             f"deg, wave seed {c0.seed}")
        spectrum_condition = f"{c0.speed_kn:g} kn, SSN{c0.ssn}: mean of {n_real} wave realisation(s)"

    gens, hv = [], []
    if (folder / HISTORY_FILE).is_file():
        hcols, hrows = read_csv(folder / HISTORY_FILE)
        if "generation" in hcols and "hypervolume" in hcols:
            gens = [int(r[hcols.index("generation")]) for r in hrows]
            hv = [float(r[hcols.index("hypervolume")]) for r in hrows]
    idle, idle_picks = _idle_notes(problem, columns, A, table, F, feasible, knee_rows)
    layout = run_layout(folder) if problem_class(record["problem"]).loop_is_layout else None
    spec = spectrum_signal(problem)
    labels, margins = _labels_and_margins(folder, table, gain_names, knee_rows, A, columns,
                                          layout)
    return {
        "labels": labels, "margins": margins,
        "name": name or folder.name, "problem": record["problem"],
        "objectives": obj_cols, "gains": gain_display, "validation": val_cols,
        "validation_of": val_map, "standard_error_of": se_of, "table": table,
        "baselines": baselines,
        "knee": table["solution"][knee_rows[0]] if knee_rows else None,
        "knee_note": knee_note, "idle": idle, "idle_picks": idle_picks,
        "histories": hist, "simulation_note": note,
        "history_condition": history_condition, "spectrum_condition": spectrum_condition,
        "spectrum": {k: spec[k] for k in ("label", "unit", "key")},
        "toml": {str(table["solution"][i]): to_toml(solution_record(folder, record, columns,
                                                                    A[i], gain_names, layout))
                 for i in range(len(A))},
        "hypervolume": {"generation": gens, "hypervolume": _round(hv, 6)},
        "config": record["config"], "provenance": _provenance(folder, record),
        "model": _model_notes(record),
    }


def _idle_notes(problem, columns, A, table, F, feasible, knee_rows):
    """({solution id: [note]} of every row with an idle actuator, [{"pick", "solution",
    "notes"}] of the knee and the best feasible row in each objective that have one)
    (``optiride.study.idle``; the actuators and their strokes from the run's vessel, none
    when the problem could not be rebuilt)."""
    from .idle import actuator_strokes, idle_actuators

    strokes = actuator_strokes(getattr(problem, "vessel", None)) if problem is not None else []
    idle = {}
    for k, row in enumerate(A):
        found = idle_actuators(dict(zip(columns, (float(v) for v in row))), strokes)
        if found:
            idle[str(table["solution"][k])] = [a.text() for a in found]
    picks = [("knee", knee_rows[0])] if knee_rows else []
    rows = np.flatnonzero(feasible) if np.any(feasible) else np.arange(len(F))
    obj_cols = [c for c in columns if c.startswith("obj_") and not c.endswith("_val")]
    for j, c in enumerate(obj_cols):
        picks.append((f"best {c[4:]}",
                      int(rows[np.lexsort(np.roll(F[rows], -j, axis=1).T[::-1])[0]])))
    idle_picks = [{"pick": name, "solution": table["solution"][k],
                   "notes": idle[str(table["solution"][k])]}
                  for name, k in picks if str(table["solution"][k]) in idle]
    return idle, idle_picks


def _labels_and_margins(folder, table, gain_names, knee_rows, A, columns, layout):
    """({column: axis label with its unit}, the knee's loop margins or None): labels from
    ``units.human_label`` (actuator names from the layout); margins from
    ``optiride.study.margins`` (inf as None, JSON has no infinity)."""
    from .units import human_label

    prefixes = {a.prefix: a.name for a in layout.actuators} if layout is not None else None
    labels = {c: human_label(c, prefixes=prefixes) for c in table
              if c not in ("solution", "feasible", "tightest_constraint", "tightest_g")}
    if layout is None or not knee_rows:
        return labels, None
    from .margins import controller_margins, design_speed_ms

    row = A[knee_rows[0]]
    gains = {g: float(row[columns.index(g)]) for g in gain_names}
    try:
        m = controller_margins(layout, design_speed_ms(read_run_json(folder)), gains)
    except (ValueError, ArithmeticError) as exc:
        return labels, {"note": f"margins not computed: {exc}"}
    names = {a.prefix: a.name for a in layout.actuators}
    return labels, {"loops": {names[k]: {q: (x if not isinstance(x, float) or math.isfinite(x)
                                             else None) for q, x in v.items()}
                              for k, v in m.items()},
                    "note": "each actuator's loop broken at its command, the others closed; "
                            "linear, continuous, at the design speed "
                            f"{design_speed_ms(read_run_json(folder)):.4g} m/s; none: no "
                            "crossover (unbounded margin)"}


# -- the page --------------------------------------------------------------------------------
def _plotly_js():
    try:
        from plotly.offline import get_plotlyjs
    except ImportError:
        raise ValueError("the report needs plotly: pip install 'optiride[report]'") from None
    return get_plotlyjs()


def _asset(name):
    return resources.files("optiride.study").joinpath(name).read_text(encoding="utf-8")


#: Characters written as JSON escapes inside the page's <script> element: "<", ">"
#: and "&" (so that no "</script>", "<!--" or "<script" of a run's text can change how
#: the HTML parser reads the element) and the JavaScript line separators.
_SCRIPT_ESCAPES = {"<": "\\u003c", ">": "\\u003e", "&": "\\u0026", "\u2028": "\\u2028",
                   "\u2029": "\\u2029"}


def _json_for_script(obj):
    """JSON safe inside a <script> element: every ``<``, ``>``, ``&`` (and U+2028/9)
    written as a ``\\uXXXX`` escape; they occur only inside JSON strings, so the text
    parses to the same data."""
    text = json.dumps(obj, allow_nan=False, separators=(",", ":"))
    return re.sub("[<>&\u2028\u2029]", lambda m: _SCRIPT_ESCAPES[m.group(0)], text)


def render_html(runs, meta):
    """The page (str) for the list of ``run_data`` dicts and ``meta`` (report provenance)."""
    js = _plotly_js().encode("utf-8")
    packed = base64.b64encode(gzip.compress(js, compresslevel=9, mtime=0)).decode("ascii")
    names = ", ".join(r["name"] for r in runs)
    parts = {"TITLE": html.escape(f"optiride report: {names}"), "CSS": _asset("report.css"),
             "PLOTLY_GZ_B64": packed, "DATA": _json_for_script({"runs": runs, "meta": meta}),
             "APP": _asset("report.js")}
    return re.sub(r"@@([A-Z_0-9]+)@@", lambda m: parts[m.group(1)], _asset("report.html"))


def check_compatible(runs):
    """Several runs are overlaid only if they share objectives and gains."""
    first = runs[0]
    for r in runs[1:]:
        for key in ("objectives", "gains"):
            if r[key] != first[key]:
                raise ValueError(f"runs {first['name']} and {r['name']} have different {key} "
                                 f"({', '.join(first[key])} vs {', '.join(r[key])}): report "
                                 f"them separately")


def _unique_names(dirs):
    names = []
    for d in dirs:
        p = Path(d).resolve()
        n = p.name
        if n in names:
            n = f"{p.parent.name}/{p.name}"
        k = 2
        base = n
        while n in names:
            n, k = f"{base} ({k})", k + 1
        names.append(n)
    return names


def write_report(run_dirs, output=None, histories=DEFAULT_HISTORIES,
                 history_rate_hz=DEFAULT_HISTORY_RATE_HZ,
                 history_window_s=DEFAULT_HISTORY_WINDOW_S, n_jobs=1):
    """Write the report of ``run_dirs`` to ``output`` (default: report.html in the run
    folder when there is one run, else in the current folder); returns its path."""
    run_dirs = [Path(d) for d in run_dirs]
    if not run_dirs:
        raise ValueError("give at least one run folder")
    if histories is not None and (isinstance(histories, bool) or not isinstance(histories, int)
                                  or histories < 0):
        raise ValueError(f"histories must be an integer >= 0 or None (all), got {histories!r}")
    for name, v in (("history_rate_hz", history_rate_hz), ("history_window_s", history_window_s)):
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise ValueError(f"{name} must be a positive number, got {v!r}")
    out = Path(output) if output else (run_dirs[0] / "report.html" if len(run_dirs) == 1
                                       else Path("report.html"))
    from .outpath import check_file, write_text

    check_file(out, "-o")                          # a device, FIFO, folder: refused now
    _plotly_js()                                   # plotly missing: say so before simulating
    for d in run_dirs:
        read_run_json(d)
        read_front(d)
    runs = [run_data(d, histories, history_rate_hz, history_window_s, n_jobs, name)
            for d, name in zip(run_dirs, _unique_names(run_dirs))]
    check_compatible(runs)
    from .results import git_revision, now_iso, versions

    meta = {"written": now_iso(), "optiride": versions().get("optiride"),
            "git_revision": git_revision(), "history_rate_hz": float(history_rate_hz),
            "history_window_s": float(history_window_s),
            "histories": "all" if histories is None else int(histories)}
    write_text(out, render_html(runs, meta), "-o")
    return out
