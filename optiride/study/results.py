"""What a run leaves behind: the front, the per-generation history, the provenance.

Output folder layout (every file written atomically, ``optiride.study.checkpoint``):

    run.json        configuration, seed, versions, git revision, vessel parameters and
                    sources, simulator approximations, timestamps, status
    front.csv       one row per non-dominated solution of the last completed generation:
                    gains, objectives, constraints, every aggregated diagnostic metric
    history.csv     one row per generation (``history_columns``)
    checkpoint.pkl  the resumable state
    run.log         the progress lines and events
    plots/          written by ``inspect``

Floats are written with ``repr`` (17 significant digits): reading a CSV back gives the
same float64 bits, so fronts from two runs can be compared exactly.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from ..provenance import git_revision, now_iso, versions  # noqa: F401 (re-exported)
from .checkpoint import atomic_write_json, atomic_write_text, read_checkpoint
from .record import RUN_FILE, check_against_checkpoint, validate_run_record

FRONT_FILE = "front.csv"
HISTORY_FILE = "history.csv"
LOG_FILE = "run.log"

#: history.csv's columns before and after the best of each objective (``history_columns``).
HISTORY_HEAD = ("generation", "n_eval", "n_front", "n_feasible")
HISTORY_TAIL = ("hypervolume", "elapsed_s")


def history_columns(problem):
    """history.csv's columns for ``problem``: generation, evaluations, front size,
    feasible members of the population, ``best_<objective column>`` for each of its
    objectives (``best_obj_msi_pct``, ``best_obj_roll_rms_rad``: the front's smallest
    value, units in the name), hypervolume [-] and elapsed time [s]."""
    return (HISTORY_HEAD + tuple(f"best_{c}" for c in problem.settings.objective_columns())
            + HISTORY_TAIL)


def estimate_run_bytes(pop_size, n_gen=None, time_s=None):
    """A generous estimate [bytes] of the disk a run folder needs at its largest.

    Measured on runs of the paper problem (pop 8-100, 2-1000 generations): the
    checkpoint holds ~1.6 kB per individual plus ~80 B per generation of history;
    front.csv ~0.7 kB per row; history.csv ~90 B and run.log ~130 B per generation.
    Atomic replacement needs two copies of each file for a moment; plots/ (inspect)
    takes under 1 MB. Per individual 6 kB, per generation 600 B, plus 2 MB. A time
    budget without ``n_gen`` is counted as one generation per 10 ms.
    """
    if n_gen is None:
        n_gen = 100 * (time_s or 0.0)
    return int(2_000_000 + 6_000 * int(pop_size) + 600 * int(math.ceil(n_gen)))


def hypervolume(F, reference):
    """Hypervolume of objective vectors F (n, n_obj) normalised by ``reference`` (n_obj,)
    [the objectives' units]: F / reference against the point (1, ..., 1). Points not
    strictly better than the reference in every objective contribute nothing. Returns
    [-] in [0, 1]."""
    from pymoo.indicators.hv import HV

    ref = np.asarray(reference, dtype=float)
    F = np.asarray(F, dtype=float).reshape(-1, len(ref)) / ref
    F = F[np.all(F < 1.0, axis=1)]
    if len(F) == 0:
        return 0.0
    return float(HV(ref_point=np.ones(len(ref)))(F))


def front_of(algorithm):
    """The current optimum of a pymoo algorithm as arrays (X, F, G, M, feasible), sorted
    by the first objective then the others (deterministic): its external archive of
    feasible non-dominated solutions (``optiride.study.archive``), or without one pymoo's
    ``opt`` (feasible non-dominated members of the population, or the least infeasible
    one if none is feasible)."""
    from .archive import archive_of

    opt = archive_of(algorithm)
    if opt is None:
        opt = algorithm.opt
    if opt is None or len(opt) == 0:
        p = algorithm.problem
        return (np.zeros((0, p.n_var)), np.zeros((0, p.n_obj)), np.zeros((0, p.n_ieq_constr)),
                np.zeros((0, 0)), np.zeros(0, bool))
    X, F, G, M, feas = opt.get("X", "F", "G", "M", "FEAS")
    order = np.lexsort(F.T[::-1])
    return X[order], F[order], G[order], M[order], np.asarray(feas, bool).reshape(-1)[order]


def front_columns(problem):
    """Column names of front.csv for ``problem`` (units in the names)."""
    from optiride.objectives import CONSTRAINT_NAMES

    return (("solution",) + tuple(problem.gain_names) + _degree_columns(problem)
            + problem.settings.objective_columns()
            + tuple(f"g_{c}" for c in getattr(problem, "constraint_names", CONSTRAINT_NAMES))
            + ("feasible",)
            + tuple(problem.metric_names))


def _degree_columns(problem):
    """Each mean deflection again in degrees (``fl_mean_rad`` -> ``fl_mean_deg``)."""
    return tuple(n[:-4] + "_deg" for n in problem.gain_names if n.endswith("_mean_rad"))


def front_rows(problem, algorithm):
    """front.csv rows (lists of numbers) of the algorithm's current front, its members'
    diagnostics computed first where the search mode left them out
    (``problems.base.RideControlProblem.complete_diagnostics``)."""
    from .archive import archive_of

    complete = getattr(problem, "complete_diagnostics", None)
    if complete is not None:
        complete(archive_of(algorithm) if archive_of(algorithm) is not None else algorithm.opt)
    X, F, G, M, feas = front_of(algorithm)
    if hasattr(problem, "f64_objectives"):     # an f32 search's front, re-scored in f64
        F, G = problem.f64_objectives(X, F, G)
    gains = problem.space.to_gains(X) if len(X) else np.zeros((0, len(problem.gain_names)))
    means = [i for i, n in enumerate(problem.gain_names) if n.endswith("_mean_rad")]
    rows = []
    for i in range(len(X)):
        rows.append([i] + list(gains[i]) + [math.degrees(gains[i, j]) for j in means]
                    + list(F[i]) + list(G[i]) + [int(feas[i])] + list(M[i]))
    return rows


def history_row(problem, algorithm, generation, elapsed_s):
    """One history.csv row (dict) after ``generation`` completed generations.

    The front's size, best of each objective and hypervolume are computed once per
    state of the archive (kept beside it, not pickled): a generation that leaves the
    archive as it was reuses them, the same numbers."""
    columns = problem.settings.objective_columns()
    reference = problem.config["hv_reference"]
    summary = _archive_summary(algorithm, reference)
    if summary is None:
        _, F, _, _, feas = front_of(algorithm)
        Ff = F[feas] if len(F) else F
        summary = (len(F), _lowest(Ff, columns), hypervolume(Ff, reference))
    n_front, lowest, hv = summary
    from .nsga2_columns import feasible

    # (the population's feasible members: each one's violation read once)
    n_feasible = int(np.count_nonzero(feasible(list(algorithm.pop))))
    row = {"generation": int(generation), "n_eval": int(algorithm.evaluator.n_eval),
           "n_front": int(n_front), "n_feasible": int(n_feasible)}
    row.update({f"best_{c}": v for c, v in zip(columns, lowest)})
    row.update(hypervolume=hv, elapsed_s=round(float(elapsed_s), 3))
    return row


def _lowest(Ff, columns):
    """The smallest of each objective column of ``Ff`` as floats ("" when empty)."""
    return [float(v) for v in Ff.min(axis=0)] if len(Ff) else [""] * len(columns)


def _archive_summary(algorithm, reference):
    """(front size, best of each objective, hypervolume) of the algorithm's archive,
    from the arrays kept beside it, cached on the archive's callback until the archive
    changes; None when there is no archive (``archive.archive_objectives``)."""
    from .archive import archive_objectives

    Ff = archive_objectives(algorithm)
    if Ff is None:
        return None
    cb = algorithm.callback
    key = tuple(float(r) for r in np.asarray(reference, float).reshape(-1))
    cached = cb.__dict__.get("_summary")
    if cached is not None and cached[0] is cb.archive and cached[1] == key:
        return cached[2]
    Ff = Ff[np.lexsort(Ff.T[::-1])]             # in front_of's order (the same HV bits)
    summary = (len(Ff), _lowest(Ff, range(Ff.shape[1])), hypervolume(Ff, reference))
    cb._summary = (cb.archive, key, summary)
    return summary


def _cell(v):
    if isinstance(v, (float, np.floating)):
        if not math.isfinite(v):
            raise ValueError(f"refusing to write a non-finite number ({v}) to a results table")
        return repr(float(v))
    return str(v)


def csv_text(columns, rows):
    """CSV text with a header; floats as repr; dict rows are read by column."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for row in rows:
        values = [row[c] for c in columns] if isinstance(row, dict) else row
        w.writerow([_cell(v) for v in values])
    return buf.getvalue()


def read_csv(path):
    """(columns, rows as lists of str) of a CSV written by ``csv_text``."""
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (UnicodeDecodeError, csv.Error) as exc:
        raise ValueError(f"{path}: not a CSV table ({exc})") from None
    if not rows:
        raise ValueError(f"{path}: empty table")
    return rows[0], rows[1:]


def read_front(folder):
    """front.csv as (columns, float array (n_solutions, n_columns))."""
    path = Path(folder) / FRONT_FILE
    if not path.is_file():
        raise ValueError(f"{folder}: no {FRONT_FILE} (not a run folder, or no generation "
                         f"completed yet)")
    cols, rows = read_csv(path)
    try:
        if any(len(r) != len(cols) for r in rows):
            raise ValueError("a row of the wrong length")
        A = np.array([[float(v) for v in r] for r in rows]).reshape(len(rows), len(cols))
    except ValueError as exc:
        raise ValueError(f"{path}: damaged table ({exc})") from None
    if not np.all(np.isfinite(A)):
        raise ValueError(f"{path}: damaged table (a non-finite number)")
    return cols, A


def tables_text(problem, algorithm, history):
    """{file name: CSV text} of front.csv and history.csv for the current state."""
    return {FRONT_FILE: csv_text(front_columns(problem), front_rows(problem, algorithm)),
            HISTORY_FILE: csv_text(history_columns(problem),
                                   # (rows of a run resumed from before a column existed)
                                   [{c: r.get(c, "") for c in history_columns(problem)}
                                    for r in history])}


def write_texts(folder, texts):
    """Write {file name: text} into ``folder``, each file atomically."""
    for name, text in texts.items():
        atomic_write_text(Path(folder) / name, text)


def write_run_json(folder, record):
    """Write run.json (``record``: JSON-ready dict) atomically."""
    atomic_write_json(Path(folder) / RUN_FILE, record)


def read_run_json(folder):
    """run.json of a run folder; ``ValueError`` if the folder is not a run."""
    import json

    path = Path(folder) / RUN_FILE
    if not Path(folder).is_dir():
        raise ValueError(f"{folder}: no such folder")
    if not path.is_file():
        raise ValueError(f"{folder}: not a run folder (no {RUN_FILE})")
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: unreadable ({exc})") from None
    return validate_run_record(record, str(path))


def read_checked_run(folder, warn=None):
    """run.json of ``folder`` (validated), after checking it against checkpoint.pkl:
    what inspect and export read, refused when resume would refuse a run.json that
    disagrees with its checkpoint. A checkpoint that is missing, unreadable or refused
    by the safe loader (``checkpoint.read_checkpoint``: it is never loaded with
    ``trust``) is not needed: ``warn`` (default: a line on stderr) says so and run.json
    with front.csv are used alone."""
    import sys

    from .checkpoint import CHECKPOINT_FILE
    from .signals import say

    record = read_run_json(folder)
    try:
        state = read_checkpoint(folder)
    except ValueError as exc:
        line = (f"optiride: warning: {' '.join(str(exc).split())}; using run.json and "
                f"front.csv alone (the run cannot be resumed from {CHECKPOINT_FILE})")
        (warn or (lambda text: say(text, sys.stderr)))(line)
        return record
    check_against_checkpoint(record, state, folder)
    return record


def column_unit(name):
    """The unit a metric or column name carries (``msi_pct`` -> %), for printing."""
    from optiride.simulate import METRIC_UNITS

    if name in METRIC_UNITS:
        return METRIC_UNITS[name]
    for suffix, unit in (("_pct", "%"), ("_ms15", "m/s^1.5"), ("_frac", "-"), ("_rad_per_ms2", "rad/(m/s^2)"),
                         ("_rad_per_ms3", "rad/(m/s^3)"), ("_rad_per_ms", "rad/(m/s)"), ("_rad", "rad"),
                         ("_thrust_n", "N"), ("_mean_n", "N"), ("_power_w", "W"),
                         ("_power_mean_w", "W"), ("_ms2", "m/s^2"), ("_rad_s", "rad/s"),
                         ("_rms_m", "m"), ("_kp_s", "s"), ("_kd_s2", "s^2"), ("_kd_s", "s"),
                         ("_per_s", "1/s")):
        if name.endswith(suffix):
            return unit
    return "-"
