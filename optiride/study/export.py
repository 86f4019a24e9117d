"""Pick one solution of a front and export it as a controller ready to implement.

Picks are made among the feasible solutions of front.csv that **beat the fixed-actuator
ship** (``optiride.baseline``: feedback 0, actuators at mid-travel) in sickness -- the
problem's sickness objective (``obj_msi_pct`` or ``obj_msdv_ms15``), or the ``msi_pct``
/ ``msdv_ms15`` metric when sickness is not an objective -- on the run's seas and, when
front.csv has validation columns (``optiride.study.validation``), also on the
validation seas while feasible there; optionally only those with control effort <=
``max_effort``. When none does, no pick is made (``NoneBeatsFixed`` says so, with the
numbers). On objectives normalised to [0, 1] over the candidates:

* ``knee``: the point farthest below the plane through the three extreme points (the
  solutions best in one objective each) -- where a small gain in one objective costs
  most in the others (Das 1999; Branke et al. 2004). If the extremes do not span a
  plane, the point closest to the ideal point.
* ``min-msi``: the best sea-sickness objective (ties broken by the other objectives).
* ``asf``: the minimum of the achievement scalarising function max_i w_i f_i with
  weights ``w`` (default equal) meaning importance, pymoo's convention (its ASF applied
  with 1 / w): a *large* weight asks for a small value of that objective. Weights go
  with ``asf`` only.

The controller (``optiride.controllers``): per actuator

    u = u0 + sign * C(s) e,   C(s) = Kp + Ki/s + Kd s / (Tf s + 1),   e = WVA [m/s^2]

with sign the foil's ``feedback_sign``, u0 = 0 (T-foil) or the flap mean [rad], Tf the
simulator's derivative-filter time constant (``PIDStructure.derivative_filter_s``),
followed by the actuator's rate and amplitude limits, with anti-windup by
back-calculation (tracking time Tt). C(s) is given as ``control.tf`` coefficients, and
C(z) as the transfer function of the simulator's own difference equations at the given
rate (backward Euler derivative filter, forward Euler integrator:
``optiride.controllers.discrete_pid_transfer_function``), the very loop the PLC files
implement (``optiride.study.plc_program``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from optiride.controllers import discrete_tf, pid_tf  # noqa: F401 (re-exported)

from .results import read_checked_run, read_front

PICKS = ("knee", "min-msi", "asf")
FORMATS = ("json", "csv", "toml")


def normalise(F):
    """F (n, m) -> (F - min) / (max - min) per column (a constant column -> 0)."""
    F = np.asarray(F, dtype=float)
    lo, hi = F.min(axis=0), F.max(axis=0)
    span = np.where(hi > lo, hi - lo, 1.0)
    return (F - lo) / span


def knee_index(F):
    """Index of the knee of a front F (n, m): farthest below the extremes' hyperplane."""
    N = normalise(F)
    if len(N) <= 2:
        return int(np.argmin(np.linalg.norm(N, axis=1)))
    ext = np.array([N[np.lexsort(np.roll(N, -j, axis=1).T[::-1])[0]] for j in range(N.shape[1])])
    try:
        normal = np.linalg.solve(ext, np.ones(N.shape[1]))  # plane: normal . x = 1
    except np.linalg.LinAlgError:
        normal = None
    if normal is None or not np.all(np.isfinite(normal)) or np.linalg.norm(normal) == 0:
        return int(np.argmin(np.linalg.norm(N, axis=1)))
    dist = (1.0 - N @ normal) / np.linalg.norm(normal)
    return int(np.argmax(dist))


def asf_index(F, weights):
    """Index minimising max_i w_i N_i on the normalised front (weights > 0: importance)."""
    w = np.asarray(weights, dtype=float)
    return int(np.argmin(np.max(normalise(F) * w, axis=1)))


def pick(F, method="knee", weights=None):
    """Index of the picked row of F (n, 3) (see the module docstring)."""
    if method == "knee":
        return knee_index(F)
    if method == "min-msi":
        return int(np.lexsort(np.asarray(F).T[::-1])[0])
    if method == "asf":
        return asf_index(F, np.ones(F.shape[1]) if weights is None else weights)
    raise ValueError(f"unknown pick {method!r}: choose one of {', '.join(PICKS)}")


class NoneBeatsFixed(ValueError):
    """No candidate solution of a front beats the fixed-actuator ship in sickness."""


