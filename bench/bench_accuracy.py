"""How accurate the objectives are, and what the accuracy costs: each objective's bias
against a fine, long truth and its standard error, as functions of the time step, the
transient, the record length and the realisations per condition, for the members of the
reference fronts, and the cheapest setting as accurate as today's.

    python bench/bench_accuracy.py            # report (13-27 min on 2 cores at load 6-11)
    python bench/bench_accuracy.py --json     # one JSON object on stdout
    python bench/bench_accuracy.py --quick    # test-sized (a few seconds of simulation)
    python bench/bench_accuracy.py --markdown # the table of docs/accuracy.md
    python bench/bench_accuracy.py --save out.json; python bench/bench_accuracy.py --from out.json --markdown

What is measured
----------------
Fronts: ``results/paper-reference`` and ``results/grid-reference`` (``--fronts``; the
roll problem's ``results/roll-reference`` can be added, but its conditions take about
0.8 s each to prepare, so it is measured on fewer seas, see docs/accuracy.md): their
``run.json`` gives the problem's configuration, their ``front.csv`` the members.
``--members`` feasible members, evenly spaced along the front in its first objective
(both ends included), are evaluated by the problem's own ``score`` (the search kernel's
metrics where the problem has one), rebuilt from the run's configuration by
``problem_from_config`` with only the sea settings changed: ``dt_s``, ``transient_s``,
``duration_s`` (the record), ``n_seeds`` (the realisations per condition) and the wave
seeds, which start at ``SEED_BASE`` (disjoint from every run's and validation's). The
objectives and the limit constraints (time fractions) are reported.

A setting is (dt, transient, record, realisations); its candidate-steps are what one
candidate costs: conditions x realisations x (transient + record) / dt. The baseline,
``TODAY``, is the legacy setting (dt 0.025 s, 100 s, 600 s, 2 realisations, the sea
periodic on the whole simulated time: ``optiride.sea_settings.SETTINGS["legacy"]``).

The truth is the expectation over seas at dt = 0.00625 s on a long record (``LONG``:
200 s of transient, 1200 s scored), estimated in two levels on the same seas (a
multilevel Monte Carlo estimator, unbiased for the fine expectation):
``--truth-records`` realisations at dt 0.025 s (per problem: the grid's realisation is
one record of each of its nine conditions), plus the paired difference fine - 0.025 s
measured on the first ``--dt-records`` of them (the same seed and record give the same
sea at every dt: the wave components sit on the record's frequency grid and a finer
step only adds components above the band). Its standard error is stated
(``truth_se``) beside the tolerances.

Each factor's bias is measured where it is cheapest to measure well:

* dt: ``dt_bias[dt] = E[f(dt) - f(0.00625)]`` on the long records, paired (same seas):
  the discretisation error alone, with the standard error of the paired mean.
* transient and record: ``record_bias[T, D] = E[f(0.025, T, D)] - E[f(0.025, LONG)]``
  over ``--records`` independent realisations of each (T, D) in ``TRANSIENTS`` x
  ``RECORDS`` (unpaired: another record length is another sea), with its standard
  error.
* realisations: the objectives are means over a condition's realisations (checked on
  every run: ``objective_mean_over_realisations``), so they add no bias, and the
  standard error of k realisations is the single-record spread over sqrt(k).

A setting's bias is modelled as ``dt_bias[dt] + record_bias[T, D]`` (the step's error
taken as independent of the record, which the check below tests) and its standard
error ``SE = sd_1(T, D) / sqrt(k)``, ``sd_1`` the standard deviation of one
realisation's objective over the independent seas (at dt 0.025 s). It depends on what
the sea is periodic on (``SeaCondition.period``, both measured): on the whole simulated
time, with deterministic amplitudes, a record that is most of that period has nearly the
spectrum's variance exactly and a longer transient leaves it a smaller part; periodic
on the record, the record holds every component over whole periods whatever the
transient. The truth's long records are periodic on their record (``TRUTH_PERIOD``).

Error (per objective, per member): ``|bias| + 2 SE`` (the error a single evaluation
makes at about 95 % confidence, against the truth); a setting's error is that of its
worst member, in the objective's units and over its tolerance (``TOLERANCES``:
0.05 MSI points, 0.005 in a time fraction (the cavitating fraction and every limit
constraint), 2 % of the member's value for any other objective: effort, and the roll
problem's three).

``speedup_at_equal_error``: the candidate-steps of today's setting over those of the
cheapest setting in the table (every combination of ``PERIODS``, ``DTS``,
``TRANSIENTS``, ``RECORDS`` and ``REALISATIONS``) whose error is at most today's on
every objective of both problems (``--speedup-over``; the constraints are reported, not
required) by a margin the measurement resolves: at least ``RESOLVED_SE`` standard
errors of its bias estimate (``best_setting``, the defaults' choice,
``optiride.sea_settings``); ``cheapest_at_equal_error`` is the cheapest without that
condition. A
front of another problem is measured at the settings its reference run was made
with (its ``today``) and reported beside, outside the speed-up. The chosen setting is then
measured directly on new seas (``best_check``): its measured bias beside the model's.
Each setting also carries its smallest margin to today's error (``margin_over_tolerance``,
in tolerances) and where it binds (``binding``), and the objective whose margin is the
smallest in units of its bias estimate's own standard error (``least_resolved``): a
margin below that standard error is equality within what the measurement resolves.

Which factor dominates (``error_budget``): today's error split into the step's bias
``|dt_bias|``, the transient's and record's bias ``|record_bias|`` and the sampling
error ``2 SE`` (the realisations, the record's length and its share of the
synthesised period together), with the record x realisations that would bring the
sampling error alone to the tolerance.

The machine is shared: the load average is recorded; the numbers are statistics of
the simulated seas and do not depend on it (only the bench's wall time does).
"""

