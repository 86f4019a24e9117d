"""Metrics -> objectives and constraints: what "good ride control" means here.

Input is the batch simulator's output (``optiride.simulate``): ``metrics[name]`` a float
array of shape **(n_candidates, n_conditions)** and ``diverged`` a bool array of the same
shape. Output is pymoo's layout: ``F`` of shape (n_candidates, n_obj), all minimised
(``ObjectiveSettings.objectives`` chooses which of the three below, in that order), and
``G`` of shape (n_candidates, 3), feasible where every ``G <= 0``. Which actuators
count (their metric prefixes and rate limits) comes from the simulated closed loop's
layout (``optiride.layout``): every fitted (active) actuator.

Objectives (all minimised)
--------------------------
1. **Sea sickness** ``msi_pct`` [%]: the motion sickness incidence at the WVA point
   (O'Hanlon & McCauley in Lloyd's form, ``optiride.comfort``). Variant ``"msdv"``:
   the ISO 2631-1 motion sickness dose value ``msdv_ms15`` [m/s^1.5] instead.
2. **Cavitation proxy** ``cavitation_frac`` [-]: the fraction of time a foil cavitates.
   The simulator flags cavitation when the cavitation number at the foil's instantaneous
   depth h, sigma = (p_atm + rho g h - p_v) / (0.5 rho U^2), falls below the section's
   -Cp,min at its section incidence (``optiride.layout.FoilModel``; the seed-literal
   ferry reads it at the effective angle of attack, ``optiride.actuators``). Only the
   actuators with a leading-edge suction peak count (``FoilModel.cavitates``: the
   T-foil; transom flaps in ventilated flow report emergence instead, and count only
   in the seed-literal ferry). Several foils are combined per condition by
   ``cavitation_combine``: ``"max"`` (default: the worse foil, since either one
   cavitating erodes it) or ``"mean"``. Variant ``"smooth"``: the
   time mean of a C1 smoothstep of (-Cp,min - sigma), ``p_cavitation_smooth`` [-], which
   varies continuously with the gains and gives the search a slope where the fraction
   is flat at 0.
3. **Control effort** ``effort_frac`` [-]: the mean over the fitted actuators of
   RMS angular rate / rate limit (``p_rate_rms_rad_s / vessel.<foil>.rate_max``). 0 is
   a held actuator, 1 an actuator slewing at its limit all the time. It measures the
   hydraulic power and wear of the actuation system, the paper's "mechanical effort".
   The rate limit is the vessel's own (the layout's), also when the rate limit is a
   design variable (``<p>_rate_max_rad_s``, the ``sizing`` problem): effort is then
   the actuators' motion on one fixed scale for every candidate, what the hydraulics
   pump and the seals wear with. Divided by each candidate's own limit it would score
   the same motion lower on a faster actuator, rewarding a fast actuator for being
   fast twice (its lower MSI already does) and pushing the rate limits to their upper
   bounds whatever the motion; what a faster actuator costs is the cost objective's
   (``hydraulic``: L_max (c / 4) omega_max).
4. **Cost** (only when chosen; the ``sizing`` problem's fourth objective), setting
   ``cost`` (``optiride.sizing``): ``"area"`` the total actuator area [m^2],
   ``"hydraulic"`` the installed hydraulic power, sum L_max (c / 4) omega_max [kW], or
   ``"drag"`` the actuators' mean drag power, sum D U [kW] (``optiride.drag``).

Constraints (feasible when <= 0)
--------------------------------
1. ``diverged_frac - 0`` : fraction of conditions whose run diverged (any is infeasible).
2. ``amp_limit_frac - max_amp_limit_frac`` : the worst actuator's fraction of time
   steps in which its amplitude limit cut the step (``<foil>_frac_amp_limit``: the
   commanded step would have carried it past a stop; a flap resting on its stop with
   a command at or above it does not count), at most the user bound.
3. ``rate_limit_frac - max_rate_limit_frac`` : the same for the rate limit (steps in
   which the rate limit cut the servo's step).

Aggregation over conditions
---------------------------
Conditions come in groups (one group per sea state, speed and heading, one column per
wave realisation). Every quantity is first averaged over the realisations of its group
(they sample the same sea), then aggregated over groups by ``aggregation``:
``"mean"`` (the expected value over the operating profile: each group weighted by its
share of time at sea, ``weights``, equal when none are given) or ``"worst"`` (the
maximum over the groups with a non-zero weight: a design for the worst condition).
Constraints use the same aggregation, except divergence, which is always the worst
case.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

#: Objective names with units, in the order of the columns of F (all three chosen).
OBJECTIVE_NAMES = ("sickness", "cavitation_frac", "effort_frac")
#: The objectives a study can choose (``ObjectiveSettings.objectives``).
OBJECTIVES = ("sickness", "cavitation", "effort", "cost")
#: The objectives of a study that does not choose (the seed's three).
DEFAULT_OBJECTIVES = ("sickness", "cavitation", "effort")
#: Constraint names, in the order of the columns of G.
CONSTRAINT_NAMES = ("diverged_frac", "amp_limit_frac_excess", "rate_limit_frac_excess")

_CHOICES = {
    "sickness": ("msi", "msdv"),
    "cavitation": ("fraction", "smooth"),
    "cavitation_combine": ("max", "mean"),
    "aggregation": ("mean", "worst"),
    "cost": ("area", "hydraulic", "drag"),
}


@dataclass(frozen=True)
class ObjectiveSettings:
    """How metrics become objectives.

    sickness: ``"msi"`` [%] or ``"msdv"`` [m/s^1.5];
    cavitation: ``"fraction"`` (time fraction cavitating) or ``"smooth"`` (logistic);
    cavitation_combine: ``"max"`` or ``"mean"`` over the two foils;
    aggregation: ``"mean"`` or ``"worst"`` over condition groups;
    max_amp_limit_frac, max_rate_limit_frac [-]: allowed fraction of time steps in which
    an actuator's amplitude / rate limit cuts its step, in [0, 1];
    objectives: which objectives the study minimises, a non-empty subset of
    ``OBJECTIVES`` kept in that order (its length is pymoo's n_obj; default the
    seed's three, ``DEFAULT_OBJECTIVES``);
    cost: ``"area"`` [m^2], ``"hydraulic"`` [kW] or ``"drag"`` [kW], the cost objective's
    measure (``optiride.sizing``).
    """

    sickness: str = "msi"
    cavitation: str = "fraction"
    cavitation_combine: str = "max"
    aggregation: str = "mean"
    max_amp_limit_frac: float = 0.2
    max_rate_limit_frac: float = 0.2
    objectives: tuple = DEFAULT_OBJECTIVES
    cost: str = "area"

    def __post_init__(self):
        chosen = self.objectives
        if isinstance(chosen, str) or not all(isinstance(o, str) for o in chosen):
            raise ValueError(f"objective setting objectives={chosen!r}: give a list of names "
                             f"from {', '.join(OBJECTIVES)}")
        unknown = [o for o in chosen if o not in OBJECTIVES]
        if unknown or not chosen or len(set(chosen)) != len(chosen):
            raise ValueError(f"objective setting objectives={list(chosen)!r}: a non-empty "
                             f"subset of {', '.join(OBJECTIVES)} without repeats")
        object.__setattr__(self, "objectives", tuple(o for o in OBJECTIVES if o in chosen))
        for name, allowed in _CHOICES.items():
            if getattr(self, name) not in allowed:
                raise ValueError(f"objective setting {name}={getattr(self, name)!r}: "
                                 f"choose one of {', '.join(allowed)}")
        for name in ("max_amp_limit_frac", "max_rate_limit_frac"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or not 0.0 <= v <= 1.0:
                raise ValueError(f"objective setting {name}={v!r}: must be a fraction in [0, 1]")
            object.__setattr__(self, name, float(v))

    def to_dict(self):
        """A JSON-ready record (``objectives`` only when not all three, so the records
        of studies made before the choice existed read back unchanged)."""
        d = dataclasses.asdict(self)
        d["objectives"] = list(self.objectives)
        if self.objectives == DEFAULT_OBJECTIVES:
            del d["objectives"]
        if "cost" not in self.objectives:
            del d["cost"]
        return d

    @property
    def n_obj(self):
        return len(self.objectives)

    def objective_columns(self):
        """Column names of F with units, for tables and plots."""
        from .sizing import COST_COLUMNS

        names = {"sickness": "obj_msi_pct" if self.sickness == "msi" else "obj_msdv_ms15",
                 "cavitation": "obj_cavitation_frac", "effort": "obj_effort_frac",
                 "cost": COST_COLUMNS[self.cost]}
        return tuple(names[o] for o in self.objectives)


def group_means(values, groups):
    """(n_candidates, n_groups): the mean over each group's realisations, groups in
    ascending order of their index."""
    values = np.asarray(values, dtype=float)
    groups = np.asarray(groups)
    return np.stack([values[:, groups == g].mean(axis=1) for g in np.unique(groups)], axis=1)


def check_weights(weights, n_groups):
    """The group weights as shares summing to 1 (None: equal); ``ValueError`` unless
    there is one finite weight >= 0 per group and their sum is positive."""
    if weights is None:
        return np.full(n_groups, 1.0 / n_groups)
    w = np.asarray(weights, dtype=float).reshape(-1)
    if w.size != n_groups or not np.all(np.isfinite(w)) or np.any(w < 0) or w.sum() <= 0:
        raise ValueError(f"condition weights {list(np.atleast_1d(weights))!r}: give "
                         f"{n_groups} finite numbers >= 0 with a positive sum (shares of "
                         f"time at sea)")
    return w / w.sum()


def aggregate(values, groups, how, weights=None):
    """Aggregate per-condition values over conditions.

    values: (n_candidates, n_conditions); groups: int array (n_conditions,), the group
    (sea state, speed, heading) of each condition; how: ``"mean"`` or ``"worst"``;
    weights: (n_groups,) shares of time at sea of the groups in ascending group order
    (None: equal). Returns (n_candidates,): mean over realisations within a group,
    then the weighted mean, or the max over the groups of non-zero weight.
    """
    per_group = group_means(values, groups)
    w = check_weights(weights, per_group.shape[1])
    if how == "mean":
        return per_group @ w if weights is not None else per_group.mean(axis=1)
    if how == "worst":
        return per_group[:, w > 0].max(axis=1)
    raise ValueError(f"aggregation {how!r}: choose mean or worst")


def group_variances(values, groups):
    """(n_candidates, n_groups): the sample variance (ddof 1) over each group's
    realisations of ``values`` (n_candidates, n_conditions), groups in ascending order
    of their index; NaN for a group of one realisation (no spread to estimate)."""
    values = np.asarray(values, dtype=float)
    groups = np.asarray(groups)
    out = []
    for g in np.unique(groups):
        v = values[:, groups == g]
        out.append(v.var(axis=1, ddof=1) if v.shape[1] > 1 else np.full(len(v), np.nan))
    return np.stack(out, axis=1)


def standard_error(values, groups, how, weights=None, realisations=None, variance_scale=1.0):
    """The standard error of :func:`aggregate`'s estimate [unit of ``values``].

    The realisations of one group (independent wave seeds of one sea state, speed and
    heading) are independent draws, so the variance of a group's mean is its sample
    variance s_c^2 over the realisations divided by their number n_c, and of the
    weighted mean over groups sum_c w_c^2 s_c^2 / n_c ("mean"); for "worst", that of
    the group whose mean is the largest, s_c / sqrt(n_c) (the error of picking the
    worst group is not counted).

    Parameters
    ----------
    values, groups, how, weights
        As :func:`aggregate`.
    realisations : int, optional
        n_c of the estimate whose error is wanted, when it is not the estimate made from
        ``values`` itself (the spread s_c is read from ``values``; the error is that of
        a mean over ``realisations`` records): a run's in-sample score, whose spread the
        validation's more numerous seas estimate. Default: the realisations in
        ``values``.
    variance_scale : float
        Factor on s_c^2: the record-length ratio T_values / T_estimate when the
        estimate's records are of another length (the variance of a time mean over a
        record much longer than the signal's correlation time falls as 1/T).

    Returns
    -------
    numpy.ndarray
        (n_candidates,) standard errors; NaN where a group has a single realisation.
    """
    groups = np.asarray(groups)
    s2 = group_variances(values, groups) * float(variance_scale)
    n = np.array([np.sum(groups == g) for g in np.unique(groups)], dtype=float)
    if realisations is not None:
        n = np.full_like(n, float(realisations))
    w = check_weights(weights, s2.shape[1])
    if how == "mean":
        return np.sqrt((s2 / n) @ (w * w))
    if how == "worst":
        m = group_means(values, groups)
        m = np.where(w > 0, m, -np.inf)
        k = np.argmax(m, axis=1)
        rows = np.arange(len(k))
        return np.sqrt(s2[rows, k] / n[k])
    raise ValueError(f"aggregation {how!r}: choose mean or worst")


def fitted_actuators(layout):
    """The layout's fitted (active) actuators."""
    return tuple(a for a in layout.actuators if a.active)


def cavitating_actuators(layout):
    """The fitted actuators the cavitation objective counts: those with a leading-edge
    suction peak (``FoilModel.cavitates``: foils; transom flaps in ventilated flow do
    not count, SEAKEEPING_REFERENCE s5)."""
    return tuple(a for a in fitted_actuators(layout) if a.physics.cavitates)


def per_condition(metrics, layout, settings):
    """Per-condition objective and limit quantities, each (n_candidates, n_conditions).

    Returns a dict with keys ``sickness``, ``cavitation``, ``effort``, ``amp_limit``,
    ``rate_limit`` and, when chosen, ``cost`` (see the module docstring for definitions
    and units).
    """
    acts = fitted_actuators(layout)
    sick_key = "msi_pct" if settings.sickness == "msi" else "msdv_ms15"
    shape = np.shape(metrics[sick_key])
    out = {"sickness": np.asarray(metrics[sick_key], dtype=float)}
    if "cost" in settings.objectives:
        from .sizing import cost

        out["cost"] = cost(metrics, layout, settings.cost)
    if not acts:  # a bare hull: no actuator, no cavitation, no effort, no limits
        for k in ("cavitation", "effort", "amp_limit", "rate_limit"):
            out[k] = np.zeros(shape)
        return out
    cav_key = "frac_cavitating" if settings.cavitation == "fraction" else "cavitation_smooth"
    foils = cavitating_actuators(layout)
    if foils:
        cav = np.stack([metrics[f"{a.prefix}_{cav_key}"] for a in foils])
        out["cavitation"] = cav.max(axis=0) if settings.cavitation_combine == "max" else cav.mean(axis=0)
    else:
        out["cavitation"] = np.zeros(shape)
    # over the vessel's rate limit, not a candidate's sized one (the module doc, 3.)
    rate = np.stack([np.asarray(metrics[f"{a.prefix}_rate_rms_rad_s"]) / a.rate_max for a in acts])
    out["effort"] = rate.mean(axis=0)
    out["amp_limit"] = np.stack([metrics[f"{a.prefix}_frac_amp_limit"] for a in acts]).max(axis=0)
    out["rate_limit"] = np.stack([metrics[f"{a.prefix}_frac_rate_limit"] for a in acts]).max(axis=0)
    return out


def metrics_needed(layout, settings):
    """Names of the metrics that ``per_condition`` (so ``evaluate``) reads for ``layout``
    and ``settings``: the sickness metric and, per fitted actuator, its cavitation
    metric, RMS rate and time on the limits. The rest of the registry is diagnostics."""
    names = ["msi_pct" if settings.sickness == "msi" else "msdv_ms15"]
    cav_key = "frac_cavitating" if settings.cavitation == "fraction" else "cavitation_smooth"
    for a in fitted_actuators(layout):
        names += [f"{a.prefix}_{k}" for k in (cav_key, "rate_rms_rad_s", "frac_amp_limit",
                                               "frac_rate_limit")]
        if "cost" in settings.objectives:     # optiride.sizing.cost
            names += [f"{a.prefix}_{k}" for k in {
                "area": ("area_m2",),
                "hydraulic": ("area_m2", "lift_maxabs_kn", "rate_max_rad_s"),
                "drag": ("area_m2", "drag_power_mean_kw")}[settings.cost]]
    return tuple(names)


def evaluate(metrics, diverged, layout, settings, groups, weights=None):
    """Objectives and constraints for a population.

    metrics: dict name -> (n_candidates, n_conditions); diverged: bool (n_candidates,
    n_conditions); layout: the simulated closed loop (``BatchSimulator.layout``: which
    actuators are fitted, their rate limits); settings: ``ObjectiveSettings``; groups:
    (n_conditions,) int. Returns (F, G): float arrays (n_candidates, n_obj) and
    (n_candidates, 3), finite.
    """
    q = per_condition(metrics, layout, settings)
    how = settings.aggregation
    F = np.column_stack([aggregate(q[o], groups, how, weights) for o in settings.objectives])
    div = np.asarray(diverged, dtype=float)
    G = np.column_stack([div.mean(axis=1) if div.size else np.zeros(len(F)),
                         aggregate(q["amp_limit"], groups, how, weights)
                         - settings.max_amp_limit_frac,
                         aggregate(q["rate_limit"], groups, how, weights)
                         - settings.max_rate_limit_frac])
    # A diverged run has no meaningful objective; the simulator reports finite
    # placeholders, the constraint marks it infeasible.
    F = np.nan_to_num(F, nan=1e9, posinf=1e9, neginf=-1e9)
    G = np.nan_to_num(G, nan=1e9, posinf=1e9, neginf=-1e9)
    return F, G


def objective_standard_errors(metrics, layout, settings, groups, weights=None,
                              realisations=None, variance_scale=1.0):
    """The standard error of each objective of :func:`evaluate` [its unit].

    Parameters
    ----------
    metrics, layout, settings, groups, weights
        As :func:`evaluate`.
    realisations, variance_scale
        As :func:`standard_error`: the error of a score over ``realisations`` records
        per group (of another length: ``variance_scale``), with the spread read from
        ``metrics``.

    Returns
    -------
    numpy.ndarray
        (n_candidates, n_obj), in the order of ``settings.objectives``.
    """
    q = per_condition(metrics, layout, settings)
    return np.column_stack([standard_error(q[o], groups, settings.aggregation, weights,
                                           realisations, variance_scale)
                            for o in settings.objectives])


def aggregate_metrics(metrics, names, groups, how, weights=None):
    """Every diagnostic metric aggregated like the objectives: (n_candidates, len(names))."""
    cols = [aggregate(metrics[n], groups, how, weights) for n in names]
    return np.nan_to_num(np.column_stack(cols), nan=0.0, posinf=1e9, neginf=-1e9)
