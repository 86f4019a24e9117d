"""Scores on unseen seas: the final front re-simulated on fresh wave realisations.

A run optimises on a few wave realisations (common random numbers), so its front may be
tuned to those seas. At the end of a run (``optiride run``) and on ``optiride inspect``
of a run that lacks them, every front solution is simulated again on ``n_seeds`` new
realisations of ``duration_s`` [s] each (default 8 x 600 s; the run's transient, time
step, spectrum, heading and condition groups), with seeds disjoint from the run's own:
``wave_seed + n_seeds`` of the run onwards. The problem's objectives and constraints are
computed on them exactly as in the run (same aggregation over conditions), and front.csv
gets, appended after its own columns:

* ``val_<objective column>`` (``val_obj_msi_pct``, ...) and ``val_g_<constraint>``
  (``val_g_rate_limit_frac_excess``, ...), in the same units as the in-sample columns;
* ``val_feasible``: 1 if the solution meets every constraint on the new seas, 0 if not
  (such solutions are flagged by ``inspect`` and excluded from the picks);
* ``val_se_<objective column>``: the standard error of the validation score (the spread
  of its realisations in each condition group, ``objectives.standard_error``), and
  ``se_<objective column>``: that of the run's own (in-sample) score, from the same
  spread for the run's realisations per group and record length (its few realisations,
  two by default, would estimate their own spread poorly). Two solutions whose
  objectives differ by less than about twice these errors are not told apart by the
  seas that scored them.

run.json records the settings and what was done under ``validation`` (seeds, durations,
number of solutions, candidate-steps simulated, wall time) and the fixed-actuator ship
(``optiride.baseline``) scored on the run's seas and on the validation seas under
``fixed_actuators``. The settings of a run are under ``validation_settings``
(``n_seeds`` 0: off). The original columns of front.csv are kept byte for byte.
"""

from __future__ import annotations

import inspect
import time
from pathlib import Path

import numpy as np

from .results import FRONT_FILE, RUN_FILE, column_unit, now_iso, read_csv, read_front

#: Default validation seas: realisations and scored record per realisation [s].
DEFAULT_SEEDS = 8
DEFAULT_DURATION_S = 600.0
#: Prefix of the validation columns of front.csv.
PREFIX = "val_"
FEASIBLE = "val_feasible"
#: Prefix of the in-sample standard-error columns (written by the validation too).
SE_PREFIX = "se_"


def is_validation_column(name):
    """True for a front.csv column the validation writes (``val_*``, ``se_*``)."""
    return name.startswith(PREFIX) or name.startswith(SE_PREFIX)


def constraint_names(problem):
    """The problem's constraint names, in the order of its G columns."""
    from optiride.objectives import CONSTRAINT_NAMES

    return tuple(getattr(problem, "constraint_names", CONSTRAINT_NAMES))


def check_settings(n_seeds=DEFAULT_SEEDS, duration_s=DEFAULT_DURATION_S):
    """The validation settings as a JSON-ready dict, checked (``ValueError`` naming the
    bad one): n_seeds an integer >= 0 (0 turns the validation off), duration_s [s] > 0."""
    if isinstance(n_seeds, bool) or not isinstance(n_seeds, int) or n_seeds < 0:
        raise ValueError(f"validation seeds must be an integer >= 0 (0: off), got {n_seeds!r}")
    if isinstance(duration_s, bool) or not isinstance(duration_s, (int, float)) \
            or not np.isfinite(duration_s) or duration_s <= 0:
        raise ValueError(f"validation duration must be a positive number of seconds, got "
                         f"{duration_s!r}")
    return {"n_seeds": int(n_seeds), "duration_s": float(duration_s)}


def settings_of(record):
    """The validation settings of a run record (its ``validation_settings``; the
    defaults for a run made before they existed)."""
    s = record.get("validation_settings")
    if not isinstance(s, dict):
        return check_settings()
    try:
        return check_settings(s.get("n_seeds"), s.get("duration_s"))
    except ValueError as exc:
        raise ValueError(f"{RUN_FILE}: field 'validation_settings': {exc}") from None