from __future__ import annotations

import argparse
import csv
import inspect
import itertools
import json
import math
import os
import sys
import time
import types
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent

#: The settings the sweeps cover.
DTS = (0.00625, 0.0125, 0.025, 0.05, 0.1)
TRANSIENTS = (25.0, 50.0, 100.0)
RECORDS = (150.0, 300.0, 600.0)
REALISATIONS = (1, 2, 4)
#: What the sea is periodic on (``SeaCondition.period``): the whole simulated time, as
#: before the choice existed, or the scored record.
PERIODS = ("simulation", "record")
#: Today's setting, the speed-up's baseline: the defaults when this was measured
#: (``optiride.simulate.DEFAULT_DT``, ``problems.base``'s transient and record, the
#: CLI's ``--seeds``), kept here so that the comparison stays with them.
TODAY = {"dt_s": 0.025, "transient_s": 100.0, "record_s": 600.0, "realisations": 2,
         "period": "simulation"}
#: The sea of the truth's long records (any period has the same expectation but for its
#: frequency grid, which the record sweep measures).
TRUTH_PERIOD = "record"
#: The truth: the finest step on a long record [s].
DT_TRUTH = 0.00625
DT_BASE = 0.025
LONG = (200.0, 1200.0)
#: First wave seed of the measurement (runs use 0-3, validations follow them).
SEED_BASE = 10_000
#: Tolerance per quantity: ("abs", value in its unit) or ("rel", fraction of |truth|).
#: MSI and time fractions: the tolerances of the accuracy target (0.05 MSI points,
#: 0.005 in a fraction); effort: 2 % of the member's value (proposed here).
#: Any other quantity: a constraint (a time fraction less its allowance) 0.005, an
#: objective 2 % of the member's value (``DEFAULT_TOLERANCES``).
TOLERANCES = {"msi_pct": ("abs", 0.05), "cavitation_frac": ("abs", 0.005)}
DEFAULT_TOLERANCES = {"constraint": ("abs", 0.005), "objective": ("rel", 0.02)}
#: Largest (conditions x steps) prepared at once (memory of the prepared seas).
CHUNK_CONDITION_STEPS = 4_000_000


# -- the fronts -----------------------------------------------------------------------
def load_front(folder, n_members):
    """(config, solution ids, gains (M, n_gains)) of ``n_members`` feasible members of the
    run in ``folder``, evenly spaced in its first objective (both ends included)."""
    folder = Path(folder)
    config = json.loads((folder / "run.json").read_text())["config"]
    rows = [r for r in csv.DictReader((folder / "front.csv").open())
            if r.get("feasible", "1") in ("1", "True", "true")]
    if not rows:
        raise ValueError(f"{folder}/front.csv: no feasible member")
    problem = build_problem(config, n_seeds=1, wave_seed=SEED_BASE, dt_s=DT_BASE,
                            transient_s=10.0, duration_s=50.0)
    first = problem.settings.objective_columns()[0]
    rows.sort(key=lambda r: float(r[first]))
    n = min(int(n_members), len(rows))
    idx = sorted({int(round(i)) for i in np.linspace(0, len(rows) - 1, n)})
    gains = np.array([[float(rows[i][g]) for g in problem.gain_names] for i in idx])
    return config, [int(rows[i]["solution"]) for i in idx], gains