def sickness_column(config):
    """The front.csv column that scores sickness for the run ``config``: its sickness
    objective column, else the sickness metric (``msi_pct`` or ``msdv_ms15``)."""
    from optiride.objectives import ObjectiveSettings

    settings = ObjectiveSettings(**config["objectives"])
    if "sickness" in settings.objectives:
        return settings.objective_columns()[settings.objectives.index("sickness")]
    return "msi_pct" if settings.sickness == "msi" else "msdv_ms15"


def fixed_reference(record, problem=None):
    """The fixed-actuator ship's scores of a run (``optiride.study.validation``'s
    ``fixed_actuators`` record): run.json's when it has them, else simulated on the
    run's problem (``problem``, or rebuilt from the record's config)."""
    fixed = record.get("fixed_actuators")
    if isinstance(fixed, dict) and "objectives" in fixed and "metrics" in fixed:
        return fixed
    from optiride.problems import problem_from_config

    from .validation import fixed_ship_record

    return fixed_ship_record(problem if problem is not None
                             else problem_from_config(record["config"]))


def _fixed_value(fixed, column):
    for part in ("objectives", "metrics"):
        if column in fixed.get(part, {}):
            return float(fixed[part][column])
    raise ValueError(f"the fixed-actuator ship's record has no {column!r}")


def helping(cols, A, keep, record, fixed):
    """(mask over the rows of A (front.csv as ``read_front``) of the candidates ``keep``
    that beat the fixed-actuator ship ``fixed`` (``fixed_reference``) in sickness, the
    reason text when none does, else None)."""
    from .validation import FEASIBLE, PREFIX

    col = filter_column(record)
    if col not in cols:
        raise ValueError(f"front.csv has no column {col!r}, the run's sickness score")
    ref = _fixed_value(fixed, col)
    beat = keep & (A[:, cols.index(col)] < ref)
    where = f"{ref:.4g} on the run's seas"
    val = PREFIX + col
    if FEASIBLE in cols and val in cols and "validation" in fixed:
        vref = _fixed_value(fixed["validation"], col)
        beat &= (A[:, cols.index(FEASIBLE)] > 0) & (A[:, cols.index(val)] < vref)
        where += f", {vref:.4g} on the validation seas (where the solution must also be feasible)"
    if beat.any():
        return beat, None
    best = (f"; the best of the {int(keep.sum())} candidate(s): {A[keep, cols.index(col)].min():.4g}"
            if keep.any() else "")
    return beat, (f"no candidate solution beats the fixed-actuator ship in {col} ({where}"
                  f"{best}); nothing to pick ({fixed.get('description', 'fixed actuators')})")


def _coeffs(sys):
    return {"num": [float(c) for c in np.atleast_1d(sys.num[0][0])],
            "den": [float(c) for c in np.atleast_1d(sys.den[0][0])]}


def controller_record(layout, gains, sample_rate_hz):
    """The implementable controller of one solution (JSON-ready dict, units in keys),
    read from the run's closed loop ``layout`` by name: per fitted actuator (keyed by
    its name) its sign, offset u0, limits, and per input (a layout output, with its
    unit) the gains and C(s) as continuous and discrete transfer-function
    coefficients; a controller with one input also has these at the actuator's level.
    The discretisation is the simulator's (``plc_program.DISCRETISATION``)."""
    from .plc import actuator_params
    from .plc_program import DISCRETISATION

    params = actuator_params(layout, gains, sample_rate_hz)
    tf_s = layout.pid.derivative_filter_s
    out = {"inputs": {o.name: o.unit for o in layout.outputs
                      if any(o.name in p["inputs"] for p in params.values())},
           "law": "u = u0 + feedback_sign * sum over inputs (Kp e + Ki/s e + Kd s/(Tf s + 1) e), "
                  "then the actuator's rate and amplitude limits; anti-windup by "
                  "back-calculation (integrator driven by (angle - u)/Tt)",
           "sample_rate_hz": float(sample_rate_hz), "sample_time_s": 1.0 / sample_rate_hz,
           "discretisation": DISCRETISATION, "derivative_filter_s": tf_s,
           "anti_windup_tracking_s": layout.pid.tracking_time_s}
    for name, p in params.items():
        inputs = []
        for i, o in enumerate(p["inputs"]):
            units = layout.output(o).gain_units
            kp, ki, kd = p["kp"][i], p["ki"][i], p["kd"][i]
            c = pid_tf(kp, ki, kd, tf_s)
            entry = {"input": o, "unit": layout.output(o).unit}
            entry.update({(f"{t}_{u}" if u else t): v
                          for t, u, v in zip(("kp", "ki", "kd"), units, (kp, ki, kd))})
            entry.update(continuous_tf_s=_coeffs(c),
                         discrete_tf_z=_coeffs(discrete_tf(kp, ki, kd, p["a_d"], p["b_d"], p["ts"])))
            inputs.append(entry)
        act = {"feedback_sign": p["sign"], "u0_rad": p["u0"],
               "angle_min_rad": p["angle_min"], "angle_max_rad": p["angle_max"],
               "rate_max_rad_s": p["rate_max"], "inputs": inputs}
        if len(inputs) == 1:
            act.update({k: v for k, v in inputs[0].items() if k not in ("input", "unit")})
        out[name] = act
    return out