def validation_config(config, settings):
    """The problem configuration of the validation seas: the run's ``config`` with
    ``n_seeds``, ``duration_s`` from ``settings`` and the first wave seed just after
    the run's own (``wave_seed + n_seeds``), so the two sets of seas are disjoint."""
    return dict(config, n_seeds=settings["n_seeds"], duration_s=settings["duration_s"],
                wave_seed=int(config["wave_seed"]) + int(config["n_seeds"]))


def has_validation(columns):
    """True if front.csv's ``columns`` hold validation scores."""
    return FEASIBLE in columns


def has_standard_errors(columns):
    """True if front.csv's ``columns`` hold the objectives' standard errors."""
    return any(c.startswith(PREFIX + SE_PREFIX) for c in columns)


def _original_columns(columns):
    return [c for c in columns if not is_validation_column(c)]


def score_front(run_problem_config, gains, settings, n_jobs=1, backend=None):
    """Score ``gains`` (n, n_gains) [natural units] on the validation seas of a run
    whose problem configuration is ``run_problem_config``. Returns (F, G, feasible,
    validation problem, SE) with SE {"validation": (n, n_obj) standard errors of F,
    "run": (n, n_obj) those of the run's own scores} (``objectives.standard_error``: the
    spread of the validation's realisations, for the run's ``n_seeds`` realisations and
    ``duration_s`` record)."""
    from optiride.problems import problem_from_config

    vp = problem_from_config(validation_config(run_problem_config, settings), n_jobs=n_jobs)
    vp.backend = backend
    if len(gains) == 0:
        empty = np.zeros((0, vp.n_obj))
        return (empty, np.zeros((0, vp.n_ieq_constr)), np.zeros(0, bool), vp,
                {"validation": empty, "run": empty})
    # F and G only (the search kernel's metrics, the full kernel's bits), in f64
    searchable = "search" in inspect.signature(vp.simulate).parameters
    result = (vp.simulate(np.asarray(gains, float), search=True, precision="f64")
              if searchable else vp.simulate(np.asarray(gains, float)))
    F, G, _ = vp.score(result)
    return F, G, np.all(G <= 0.0, axis=1), vp, _standard_errors(vp, result,
                                                                 run_problem_config, settings)


def _standard_errors(vp, result, run_config, settings):
    """{"validation", "run"}: (n, n_obj) standard errors (see ``score_front``)."""
    from optiride.objectives import objective_standard_errors

    layout = vp._cached_layout()                                     # noqa: SLF001
    weights = getattr(vp, "group_weights", None)
    args = (result.metrics, layout, vp.settings, vp.group_index, weights)
    val = objective_standard_errors(*args)
    run = objective_standard_errors(
        *args, realisations=int(run_config["n_seeds"]),
        variance_scale=float(settings["duration_s"]) / float(run_config["duration_s"]))
    return {"validation": val, "run": run}


def fixed_ship_record(problem, val_problem=None):
    """The fixed-actuator ship (``optiride.baseline``) scored on ``problem`` (the run's
    seas) and, if given, on ``val_problem`` (the validation seas): a JSON-ready dict
    with its description, gains by name, objectives, constraints and aggregated metrics
    by column name."""
    from optiride.baseline import description, problem_fixed_gains, problem_layout, score_fixed

    def scored(p):
        F, G, M, _ = score_fixed(p)
        return {"objectives": dict(zip(p.settings.objective_columns(), map(float, F))),
                "constraints": {f"g_{c}": float(g) for c, g in zip(constraint_names(p), G)},
                "metrics": dict(zip(p.metric_names, map(float, M)))}

    out = {"description": description(problem_layout(problem)),
           "gains": dict(zip(problem.gain_names, map(float, problem_fixed_gains(problem))))}
    out.update(scored(problem))
    if val_problem is not None:
        out["validation"] = scored(val_problem)
    return out


def estimate(n_solutions, config, settings):
    """Candidate-steps [-] the validation of ``n_solutions`` simulates."""
    steps = int(round((settings["duration_s"] + float(config["transient_s"]))
                      / float(config["dt_s"])))
    return int(n_solutions) * len(config["groups"]) * settings["n_seeds"] * steps