def build_problem(config, **sea):
    """The problem of a run's ``config`` with the sea settings ``sea`` (n_seeds,
    wave_seed, dt_s, transient_s, duration_s) replaced, every other setting kept; rebuilt
    by ``problem_from_config``, which refuses a configuration the current model does not
    reproduce (another vessel, changed code)."""
    from optiride.problems import problem_from_config

    config = dict(config)
    config.update({k: (int(v) if k in ("n_seeds", "wave_seed") else
                       v if k == "sea_period" else float(v)) for k, v in sea.items()})
    if config.get("sea_period") == "simulation":   # a config says it by leaving it out
        del config["sea_period"]
    return problem_from_config(config, n_jobs=-1)


def constraint_names(problem):
    """The problem's constraints but divergence (the limit fractions, each less its
    allowed fraction)."""
    import importlib

    from optiride import objectives as obj

    names = getattr(problem, "constraint_names", None) or getattr(
        importlib.import_module(type(problem).__module__), "CONSTRAINT_NAMES", obj.CONSTRAINT_NAMES)
    return tuple(names)[1:]


def quantity_names(problem):
    """The objectives' names (front.csv's without ``obj_``) and the limit constraints."""
    return tuple(c[len("obj_"):] for c in problem.settings.objective_columns()) + \
        constraint_names(problem)


def is_constraint(name):
    return name.endswith("_excess")