def export(run_dir, pick_method="knee", weights=None, max_effort=None, sample_rate_hz=None):
    """The export record (dict) of one solution of the run in ``run_dir``.

    weights: positive numbers, one per objective (asf); max_effort: keep solutions with effort objective
    <= this [-]; sample_rate_hz [Hz]: default 1 / the simulator's time step.
    """
    folder = Path(run_dir)
    record = read_checked_run(folder)
    if not (folder / "front.csv").is_file():
        raise ValueError(f"{folder}: no front.csv yet (no generation completed)")
    cols, A = read_front(folder)
    config = record["config"]
    if pick_method not in PICKS:
        raise ValueError(f"unknown pick {pick_method!r}: choose one of {', '.join(PICKS)}")
    if weights is not None and pick_method != "asf":
        raise ValueError(f"--weights go with --pick asf; the {pick_method} pick ignores them")
    if weights is not None:
        weights = [float(w) for w in weights]
        if not all(math.isfinite(w) and w > 0 for w in weights):
            raise ValueError(f"weights: give positive numbers, got {weights}")
    if sample_rate_hz is None:
        sample_rate_hz = 1.0 / config["dt_s"]
    if not (isinstance(sample_rate_hz, (int, float)) and math.isfinite(sample_rate_hz)
            and sample_rate_hz > 0):
        raise ValueError(f"sample rate must be a positive number of Hz, got {sample_rate_hz!r}")
    obj_cols = [c for c in cols if c.startswith("obj_") and not c.endswith("_val")]
    from .validation import is_validation_column

    metric_cols = [c for c in cols[cols.index("feasible") + 1:] if not is_validation_column(c)]
    if weights is not None and len(weights) != len(obj_cols):
        raise ValueError(f"--weights: give {len(obj_cols)} numbers, one per objective "
                         f"({', '.join(obj_cols)}), got {len(weights)}")
    keep = A[:, cols.index("feasible")] > 0
    if max_effort is not None:
        if isinstance(max_effort, bool) or not isinstance(max_effort, (int, float)) \
                or not math.isfinite(max_effort):
            raise ValueError(f"max_effort must be a finite number, got {max_effort!r}")
        keep &= A[:, cols.index("obj_effort_frac")] <= max_effort
    if not keep.any():
        raise ValueError(f"{folder}: no feasible solution"
                         + (f" with effort <= {max_effort}" if max_effort is not None else ""))
    sick = filter_column(record)
    if sick is not None:                # only the solutions beating the fixed-actuator ship
        fixed = fixed_reference(record)
        keep, none = helping(cols, A, keep, record, fixed)
        if none is not None:
            raise NoneBeatsFixed(f"{folder}: {none}")
    rows = np.flatnonzero(keep)
    F = A[rows][:, [cols.index(c) for c in obj_cols]]
    i = int(rows[pick(F, pick_method, weights)])
    row = dict(zip(cols, A[i]))
    gain_names = list(config["bounds"])          # the problem's gains, in column order
    gains = {n: row[n] for n in gain_names}
    out = {
        "run": str(folder), "problem": record["problem"], "pick": pick_method,
        "weights": weights, "max_effort": max_effort, "front_solution": int(row["solution"]),
        "gains": gains, "objectives": {c: row[c] for c in obj_cols},
        "metrics": {c: row[c] for c in metric_cols},
        "fixed_actuators": None if sick is None else {
            "description": fixed.get("description"), "column": sick,
            "value": _fixed_value(fixed, sick), "n_candidates_beating_it": int(keep.sum())},
        "objective_settings": config["objectives"],
        "conditions": record["conditions"],
        "controller": run_controller(folder, record, gains, float(sample_rate_hz)),
        "git_revision": record.get("git_revision"), "versions": record.get("versions"),
    }
    if any(is_validation_column(c) for c in cols):
        out["validation"] = {c: row[c] for c in cols if is_validation_column(c)}
    margins = loop_margins_record(folder, record, gains)
    if margins is not None:
        out["loop_margins"] = margins
    return out