def validate_front(folder, problem, record, settings=None, say=print, n_jobs=None,
                   backend=None):
    """Re-simulate the front of the run in ``folder`` on the validation seas, append
    the validation columns to its front.csv (atomically) and set ``record["validation"]``
    and ``record["fixed_actuators"]`` (the caller writes run.json). ``problem``: the
    run's problem; settings: ``check_settings`` dict (default: the record's); say: where
    the progress lines go. Returns the validation block, or None if ``n_seeds`` is 0."""
    from .checkpoint import atomic_write_text

    if "groups" not in record["config"]:   # not a ferry problem (roll): no validation seas
        return None
    settings = settings_of(record) if settings is None else settings
    if settings["n_seeds"] == 0:
        return None
    folder = Path(folder)
    config = record["config"]
    cols, rows = read_csv(folder / FRONT_FILE)
    keep = [i for i, c in enumerate(cols) if not is_validation_column(c)]
    cols0 = [cols[i] for i in keep]
    rows0 = [[r[i] for i in keep] for r in rows]
    gains = np.array([[float(r[cols0.index(n)]) for n in problem.gain_names] for r in rows0])
    gains = gains.reshape(len(rows0), len(problem.gain_names))
    vconf = validation_config(config, settings)
    first = vconf["wave_seed"]
    seeds = list(range(first, first + settings["n_seeds"]))
    work = estimate(len(rows0) + 1, config, settings)
    from .memory import check_memory, n_steps_of

    try:                              # bounded: refuse what the machine cannot hold
        check_memory(max(len(rows0), 1), len(config["groups"]) * settings["n_seeds"],
                     n_steps_of(settings["duration_s"], config["transient_s"], config["dt_s"]))
    except ValueError as exc:
        say(f"validation skipped: {exc} (give fewer --validation-seeds or a shorter "
            f"--validation-duration)")
        return None
    say(f"validation: {len(rows0)} front solution(s) and the fixed-actuator ship on "
        f"{len(config['groups'])} x {settings['n_seeds']} new sea(s) of "
        f"{settings['duration_s']:g} s (wave seeds {seeds[0]}-{seeds[-1]}, disjoint from "
        f"the run's {config['wave_seed']}-{config['wave_seed'] + config['n_seeds'] - 1}): "
        f"{work:.3g} candidate-steps")
    t0 = time.monotonic()
    n_jobs = problem.n_jobs if n_jobs is None else n_jobs
    F, G, feas, vp, SE = score_front(config, gains, settings, n_jobs=n_jobs, backend=backend)
    fixed = fixed_ship_record(problem, vp)
    obj_cols = list(problem.settings.objective_columns())
    g_cols = [f"g_{c}" for c in constraint_names(problem)]
    new_cols = ([PREFIX + c for c in obj_cols] + [PREFIX + c for c in g_cols] + [FEASIBLE]
                + [PREFIX + SE_PREFIX + c for c in obj_cols] + [SE_PREFIX + c for c in obj_cols])
    out_rows = [r + [repr(float(v)) for v in F[k]] + [repr(float(v)) for v in G[k]]
                + [str(int(feas[k]))] + [repr(float(v)) for v in SE["validation"][k]]
                + [repr(float(v)) for v in SE["run"][k]] for k, r in enumerate(rows0)]
    text = _csv_text(cols0 + new_cols, out_rows)
    elapsed = time.monotonic() - t0
    block = {"n_seeds": settings["n_seeds"], "duration_s": settings["duration_s"],
             "transient_s": float(config["transient_s"]), "dt_s": float(config["dt_s"]),
             "wave_seeds": seeds, "n_conditions": len(vp.conditions),
             "n_solutions": len(rows0), "n_infeasible": int((~feas).sum()),
             "candidate_steps": work, "elapsed_s": round(elapsed, 3),
             "columns": new_cols, "date": now_iso()}
    atomic_write_text(folder / FRONT_FILE, text)
    record["validation"] = block
    record["fixed_actuators"] = fixed
    say(f"validation done in {elapsed:.1f} s: {int((~feas).sum())} of {len(rows0)} "
        f"solution(s) infeasible on the new seas; columns {', '.join(new_cols)} in "
        f"{FRONT_FILE}")
    return block