# -- simulation -------------------------------------------------------------------------
class Records:
    """The search metrics of M members on R realisations of one sea setting (dt,
    transient, record) of a problem; ``metrics[name]``: (M, n_groups, R)."""

    def __init__(self, config, gains, dt, transient, record, first_seed, n_real,
                 period=TRUTH_PERIOD):
        self.config, self.dt, self.transient, self.record = config, dt, transient, record
        sea_period = {"sea_period": period}
        self.gains = np.asarray(gains, dtype=float)
        n_steps = int(round((transient + record) / dt))
        parts, div, self.template = [], [], None
        seed = first_seed
        n_groups = len(build_problem(config, n_seeds=1, wave_seed=first_seed, dt_s=dt,
                                     transient_s=transient, duration_s=record,
                                     **sea_period).conditions)
        while seed < first_seed + n_real:
            per_chunk = max(1, CHUNK_CONDITION_STEPS // (n_steps * n_groups))
            n = min(per_chunk, first_seed + n_real - seed)
            p = build_problem(config, n_seeds=n, wave_seed=seed, dt_s=dt,
                              transient_s=transient, duration_s=record, **sea_period)
            # the search kernel where the problem has one (the objectives' metrics only)
            search = {"search": True} if "search" in inspect.signature(p.simulate).parameters else {}
            res = p.simulate(gains, **search)
            G = n_groups
            parts.append({k: np.asarray(v).reshape(len(gains), G, n) for k, v in res.metrics.items()})
            div.append(np.asarray(res.diverged).reshape(len(gains), G, n))
            if self.template is None:
                self.template = p
            seed += n
        self.metrics = {k: np.concatenate([q[k] for q in parts], axis=2) for k in parts[0]}
        self.diverged = np.concatenate(div, axis=2)
        self.n_groups = self.diverged.shape[1]
        self.n_real = n_real
        self.candidate_steps = len(gains) * self.n_groups * n_real * n_steps

    def score(self, idx):
        """(M, Q): the problem's objectives and limit constraints on realisations ``idx``
        (the problem's own ``score``, on those records of each condition group)."""
        idx = np.asarray(idx, dtype=int)
        M = self.diverged.shape[0]
        result = types.SimpleNamespace(
            metrics={k: v[:, :, idx].reshape(M, -1) for k, v in self.metrics.items()},
            diverged=self.diverged[:, :, idx].reshape(M, -1), gains=self.gains)
        p = self.template
        kept = p.group_index
        p.group_index = np.repeat(np.arange(self.n_groups), len(idx))
        try:
            F, G, _ = p.score(result)
        finally:
            p.group_index = kept
        return np.column_stack([F, G[:, 1:1 + len(constraint_names(p))]])

    def singles(self):
        """(R, M, Q): each realisation's objectives alone."""
        return np.stack([self.score([r]) for r in range(self.n_real)])


def mean_se(x):
    """Mean and its standard error over axis 0."""
    x = np.asarray(x, dtype=float)
    return x.mean(axis=0), x.std(axis=0, ddof=1) / math.sqrt(len(x))


def setting_cost(n_groups, dt, transient, record, k):
    """Candidate-steps of one candidate's evaluation."""
    return n_groups * k * int(round((transient + record) / dt))


# -- measurement of one problem ----------------------------------------------------------
def today_of(config, opts):
    """The setting a front's measurement is compared at: ``TODAY`` for the problems of
    the speed-up (``--speedup-over``), else the settings its reference run was made with."""
    if config["problem"] in opts.speedup_over:
        return dict(TODAY)
    return {"dt_s": float(config["dt_s"]), "transient_s": float(config["transient_s"]),
            "record_s": float(config["duration_s"]), "realisations": int(config["n_seeds"]),
            "period": config.get("sea_period", "simulation")}


def measure_problem(folder, opts, log):
    """Every measured statistic of one reference front: a dict of (members, quantities)
    arrays (truth, biases, spreads) and the counts of realisations behind them."""
    config, solutions, gains = load_front(folder, opts.members)
    n_groups = len(build_problem(config, n_seeds=1, wave_seed=SEED_BASE, dt_s=DT_BASE,
                                 transient_s=10.0, duration_s=50.0).conditions)
    # a realisation of several condition groups averages them, so it varies less
    truth_records = opts.truth_records // min(opts.grid_divisor, n_groups)
    n_rec = max(4, opts.records // min(opts.record_divisor, n_groups))
    n_dt = max(4, opts.dt_records // min(opts.grid_divisor, n_groups))
    today = today_of(config, opts)
    dts = tuple(sorted(set(DTS) | {today["dt_s"]}))
    transients = tuple(sorted(set(TRANSIENTS) | {today["transient_s"]}))
    records = tuple(sorted(set(RECORDS) | {today["record_s"]}))
    t0, steps = time.perf_counter(), 0

    # level 0 and the dt sweep on the long records (the first n_dt seeds are paired)
    long_base = Records(config, gains, DT_BASE, *LONG, SEED_BASE, truth_records)
    steps += long_base.candidate_steps
    names = quantity_names(long_base.template)
    base_single = long_base.singles()                         # (R, M, Q)
    dt_single = {}
    for dt in dts:
        if dt == DT_BASE:
            dt_single[dt] = base_single[:n_dt]
            continue
        rec = Records(config, gains, dt, *LONG, SEED_BASE, n_dt)
        steps += rec.candidate_steps
        dt_single[dt] = rec.singles()
    log(f"  {Path(folder).name}: dt sweep and long records done ({time.perf_counter() - t0:.0f} s)")
    fine = dt_single[DT_TRUTH]
    dt_bias = {dt: mean_se(dt_single[dt] - fine) for dt in dts}
    ref_mean, ref_se = mean_se(base_single)
    truth = ref_mean - dt_bias[DT_BASE][0]
    truth_se = np.hypot(ref_se, dt_bias[DT_BASE][1])

    # the check that the objectives are means over realisations
    pair = long_base.score([0, 1])
    linear_dev = float(np.max(np.abs(pair - base_single[:2].mean(axis=0))))

    # transient x record at dt 0.025 on independent seas
    record_stats = {}
    seed = SEED_BASE + 100_000
    for period, T, D in itertools.product(PERIODS, transients, records):
        rec = Records(config, gains, DT_BASE, T, D, seed, n_rec, period)
        seed += 100_000
        steps += rec.candidate_steps
        s = rec.singles()
        m, se_m = mean_se(s)
        record_stats[(period, T, D)] = {"bias": m - ref_mean, "bias_se": np.hypot(se_m, ref_se),
                                "sd1": s.std(axis=0, ddof=1)}
    log(f"  {Path(folder).name}: transient x record done ({time.perf_counter() - t0:.0f} s)")
    return {"folder": str(folder), "problem": config["problem"], "n_groups": n_groups,
            "solutions": solutions, "names": names, "gains": gains, "config": config,
            "truth": truth, "truth_se": truth_se, "dt_bias": dt_bias,
            "record_stats": record_stats, "ref_mean": ref_mean, "ref_se": ref_se,
            "truth_records": truth_records, "dt_records": n_dt, "records": n_rec,
            "today": today,
            "objective_mean_over_realisations_max_dev": linear_dev,
            "candidate_steps_measured": steps, "seconds": time.perf_counter() - t0}


def tolerance(name, truth):
    """(M,) tolerance of quantity ``name`` for members whose truth is ``truth``."""
    kind, v = TOLERANCES.get(name) or DEFAULT_TOLERANCES[
        "constraint" if is_constraint(name) else "objective"]
    return np.full_like(truth, v) if kind == "abs" else v * np.abs(truth)


def setting_error(meas, dt, T, D, k, period):
    """{name: (worst error [unit], worst error / tolerance, bias of that member, SE)}."""
    rs = meas["record_stats"][(period, T, D)]
    bias = meas["dt_bias"][dt][0] + rs["bias"]
    se = rs["sd1"] / math.sqrt(k)
    err = np.abs(bias) + 2.0 * se                                   # (M, Q)
    out = {}
    for q, name in enumerate(meas["names"]):
        tol = tolerance(name, meas["truth"][:, q])
        ratio = err[:, q] / np.maximum(tol, 1e-300)
        w = int(np.argmax(ratio))
        bias_se = np.hypot(meas["dt_bias"][dt][1][w, q], rs["bias_se"][w, q])
        out[name] = {"error": float(err[w, q]), "error_over_tolerance": float(ratio[w]),
                     "bias": float(bias[w, q]), "bias_se": float(bias_se), "se": float(se[w, q]),
                     "bias_se_over_tolerance": float(bias_se / max(tol[w], 1e-300)),
                     "worst_member": int(meas["solutions"][w])}
    return out


def objectives_of(meas):
    return [n for n in meas["names"] if not is_constraint(n)]


def candidates_table(measures):
    """Every setting: its cost and error per problem and quantity, and whether its error
    is at most today's on every objective of every problem."""
    today = {p: setting_error(m, TODAY["dt_s"], TODAY["transient_s"], TODAY["record_s"],
                              TODAY["realisations"], TODAY["period"]) for p, m in measures.items()}
    if not measures:
        return [], today
    rows = []
    for period, dt, T, D, k in itertools.product(PERIODS, DTS, TRANSIENTS, RECORDS, REALISATIONS):
        row = {"dt_s": dt, "transient_s": T, "record_s": D, "realisations": k,
               "period": period, "candidate_steps": {}, "error": {}, "qualifies": True}
        for p, m in measures.items():
            row["candidate_steps"][p] = setting_cost(m["n_groups"], dt, T, D, k)
            e = setting_error(m, dt, T, D, k, period)
            row["error"][p] = e
            for name in objectives_of(m):
                margin = today[p][name]["error_over_tolerance"] - e[name]["error_over_tolerance"]
                if margin < 0:
                    row["qualifies"] = False
                res_se = e[name]["bias_se_over_tolerance"]
                where = {"problem": p, "objective": name, "margin_over_tolerance": margin,
                         "bias_se_over_tolerance": res_se}
                if "margin_over_tolerance" not in row or margin < row["margin_over_tolerance"]:
                    row["margin_over_tolerance"] = margin
                    row["binding"] = where
                if "least_resolved" not in row or margin / max(res_se, 1e-300) < \
                        row["least_resolved"]["margin_over_tolerance"] / max(
                            row["least_resolved"]["bias_se_over_tolerance"], 1e-300):
                    row["least_resolved"] = where
        first = next(iter(measures))
        row["cost_over_today"] = row["candidate_steps"][first] / setting_cost(
            measures[first]["n_groups"], TODAY["dt_s"], TODAY["transient_s"],
            TODAY["record_s"], TODAY["realisations"])
        rows.append(row)
    rows.sort(key=lambda r: (r["cost_over_today"], -r["realisations"], r["period"]))
    return rows, today


def error_budget(meas):
    """Today's error per objective split into the step's bias, the transient's and
    record's bias and the sampling error (2 SE), at the worst member, and the largest."""
    today = meas["today"]
    rs = meas["record_stats"][(today["period"], today["transient_s"], today["record_s"])]
    db = np.abs(meas["dt_bias"][today["dt_s"]][0])
    rb = np.abs(rs["bias"])
    rb_se = rs["bias_se"]
    se2 = 2.0 * rs["sd1"] / math.sqrt(today["realisations"])
    out = {}
    for q, name in enumerate(meas["names"]):
        tol = tolerance(name, meas["truth"][:, q])
        total = (db[:, q] + rb[:, q] + se2[:, q]) / tol
        w = int(np.argmax(total))
        parts = {"dt": float(db[w, q]), "transient_and_record_bias": float(rb[w, q]),
                 "transient_and_record_bias_se": float(rb_se[w, q]),
                 "sampling_2se": float(se2[w, q]), "tolerance": float(tol[w])}
        parts["dominant"] = max(("dt", "transient_and_record_bias", "sampling_2se"),
                                key=lambda k: parts[k])
        if parts["dominant"] == "sampling_2se":
            parts["dominant"] = "sampling (realisations, record, the record's share of the sea's period)"
        parts["record_s_x_realisations_for_tolerance"] = float(
            (2.0 * rs["sd1"][w, q] / tol[w]) ** 2 * today["record_s"]) if tol[w] > 0 else None
        out[name] = parts
    return out


def best_check(folder, meas, best, opts):
    """The chosen setting measured directly on new seas: its bias beside the model's."""
    n_rec = max(4, opts.records // min(opts.record_divisor, meas["n_groups"]))
    rec = Records(meas["config"], meas["gains"], best["dt_s"], best["transient_s"],
                  best["record_s"], SEED_BASE + 5_000_000, n_rec, best["period"])
    s = rec.singles()
    m, se_m = mean_se(s)
    bias = m - meas["truth"]
    bias_se = np.hypot(se_m, meas["truth_se"])
    model = meas["dt_bias"][best["dt_s"]][0] + meas["record_stats"][
        (best["period"], best["transient_s"], best["record_s"])]["bias"]
    out = {}
    for q, name in enumerate(meas["names"]):
        z = np.abs(bias[:, q] - model[:, q]) / np.maximum(bias_se[:, q], 1e-300)
        out[name] = {"measured_bias": bias[:, q].tolist(), "measured_bias_se": bias_se[:, q].tolist(),
                     "model_bias": model[:, q].tolist(), "max_z": float(z.max())}
    return out, rec.candidate_steps


def to_json(measures, rows, today, best, speedup, checks, opts, elapsed, load0, load1):
    def arr(a):
        return np.asarray(a).tolist()

    probs = {}
    for p, m in measures.items():
        probs[p] = {
            "front": os.path.relpath(m["folder"], ROOT), "members_solution": m["solutions"],
            "quantities": list(m["names"]),
            "truth": {n: arr(m["truth"][:, q]) for q, n in enumerate(m["names"])},
            "truth_se": {n: arr(m["truth_se"][:, q]) for q, n in enumerate(m["names"])},
            "truth_se_over_tolerance_max": {
                n: float(np.max(m["truth_se"][:, q] / tolerance(n, m["truth"][:, q])))
                for q, n in enumerate(m["names"])},
            "truth_realisations": m["truth_records"], "dt_sweep_realisations": m["dt_records"],
            "realisations_per_transient_record": m["records"],
            "dt_bias": {str(dt): {n: {"bias": arr(b[:, q]), "se": arr(s[:, q])}
                                  for q, n in enumerate(m["names"])}
                        for dt, (b, s) in m["dt_bias"].items()},
            "record_bias": {f"{P},{T:g},{D:g}": {n: {"bias": arr(r["bias"][:, q]),
                                                  "se": arr(r["bias_se"][:, q]),
                                                  "sd_single_realisation": arr(r["sd1"][:, q])}
                                              for q, n in enumerate(m["names"])}
                            for (P, T, D), r in m["record_stats"].items()},
            "objective_mean_over_realisations_max_dev": m["objective_mean_over_realisations_max_dev"],
            "error_budget": error_budget(m),
            "today": m["today"],
            "today_error": setting_error(m, m["today"]["dt_s"], m["today"]["transient_s"],
                                         m["today"]["record_s"], m["today"]["realisations"],
                                         m["today"]["period"]),
            "candidate_steps_today": setting_cost(m["n_groups"], m["today"]["dt_s"],
                                                  m["today"]["transient_s"],
                                                  m["today"]["record_s"],
                                                  m["today"]["realisations"]),
            "candidate_steps_measured": m["candidate_steps_measured"],
            "seconds": round(m["seconds"], 1),
        }
        if p in checks:
            probs[p]["best_check"] = checks[p]
    return {
        "speedup_at_equal_error": speedup, "meets_3x": bool(speedup is not None and speedup >= 3.0),
        "best_setting": best, "today": TODAY,
        "truth": {"dt_s": DT_TRUTH, "transient_s": LONG[0], "record_s": LONG[1],
                  "method": "mean of the long records at dt 0.025 s plus the paired "
                            "(same-sea) mean difference dt 0.00625 s - 0.025 s"},
        "error_definition": "|bias| + 2 SE, worst front member; SE = single-realisation "
                            "sd / sqrt(realisations); bias = dt_bias + record_bias",
        "tolerances": {k: {"kind": v[0], "value": v[1]}
                       for k, v in {**TOLERANCES, **DEFAULT_TOLERANCES}.items()},
        "problems": probs,
        "candidates": rows,
        "quick": bool(opts.quick), "members": opts.members,
        "elapsed_s": round(elapsed, 1),
        "git_revision": git_revision(),
        "load_average_1min": {"start": load0, "end": load1},
    }


def git_revision():
    """The checkout's commit and whether its tree differs from it (None outside git)."""
    import subprocess

    try:
        rev = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True,
                             text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "bench", "optiride",
                                "problems"], cwd=ROOT, capture_output=True, text=True,
                               timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return None
    return {"commit": rev or None, "modified": bool(dirty)} if rev else None


def run(opts, log=print):
    load0 = os.getloadavg()[0]
    t0 = time.perf_counter()
    measures = {}
    for folder in opts.fronts:
        folder = Path(folder)
        if not folder.is_absolute():
            folder = ROOT / folder
        m = measure_problem(folder, opts, log)
        measures[m["problem"]] = m
    compared = {p: m for p, m in measures.items() if p in opts.speedup_over}
    rows, today = candidates_table(compared)
    cheapest = next((r for r in rows if r["qualifies"]), None)
    best = next((r for r in rows if r["qualifies"] and is_resolved(r)), None)
    speedup = None if best is None else round(1.0 / best["cost_over_today"], 3)
    checks = {}
    if best is not None and not opts.no_check:
        for p, m in compared.items():
            checks[p], _ = best_check(m["folder"], m, best, opts)
    def describe(r):
        return None if r is None else {k: r[k] for k in (
            "dt_s", "transient_s", "record_s", "realisations", "period", "candidate_steps",
            "cost_over_today", "margin_over_tolerance", "binding", "least_resolved")}

    out = to_json(measures, rows, today, describe(best), speedup, checks, opts,
                  time.perf_counter() - t0, load0, os.getloadavg()[0])
    out["cheapest_at_equal_error"] = describe(cheapest)
    out["cheapest_speedup"] = None if cheapest is None else round(1.0 / cheapest["cost_over_today"], 3)
    return out


#: A setting's margin over today's error is resolved when it is at least this many
#: standard errors of its bias estimate, on every objective.
RESOLVED_SE = 2.0


def is_resolved(row):
    """Whether a setting is at today's error or less by more than the measurement's own
    uncertainty: its least-resolved margin is at least ``RESOLVED_SE`` standard errors
    of its bias estimate."""
    w = row["least_resolved"]
    return w["margin_over_tolerance"] >= RESOLVED_SE * w["bias_se_over_tolerance"]


def report(out):
    lines = [f"speedup_at_equal_error: {out['speedup_at_equal_error']} "
             f"(best setting {out['best_setting']})"]
    for p, d in out["problems"].items():
        lines.append(f"\n{p} ({d['front']}, members {d['members_solution']}):")
        for n, b in d["error_budget"].items():
            lines.append(f"  {n:24s} today: dt {b['dt']:.3g}  T/D bias {b['transient_and_record_bias']:.3g}"
                         f" (se {b['transient_and_record_bias_se']:.2g})  2SE {b['sampling_2se']:.3g}"
                         f"  tol {b['tolerance']:.3g}  -> {b['dominant']}")
    lines.append(f"\n{markdown_table(out)}")
    lines.append(f"elapsed {out['elapsed_s']} s, load {out['load_average_1min']}")
    return "\n".join(lines)


def markdown_table(out):
    """The candidates table as Markdown, in objective error over tolerance: today's
    setting, each factor moved alone from it, the cheapest setting at today's error or
    less, the cheapest by a resolved margin (the chosen one), and the three cheapest
    settings (the JSON holds every setting)."""
    probs = list(out["candidates"][0]["error"]) if out["candidates"] else []
    objs = {p: [n for n in out["problems"][p]["quantities"] if not is_constraint(n)] for p in probs}
    head = ["sea period", "dt [s]", "transient [s]", "record [s]", "realisations",
            "candidate-steps / today"]
    head += [f"{p} {n}" for p in probs for n in objs[p]] + ["error <= today"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    key = ("period", "dt_s", "transient_s", "record_s", "realisations")
    today = tuple(TODAY[k] for k in key)

    def moved_alone(r):
        return sum(r[k] != v for k, v in zip(key, today)) <= 1

    rows = out["candidates"]
    pick = [r for r in rows if moved_alone(r)] + [r for r in rows if r["qualifies"]][:1] + \
        [r for r in rows if r["qualifies"] and is_resolved(r)][:1] + rows[:3]
    seen = {}
    for r in pick:
        seen[tuple(r[k] for k in key)] = r
    for r in sorted(seen.values(), key=lambda r: (r["cost_over_today"], r["dt_s"])):
        cells = [r["period"], f"{r['dt_s']:g}", f"{r['transient_s']:g}", f"{r['record_s']:g}",
                 str(r["realisations"]), f"{r['cost_over_today']:.3f}"]
        cells += [f"{r['error'][p][n]['error_over_tolerance']:.1f}" for p in probs for n in objs[p]]
        cells.append("yes" if r["qualifies"] else "no")
        if tuple(r[k] for k in key) == today:
            cells = [f"**{c}**" for c in cells]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def parse(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", action="store_true", help="one JSON object on stdout")
    ap.add_argument("--markdown", action="store_true", help="the candidates table as Markdown")
    ap.add_argument("--save", help="also write the JSON to this file")
    ap.add_argument("--quick", action="store_true", help="test-sized run")
    ap.add_argument("--fronts", nargs="+",
                    default=["results/paper-reference", "results/grid-reference"])
    ap.add_argument("--speedup-over", nargs="+", default=["paper", "grid"],
                    help="the problems whose every objective the speed-up's setting must "
                         "match today's error on (the others are measured at their "
                         "reference run's own settings)")
    ap.add_argument("--members", type=int, default=5, help="front members per problem")
    ap.add_argument("--truth-records", type=int, default=1024,
                    help="long realisations of the truth (one condition's problem; the "
                         "grid's divided by --grid-divisor)")
    ap.add_argument("--dt-records", type=int, default=16,
                    help="paired long realisations of the dt sweep")
    ap.add_argument("--records", type=int, default=128,
                    help="realisations of each (transient, record)")
    ap.add_argument("--grid-divisor", type=int, default=8,
                    help="a problem of several conditions averages them, so its "
                         "realisation (one record of each) varies less: it gets this "
                         "many times fewer realisations")
    ap.add_argument("--record-divisor", type=int, default=4,
                    help="the same for the realisations of each (transient, record)")
    ap.add_argument("--from", dest="from_file",
                    help="report (or --markdown) a JSON this script saved, without measuring")
    ap.add_argument("--no-check", action="store_true", help="skip the best setting's direct check")
    opts = ap.parse_args(argv)
    if opts.quick:
        opts.members, opts.truth_records, opts.dt_records, opts.records = 2, 16, 4, 8
        opts.grid_divisor = opts.record_divisor = 4
    return opts


def main(argv=None):
    opts = parse(argv)
    log = (lambda s: print(s, file=sys.stderr)) if (opts.json or opts.markdown) else print
    out = json.loads(Path(opts.from_file).read_text()) if opts.from_file else run(opts, log)
    text = json.dumps(out, indent=1)
    if opts.save:
        Path(opts.save).write_text(text + "\n")
    if opts.json:
        print(text)
    elif opts.markdown:
        print(markdown_table(out))
    else:
        print(report(out))


if __name__ == "__main__":
    main()
