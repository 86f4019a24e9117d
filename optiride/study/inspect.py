"""Inspect a run folder: a summary table and the figures (written to DIR/plots/).

The summary gives status, generations, evaluations, front size, the extreme solutions
(best in each objective), the knee point, the two baselines (uncontrolled ship: the
bare hull, ``vessel.without_actuators()``; fixed actuators: ``optiride.baseline``, every
feedback gain 0 and each actuator held at mid-travel, its one-line description printed
with the table) and the hypervolume with its convergence (relative change over the last
10 % of the generations).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from optiride.baseline import LABEL, problem_fixed_gains

from . import plots
from .export import PICKS, fixed_reference, helping, knee_index, pick
from .idle import actuator_strokes
from .results import HISTORY_FILE, read_checked_run, read_csv, read_front
from .validation import check_settings, comparison_text, ensure, has_validation, settings_of

PLOTS_DIR = "plots"


def baselines(problem, solution_gains=None, histories=False, condition=0):
    """Objectives (and optionally time histories of condition ``condition``, an index of
    ``problem.conditions``) of the uncontrolled ship, the fixed-actuator ship and, if
    given, a solution (n_gains,) [gains].

    Returns {label: {"F": (n_obj,), "metrics": {name: (n_conditions,)}, "history":
    dict|None}}.
    """
    zero = np.zeros((1, len(problem.gain_names)))
    cases = [("uncontrolled", zero, problem.vessel.without_actuators()),
             (LABEL, problem_fixed_gains(problem)[None, :], None)]
    if solution_gains is not None:
        cases.append(("solution", np.asarray(solution_gains, float).reshape(1, -1), None))
    out = {}
    for label, gains, vessel in cases:
        res = problem.simulate(gains, histories=[0] if histories else None, vessel=vessel)
        F, _, _ = problem.score(res, vessel)
        out[label] = {"F": F[0], "metrics": {k: v[0] for k, v in res.metrics.items()},
                      "history": res.histories[0][condition] if histories else None}
    return out


def _fmt_row(label, values):
    return f"  {label:<22s}" + "".join(f"{v:>22.4g}" for v in values)


def summary(run_dir, problem=None, base=None, helping=None, fixed=None):
    """The summary table as text (see the module docstring). helping: mask over the
    front's rows of the solutions that beat the fixed-actuator ship (``export.helping``;
    the knee is picked among them), or None for every feasible one; fixed: the fixed
    ship's record (``export.fixed_reference``), whose description is printed."""
    folder = Path(run_dir)
    record = read_checked_run(folder)
    cols, A = read_front(folder)
    obj_cols = [c for c in cols if c.startswith("obj_")]
    F = A[:, [cols.index(c) for c in obj_cols]]
    feas = A[:, cols.index("feasible")] > 0
    lines = [f"run {folder}: problem {record['problem']}, {record['algorithm']['name']} "
             f"pop {record['algorithm']['pop_size']} seed {record['algorithm']['seed']}, "
             f"status {record['status']}",
             f"generations {record['n_gen']}, evaluations {record['n_eval']}, "
             f"front size {len(F)} ({int(feas.sum())} feasible), "
             f"elapsed {record['elapsed_s']:.1f} s",
             "", "  " + " " * 22 + "".join(f"{c:>22s}" for c in obj_cols)]
    if feas.any():
        Ff = F[feas]
        for j, c in enumerate(obj_cols):
            lines.append(_fmt_row(f"best {c[4:]}", Ff[np.lexsort(np.roll(Ff, -j, 1).T[::-1])[0]]))
        mask = feas if helping is None else helping
        if mask.any():
            lines.append(_fmt_row("knee", F[mask][knee_index(F[mask])]))
        else:
            lines.append("  knee: none (no feasible solution beats the fixed-actuator ship)")
    else:
        lines.append("  no feasible solution on the front")
    for label, b in (base or {}).items():
        if label != "solution":
            lines.append(_fmt_row(label, b["F"]))
    if fixed is not None:
        lines.append(f"  ({fixed['description']})")
    if helping is not None:
        lines.append(f"  {int(helping.sum())} of the {int(feas.sum())} feasible solution(s) "
                     f"beat the fixed-actuator ship in sickness; the picks choose among them")
    gen, hv = hypervolume_history(folder)
    if len(hv):
        k = max(1, len(hv) // 10)
        ref = hv[-1 - k] if len(hv) > k else hv[0]
        change = (hv[-1] - ref) / ref * 100 if ref > 0 else float("inf")
        lines += ["", f"hypervolume {hv[-1]:.5f} (reference point {record['config']['hv_reference']} "
                      f"in objective units, normalised to 1); change over the last {k} "
                      f"generation(s): {change:+.2f} %"]
    if record.get("approximations"):
        lines += ["", "approximations: " + "; ".join(record["approximations"])]
    return "\n".join(lines)


def hypervolume_history(run_dir):
    """(generation, hypervolume) arrays from history.csv."""
    path = Path(run_dir) / HISTORY_FILE
    cols, rows = read_csv(path)
    missing = [c for c in ("generation", "hypervolume") if c not in cols]
    if missing:
        raise ValueError(f"{path}: not a run's history table (no column {missing[0]!r}; "
                         f"its first line is {','.join(cols)[:60]!r})")
    i, j = cols.index("generation"), cols.index("hypervolume")
    try:
        g = np.array([int(r[i]) for r in rows])
        hv = np.array([float(r[j]) for r in rows])
    except (ValueError, IndexError):
        raise ValueError(f"{path}: damaged table (a row without a whole generation and "
                         f"hypervolume)") from None
    return g, hv


def layout_actuators(problem):
    """[(prefix, label)] of the problem's fitted actuators, in the layout's order."""
    vessel = getattr(problem, "vessel", None)
    return [(a.prefix, a.label) for a in getattr(vessel, "actuators", ()) if a.fitted]


def objectives_with_errors(row):
    """``obj_msi_pct 3.21 +- 0.05 (validation 3.40 +- 0.03)``, ...: a front.csv row's
    objectives with the standard errors the validation wrote (``se_*``, ``val_se_*``),
    when it has them; "" otherwise."""
    out = []
    for c, v in row.items():
        if not c.startswith("obj_") or f"se_{c}" not in row:
            continue
        text = f"{c} {v:.4g} +- {row[f'se_{c}']:.2g}"
        if f"val_{c}" in row and f"val_se_{c}" in row:
            text += f" (validation {row[f'val_{c}']:.4g} +- {row[f'val_se_{c}']:.2g})"
        out.append(text)
    return ", ".join(out)


def solutions_text(cols, A, rows, labels, actuators=None, strokes=None):
    """Per listed solution: gains, RMS angles and rates [deg, deg/s], time on the limits,
    the binding constraint (from front.csv) and a line per idle actuator
    (``optiride.study.idle``). ``actuators``: [(prefix, label)] of the actuators to report
    (default: every prefix with an ``<p>_angle_rms_rad`` column); ``strokes``: [(prefix,
    label, stroke [rad])] (``idle.actuator_strokes``; None: no idle test)."""
    from .evaluate import binding_constraint
    from .idle import idle_actuators
    from .units import display_name

    if actuators is None:
        actuators = [(c[:-len("_angle_rms_rad")],) * 2 for c in cols
                     if c.endswith("_angle_rms_rad")]
    lines = ["", "listed solutions (front.csv):"]
    gcols = [c for c in cols if c.startswith("g_")]
    # the gains (a mean deflection, in degrees, is not a feedback gain: not listed)
    gain_cols = [c for c in cols[1:next(j for j, c in enumerate(cols) if c.startswith("obj_"))]
                 if not c.endswith("_mean_deg")]
    for label, i in zip(labels, rows):
        r = dict(zip(cols, A[i]))
        lines.append(f"  {label} (solution {int(r['solution'])}):")
        lines.append("    gains " + ", ".join(                   # degrees for people
            f"{display_name(n)[0]} {r[n] * display_name(n)[1]:.4g}" for n in gain_cols))
        scored = objectives_with_errors(r)
        if scored:
            lines.append("    objectives " + scored)
        acts = []
        for p, name in actuators:
            if f"{p}_angle_rms_rad" in r:
                acts.append(f"{name} RMS angle {math.degrees(r[f'{p}_angle_rms_rad']):.2f} deg, "
                            f"RMS rate {math.degrees(r[f'{p}_rate_rms_rad_s']):.2f} deg/s, "
                            f"on the amplitude / rate limit {r[f'{p}_frac_amp_limit']:.3f} / "
                            f"{r[f'{p}_frac_rate_limit']:.3f} of the time")
        lines += [f"    {a}" for a in acts]
        lines += [f"    {idle.text()}" for idle in idle_actuators(r, strokes or ())]
        bind = binding_constraint({c[2:]: r[c] for c in gcols})
        lines.append(f"    binding constraint: {bind or 'none with a slack'}")
    return "\n".join(lines)


def _per_condition(problem, scored, solution, out_dir, stream):
    """The chosen solution's scores per condition of a multi-condition problem, printed
    and written to plots/conditions_<solution>.csv (``optiride.study.condition_table``);
    the path, or None for a one-condition problem."""
    from .condition_table import condition_rows, table_csv, table_text
    from .outpath import write_text

    if len(set(np.asarray(problem.group_index).tolist())) < 2:
        return None
    rows = condition_rows(problem, scored["metrics"])
    print(f"\n{solution} solution per condition (mean over each condition's realisations; "
          f"weight_frac = share of time at sea):", file=stream)
    print("\n".join(table_text(rows)), file=stream, flush=True)
    path = out_dir / f"conditions_{solution}.csv"
    write_text(path, table_csv(rows), "plots")
    return path


def inspect(run_dir, solution="knee", stream=None, condition=0, mark=(),
            validation_seeds=None):
    """Print the summary of ``run_dir`` and write its figures into ``run_dir/plots``.

    solution: which front solution the time-history figures show (an export pick:
    knee, min-msi, asf), named in their file names (histories_<solution>.png,
    fig22_<solution>.png); condition: index of the problem's condition they show;
    mark: gains files (``optiride evaluate``) to score and mark on the front figures;
    validation_seeds: validation seas per condition when front.csv lacks validation
    columns (``optiride.study.validation``; None: the run's setting, 0: none). The
    picked solution is chosen among those that beat the fixed-actuator ship
    (``export.helping``); when none does, the summary says so and the figures show the
    baselines only. Returns {figure name: path}.
    """
    from optiride.problems import problem_from_config

    from .evaluate import gains_vector, read_gains_file

    folder = Path(run_dir)
    record = read_checked_run(folder)
    if not (folder / "front.csv").is_file():
        raise ValueError(f"{folder}: no front.csv yet (no generation completed)")
    problem = problem_from_config(record["config"])
    if not problem.loop_is_layout:                  # its own baselines and signals
        return problem.inspect_run(folder, solution, stream, condition)
    n_cond = len(problem.conditions)
    if isinstance(condition, bool) or not isinstance(condition, int) \
            or not 0 <= condition < n_cond:
        raise ValueError(f"--condition {condition!r}: choose an index 0..{n_cond - 1} of "
                         f"the run's conditions: " + "; ".join(
                             f"{k}: {c.speed_kn:g} kn SSN{c.ssn} seed {c.seed}"
                             for k, c in enumerate(problem.conditions)))
    marked = {}
    for path in mark or ():
        g = gains_vector(read_gains_file(path), problem.gain_names,
                         problem_fixed_gains(problem))
        F_m, _, _ = problem.score(problem.simulate(g[None, :]))
        marked[Path(path).stem] = F_m[0]
    if solution not in PICKS:
        raise ValueError(f"unknown pick {solution!r}: choose one of {', '.join(PICKS)}")
    val_settings = settings_of(record) if validation_seeds is None else check_settings(
        validation_seeds, settings_of(record)["duration_s"])
    ensure(folder, problem, record, val_settings,
           say=lambda line: print(line, file=stream, flush=True))
    fixed_rec = fixed_reference(record, problem)
    cols, A = read_front(folder)
    obj_cols = [c for c in cols if c.startswith("obj_")]
    F = A[:, [cols.index(c) for c in obj_cols]]
    feas = A[:, cols.index("feasible")] > 0
    rows = np.flatnonzero(feas) if feas.any() else np.arange(len(A))
    helps, none_text = helping(cols, A, feas, record, fixed_rec)
    i = None
    if none_text is None:
        cand = np.flatnonzero(helps)
        i = int(cand[pick(F[cand], solution)])
    gains = None if i is None else A[i, [cols.index(n) for n in problem.gain_names]]
    base = baselines(problem, gains, histories=True, condition=condition)
    listed = [int(rows[np.lexsort(np.roll(F[rows], -j, 1).T[::-1])[0]]) for j in range(len(obj_cols))]
    labels = [f"best {c[4:]}" for c in obj_cols]
    print(summary(folder, problem, base, helping=helps, fixed=fixed_rec), file=stream, flush=True)
    if has_validation(cols):
        print("\n".join(comparison_text(folder, record)), file=stream, flush=True)
    shown = listed + ([] if i is None else [i])
    print(solutions_text(cols, A, shown, labels + [f"{solution}"], layout_actuators(problem),
                         actuator_strokes(problem.vessel)), file=stream, flush=True)
    if none_text is not None:
        print(f"{solution}: {none_text}; the figures show the two baselines only",
              file=stream, flush=True)
    for label, f in marked.items():
        print(f"evaluated {label}: " + ", ".join(f"{c} {v:.4g}" for c, v in zip(obj_cols, f)),
              file=stream, flush=True)
    from .outpath import check_folder_output

    out_dir = check_folder_output(folder / PLOTS_DIR, "plots")
    per_condition = (None if i is None else
                     _per_condition(problem, base["solution"], solution, out_dir, stream))
    paths = {name: out_dir / f"{name}.png" for name in ("front", "tradeoff", "hypervolume")}
    tag = f"{solution}_c{condition}" if n_cond > 1 else solution
    paths["histories"] = out_dir / f"histories_{tag}.png"
    paths["fig22"] = out_dir / f"fig22_{tag}.png"
    fixed = {k: v["F"] for k, v in base.items() if k != "solution"}
    picked = None if i is None else F[i]
    plots.front_figure(paths["front"], F[rows], obj_cols, fixed, picked=picked, marked=marked)
    plots.tradeoff_figure(paths["tradeoff"], F[rows], obj_cols, fixed, picked=picked,
                          marked=marked)
    g, hv = hypervolume_history(folder)
    plots.hypervolume_figure(paths["hypervolume"], g, hv)
    cases = [("uncontrolled", base["uncontrolled"]), (LABEL, base[LABEL])]
    if i is not None:
        cases.append((f"{solution} solution", base["solution"]))
    series = []
    for label, b in cases:
        h, m = b["history"], b["metrics"]
        scored = h["t_s"] >= 0
        extra = {} if label == "uncontrolled" else {
            name: (h["t_s"][scored], h[f"{p}_angle_rad"][scored])
            for p, name in layout_actuators(problem)}
        series.append((label, h["t_s"][scored], h["wva_ms2"][scored],
                       float(m["wva_mean_abs_ms2"][condition]), float(m["msi_pct"][condition]),
                       extra))
    c0 = problem.conditions[condition]
    title = (f"condition {condition}: {c0.speed_kn:g} kn, SSN{c0.ssn}, heading "
             f"{c0.heading_deg:g} deg, wave seed {c0.seed}")
    plots.history_figure(paths["histories"], series, title=title)
    limits = {f.prefix: (f.angle_min, f.angle_max, f.rate_max)
              for f in problem.vessel.fitted_actuators}
    names = dict(layout_actuators(problem))
    plots.fig22_figure(paths["fig22"], [(lab, b["history"],
                                         float(b["metrics"]["wva_mean_abs_ms2"][condition]),
                                         float(b["metrics"]["msi_pct"][condition]))
                                        for lab, b in cases],
                       limits, title=title, labels=names)
    if gains is not None:                         # robustness of the picked controller
        from .margins import inspect_margins

        lines, figs, _ = inspect_margins(folder, dict(zip(problem.gain_names, gains)),
                                         out_dir, solution)
        print("\n".join(lines), file=stream, flush=True)
        paths.update(figs)
    print("figures: " + ", ".join(str(p) for p in paths.values()), file=stream, flush=True)
    if per_condition is not None:
        paths["conditions"] = per_condition
    if not math.isfinite(float(F.sum())):
        raise ValueError(f"{folder}: front.csv has non-finite objectives")
    return paths