def loop_margins_record(folder, record, gains):
    """The exported controller's loop margins (``optiride.study.margins``), JSON-ready
    per actuator name (an unbounded margin, no crossover: None), or None for a problem
    whose loop is not a layout (its own ``controller_export``)."""
    from .interface import problem_class
    from .margins import controller_margins, design_speed_ms
    from .plc import run_layout

    if not problem_class(record["problem"]).loop_is_layout:
        return None
    layout = run_layout(folder)
    m = controller_margins(layout, design_speed_ms(record), gains)
    names = {a.prefix: a.name for a in layout.actuators}
    return {"method": "each actuator's loop broken at its command, the others closed; "
                      "linear, continuous, at the design speed (the first condition's); "
                      "null: no crossover (the margin is unbounded)",
            "design_speed_ms": design_speed_ms(record),
            "loops": {names[k]: {q: (x if not isinstance(x, float) or math.isfinite(x)
                                     else None) for q, x in v.items()}
                      for k, v in m.items()}}


def filter_column(record):
    """The front.csv column on which a run's solutions must beat the fixed-actuator
    ship to be exported, or None: the problem's ``fixed_filter_column`` (see
    ``optiride.study.interface``), else the sickness score."""
    from .interface import problem_class

    name = record.get("problem")
    if name is None:
        return sickness_column(record["config"])
    return problem_class(name).fixed_filter_column(record["config"])


#: What a problem's own ``controller_export`` hook is told of the discretisation.
METHOD = "simulator: backward Euler derivative filter, forward Euler integrator"


def run_controller(folder, record, gains, sample_rate_hz, layout=None):
    """The export record's ``controller`` of ``gains`` {name: value} of the run in
    ``folder`` (``record`` its run.json): the problem's ``controller_export`` (see
    ``optiride.study.interface``), else read from the run's closed loop (``layout``, rebuilt
    when not given)."""
    from .interface import problem_class

    return problem_class(record["problem"]).controller_export(folder, gains, record,
                                                              sample_rate_hz, METHOD, layout)


def _flat(prefix, value, out):
    if isinstance(value, dict):
        for k, v in value.items():
            _flat(f"{prefix}.{k}" if prefix else str(k), v, out)
    elif isinstance(value, list) and value and isinstance(value[0], dict):
        for j, v in enumerate(value):
            _flat(f"{prefix}[{j}]", v, out)
    else:
        out.append((prefix, value))


def _toml_value(v):
    if v is None:
        return '"none"'
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, list):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return json.dumps(str(v))


def to_toml(record, table=""):
    """A small TOML writer for the export record (tables, arrays of tables, scalars)."""
    lines, subs = [], []
    for k, v in record.items():
        if isinstance(v, dict):
            subs.append((k, v))
        elif isinstance(v, list) and v and isinstance(v[0], dict):
            for item in v:
                name = f"{table}.{k}" if table else k
                subs.append((f"[{name}]", item))
        else:
            lines.append(f"{k} = {_toml_value(v)}")
    text = "\n".join(lines) + ("\n" if lines else "")
    for k, v in subs:
        if k.startswith("["):
            text += f"\n[{k}]\n" + to_toml(v, k[1:-1])
        else:
            name = f"{table}.{k}" if table else k
            text += f"\n[{name}]\n" + to_toml(v, name)
    return text


def render(record, fmt="json"):
    """The export record as text in ``fmt`` (json, csv: key,value rows; toml)."""
    if fmt == "json":
        return json.dumps(record, indent=2, allow_nan=False) + "\n"
    if fmt == "csv":
        import csv
        import io

        flat = []
        _flat("", record, flat)
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        w.writerow(["key", "value"])
        for k, v in flat:
            w.writerow([k, json.dumps(v) if isinstance(v, list) else v])
        return buf.getvalue()
    if fmt == "toml":
        return to_toml(record)
    raise ValueError(f"unknown format {fmt!r}: choose one of {', '.join(FORMATS)}")


def export_target(path):
    """The file an export to ``path`` writes, checked: ``ValueError`` unless it is a
    regular file or a new name in an existing folder, and not a run folder's own file.

    A symbolic link is followed: the file it points to is replaced (atomically) and the
    link is kept. A device (``/dev/full``), a FIFO, a socket or a folder is refused:
    an export is a file, replaced whole, never a stream (leave out ``-o`` for stdout).
    """
    from .outpath import check_file

    return check_file(path, "-o", stream_hint="leave out -o to write to stdout")


def write_export(record, fmt, path):
    """Write the rendered record to ``path`` atomically (``export_target``: regular
    files and new names only, links followed, a run's own files refused). Returns the
    path written."""
    from .outpath import write_text

    export_target(path)
    return write_text(path, render(record, fmt), "-o")