def _csv_text(columns, rows):
    """CSV text of string cells (the original cells kept as they were read, so the
    in-sample columns keep their bits; ``results.csv_text``'s dialect)."""
    import csv
    import io

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    w.writerows(rows)
    return buf.getvalue()


def comparison(folder):
    """In-sample against validation for the front of ``folder``: a dict with, per
    objective and constraint column, the mean and worst (largest) shift validation -
    in-sample over the feasible solutions, and the solutions infeasible on the new seas;
    None if front.csv has no validation columns."""
    cols, A = read_front(folder)
    if not has_validation(cols):
        return None
    feas = A[:, cols.index("feasible")] > 0
    val_feas = A[:, cols.index(FEASIBLE)] > 0
    shifts = {}
    for c in cols:
        if c.startswith(PREFIX) and c != FEASIBLE and c[len(PREFIX):] in cols \
                and not c.startswith(PREFIX + SE_PREFIX):
            d = A[feas, cols.index(c)] - A[feas, cols.index(c[len(PREFIX):])]
            shifts[c[len(PREFIX):]] = {"mean_shift": float(d.mean()) if len(d) else 0.0,
                                       "worst_shift": float(d.max()) if len(d) else 0.0}
    bad = A[feas & ~val_feas, cols.index("solution")].astype(int).tolist()
    return {"shifts": shifts, "n_feasible": int(feas.sum()), "infeasible_on_validation": bad}


def comparison_text(folder, record=None):
    """The comparison as text lines for ``inspect`` (units from the column names)."""
    c = comparison(folder)
    if c is None:
        return ["validation: front.csv has no validation columns"]
    v = (record or {}).get("validation") or {}
    seas = (f"{v['n_conditions']} sea(s) of {v['duration_s']:g} s, wave seeds "
            f"{v['wave_seeds'][0]}-{v['wave_seeds'][-1]}" if v else "the validation seas")
    lines = [f"in-sample against validation ({seas}), over the {c['n_feasible']} feasible "
             f"solution(s): validation - in-sample"]
    for name, s in c["shifts"].items():
        lines.append(f"  {name:<30s} mean shift {s['mean_shift']:+.4g}, worst "
                     f"{s['worst_shift']:+.4g} ({_unit(name)})")
    fixed = (record or {}).get("fixed_actuators") or {}
    if "validation" in fixed:
        for name, val in fixed["validation"]["objectives"].items():
            lines.append(f"  fixed actuators {name}: {fixed['objectives'][name]:.4g} in-sample, "
                         f"{val:.4g} validation ({_unit(name)})")
    bad = c["infeasible_on_validation"]
    if bad:
        shown = ", ".join(map(str, bad[:20])) + (", ..." if len(bad) > 20 else "")
        lines.append(f"  FLAGGED: {len(bad)} solution(s) feasible in-sample but infeasible "
                     f"on the validation seas (column {FEASIBLE} = 0): solution {shown}")
    else:
        lines.append("  every feasible solution is feasible on the validation seas too")
    return lines


def _unit(name):
    return column_unit(name[4:] if name.startswith("obj_") else name[2:] if name.startswith("g_")
                else name)


def ensure(folder, problem, record, settings=None, say=print):
    """Validate the front of a run that lacks validation columns or their standard
    errors (``inspect`` of an older run), holding the run's lock, and write run.json; a
    no-op when the columns are there or the settings turn it off. Returns True if it
    validated."""
    from .lock import RunLock
    from .results import write_run_json

    folder = Path(folder)
    cols, _ = read_csv(folder / FRONT_FILE)
    settings = settings_of(record) if settings is None else settings
    if (has_validation(cols) and has_standard_errors(cols)) or settings["n_seeds"] == 0:
        return False
    try:
        lock = RunLock(folder).__enter__()
    except ValueError as exc:          # a run in progress: its front is not final
        say(f"validation skipped: {exc}")
        return False
    try:
        done = validate_front(folder, problem, record, settings, say=say) is not None
        if done:
            write_run_json(folder, record)
    finally:
        lock.__exit__(None, None, None)
    return done
