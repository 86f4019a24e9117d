"""The batch simulator: conditions + a population of gains -> metrics.

Axes, everywhere in optiride: candidates first, conditions second, time last.

    gains                 [n_candidates, 7]        columns GAIN_COLUMNS
    result.metrics[name]  [n_candidates, n_conditions]   units in the name (METRIC_UNITS)
    result.diverged       [n_candidates, n_conditions]   bool
    result.histories[i][c]  {signal: [n_steps]} for requested candidate i, condition c

Usage::

    sim = BatchSimulator(default_vessel(), [SeaCondition(40, 5, seed=s) for s in range(3)])
    res = sim.run(gains)                       # one call for the whole population
    res.metrics["msi_pct"].mean(axis=1)        # mean over the three seas

The open-loop part of each condition (wave forces, wave elevation at each foil, the
discretised plant) is prepared once in the constructor and shared by every candidate
and every later ``run`` (common random numbers). Diverged runs never surface as NaN:
their metrics take the documented finite penalties of ``DIVERGED_PENALTY``.
"""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass, field

import numba
import numpy as np
from scipy.linalg import cdf2rdf

from . import kernel
from .comfort import msi_percent
from .conditions import PreparedCondition, SeaCondition, prepare_condition
from .actuators import servo_factor
from .controllers import GAIN_COLUMNS, PIDStructure, validate_gains

#: Default time step [s]: halving it changes no metric by more than 1 %
#: (tests/test_core_convergence.py; at 0.05 s a rate-limit fraction moves by 0.013 and
#: the largest T-foil incidence by 1.7 %).
DEFAULT_DT = 0.025

METRIC_UNITS = {
    "wva_mean_abs_ms2": "m/s^2", "wva_rms_ms2": "m/s^2", "wva_freq_rad_s": "rad/s",
    "msi_pct": "%", "msdv_ms15": "m/s^1.5",
    "tf_angle_mean_rad": "rad", "tf_angle_rms_rad": "rad", "tf_rate_rms_rad_s": "rad/s",
    "tf_frac_amp_limit": "-", "tf_frac_rate_limit": "-", "tf_lift_rms_kn": "kN",
    "tf_frac_emerged": "-", "tf_frac_cavitating": "-", "tf_cavitation_smooth": "-",
    "tf_aoa_mean_rad": "rad", "tf_aoa_rms_rad": "rad", "tf_aoa_maxabs_rad": "rad",
    "fl_angle_mean_rad": "rad", "fl_angle_rms_rad": "rad", "fl_rate_rms_rad_s": "rad/s",
    "fl_frac_amp_limit": "-", "fl_frac_rate_limit": "-", "fl_lift_rms_kn": "kN",
    "fl_frac_emerged": "-", "fl_frac_cavitating": "-", "fl_cavitation_smooth": "-",
}
METRICS = tuple(METRIC_UNITS)

#: Finite values reported for a diverged run (its ``diverged`` flag is set as well):
#: every acceleration and angle metric 1e3 (far beyond any physical run), MSI 100 %,
#: fractions 1.
DIVERGED_PENALTY = {name: (100.0 if name == "msi_pct" else
                           1.0 if ("frac" in name or "cavitation" in name) else 1.0e3)
                    for name in METRICS}


@dataclass(frozen=True)
class SimulationResult:
    """metrics: name -> [n_candidates, n_conditions]; diverged: bool, same shape;
    histories: candidate index -> list over conditions of {signal: [n_steps]} (with
    ``t_s``, time from the start of the scored record [s]); conditions: the
    SeaConditions; approximations: every approximation the model had to make."""

    metrics: dict
    diverged: np.ndarray
    conditions: tuple
    approximations: tuple
    histories: dict = field(default_factory=dict)

    @property
    def n_candidates(self):
        return self.diverged.shape[0]


def _foil_table(p):
    rows = []
    for f in (p.tfoil, p.flaps):
        rows.append([1.0 if f.present else 0.0, f.lift_gain, f.x, f.depth, f.angle_min,
                     f.angle_max, f.rate_max, 1.0 if f.flow_terms else 0.0, f.sign, *f.cpmin,
                     servo_factor(f.servo_time, p.dt)])
    return np.array(rows, dtype=float)


def finalise(acc, prepared):
    """Kernel accumulators [n, N_ACC] -> metrics dict of [n] arrays."""
    p = prepared
    n = float(p.n_record)
    dt = p.dt
    a = acc
    m = {}
    m["wva_mean_abs_ms2"] = a[:, kernel.A_ABS] / n
    ms = a[:, kernel.A_SQ] / n
    m["wva_rms_ms2"] = np.sqrt(ms)
    # mean frequency sqrt(E[a^2] / E[v^2]), v the vertical velocity at the WVA point
    vel2 = a[:, kernel.A_VEL2]
    with np.errstate(invalid="ignore", divide="ignore"):
        m["wva_freq_rad_s"] = np.where(vel2 > 0, np.sqrt(a[:, kernel.A_SQ] / np.where(vel2 > 0, vel2, 1.0)), 0.0)
    m["msdv_ms15"] = np.sqrt(a[:, kernel.A_AW2] * dt)
    for pre, base, foil in (("tf", kernel.A_TF, p.tfoil), ("fl", kernel.A_FL, p.flaps)):
        m[f"{pre}_angle_mean_rad"] = a[:, base] / n
        m[f"{pre}_angle_rms_rad"] = np.sqrt(a[:, base + 1] / n)
        m[f"{pre}_rate_rms_rad_s"] = np.sqrt(a[:, base + 2] / n) / dt   # sums of (angle step)^2
        m[f"{pre}_frac_amp_limit"] = a[:, base + 3] / n
        m[f"{pre}_frac_rate_limit"] = a[:, base + 4] / n
        m[f"{pre}_lift_rms_kn"] = np.sqrt(a[:, base + 5] / n)
        m[f"{pre}_frac_emerged"] = a[:, base + 6] / n
        m[f"{pre}_frac_cavitating"] = a[:, base + 7] / n
        m[f"{pre}_cavitation_smooth"] = a[:, base + 8] / n
        if not foil.present:
            for k in list(m):
                if k.startswith(pre + "_"):
                    m[k] = np.zeros_like(m[k])
    m["tf_aoa_mean_rad"] = a[:, kernel.A_TF + 9] / n
    m["tf_aoa_rms_rad"] = np.sqrt(a[:, kernel.A_TF + 10] / n)
    m["tf_aoa_maxabs_rad"] = a[:, kernel.A_TF + 11].copy()
    if not p.tfoil.present:
        for k in ("tf_aoa_mean_rad", "tf_aoa_rms_rad", "tf_aoa_maxabs_rad"):
            m[k] = np.zeros_like(m[k])
    m["msi_pct"] = msi_percent(m["wva_mean_abs_ms2"], np.maximum(m["wva_freq_rad_s"], 1e-6))
    return {k: m[k] for k in METRICS}


def modal_filter(ad, bd, c):
    """Similarity transform of a discrete filter to real block-diagonal (modal) form,
    three 2x2 diagonal blocks (eq. 12 has one complex pole pair and four real poles,
    taken in pairs): the kernel's fast form. The output sequence is the same up to
    rounding."""
    w, v = np.linalg.eig(ad)
    order = np.argsort(-np.abs(w.imag) + 1e-9 * np.arange(len(w)))  # keep pairs together
    w, v = w[order], v[:, order]
    _, vr = cdf2rdf(w, v)
    t_inv = np.linalg.inv(vr)
    am = t_inv @ ad @ vr
    blocks = np.zeros_like(am)
    for i in range(0, am.shape[0], 2):
        blocks[i:i + 2, i:i + 2] = am[i:i + 2, i:i + 2]
    if am.shape != (6, 6) or np.abs(am - blocks).max() > 1e-12 * np.abs(am).max():
        raise ValueError("sickness filter: its modal form is not block-diagonal in 2x2 blocks")
    return np.ascontiguousarray(blocks), t_inv @ bd, c @ vr


def run_kernel(prepared, gains, pid=PIDStructure(), record=False):
    """Run the compiled kernel on one prepared condition.

    Returns (acc [n, N_ACC], diverged [n], hist [n_signals, n_steps, n] or None).
    The number of threads is numba's current setting (``numba.set_num_threads``)."""
    p = prepared
    n = gains.shape[0]
    n_pad = -(-n // kernel.CHUNK) * kernel.CHUNK     # whole chunks; padding rows are zeros
    padded = np.zeros((n_pad, gains.shape[1]))
    padded[:n] = gains
    acc = np.zeros((n_pad, kernel.N_ACC))
    div = np.zeros(n_pad, dtype=np.bool_)
    hist = np.zeros((len(kernel.HIST_SIGNALS), p.n_steps, n_pad) if record else (1, 1, 1))
    sad, sbd, sc = modal_filter(p.sick_ad, p.sick_bd, p.sick_c)
    fn = kernel.get_kernel(record, p.tfoil.flow_terms, p.flaps.flow_terms)
    fn(padded, p.ad, p.bd, p.c_wva, p.d_wva, p.force_out, p.force_mid, p.tfoil.eta, p.flaps.eta,
       _foil_table(p), sad, sbd, sc, float(p.sick_d), p.dt, p.speed, p.wva_x, p.n_transient,
       pid.derivative_filter_s, pid.tracking_time_s, acc, div, hist)
    return acc[:n], div[:n], (hist[:, :, :n] if record else None)


def evaluate_chunk(prepared_list, gains, pid=PIDStructure()):
    """Metrics of one chunk of the population over every prepared condition:
    (metrics {name: [n, n_conditions]}, diverged [n, n_conditions]). This is the unit of
    work that the parallel back-ends ship to workers."""
    n = gains.shape[0]
    nc = len(prepared_list)
    metrics = {k: np.empty((n, nc)) for k in METRICS}
    diverged = np.zeros((n, nc), dtype=bool)
    for ci, p in enumerate(prepared_list):
        acc, div, _ = run_kernel(p, gains, pid)
        fin = finalise(acc, p)
        for k in METRICS:
            v = fin[k]
            v = np.where(div | ~np.isfinite(v), DIVERGED_PENALTY[k], v)
            metrics[k][:, ci] = v
        diverged[:, ci] = div
    return metrics, diverged


class BatchSimulator:
    """Prepare conditions once; evaluate populations of gains against them.

    vessel: a :class:`optiride.vessel.Vessel`; conditions: SeaConditions (or one);
    dt: time step [s]; pid: the PID structure (derivative filter, anti-windup).
    """

    def __init__(self, vessel, conditions, dt=DEFAULT_DT, pid=PIDStructure()):
        if isinstance(conditions, (SeaCondition, PreparedCondition)):
            conditions = [conditions]
        conditions = list(conditions)
        if not conditions:
            raise ValueError("conditions: at least one SeaCondition is needed")
        for i, c in enumerate(conditions):
            if not isinstance(c, SeaCondition):
                raise ValueError(f"conditions[{i}] must be a SeaCondition, got {type(c).__name__}")
        if isinstance(dt, bool) or not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
        self.vessel = vessel
        self.dt = float(dt)
        self.pid = pid
        self.conditions = tuple(conditions)
        self.prepared = tuple(prepare_condition(vessel, c, self.dt) for c in conditions)
        approx = []
        for p in self.prepared:
            for a in p.approximations:
                if a not in approx:
                    approx.append(a)
        self.approximations = tuple(approx)

    def run(self, gains, histories=None, n_jobs=1, backend=None):
        """Evaluate a population.

        gains: [n_candidates, 7] (``GAIN_COLUMNS``); histories: candidate indices whose
        time histories to return; n_jobs: threads of the compiled kernel (-1: all
        cores); backend: an ``optiride.parallel`` back-end (processes, dask) to use
        instead of this process's threads. Results do not depend on either.
        """
        g = validate_gains(gains)
        with numba_threads(n_jobs):
            if backend is None:
                metrics, diverged = evaluate_chunk(self.prepared, g, self.pid)
            else:
                metrics, diverged = backend.evaluate(self.prepared, g, self.pid)
            hist = self._histories(g, histories) if histories is not None else {}
        return SimulationResult(metrics, diverged, self.conditions, self.approximations, hist)

    def _histories(self, g, idx):
        idx = [int(i) for i in np.atleast_1d(idx)]
        for i in idx:
            if not 0 <= i < g.shape[0]:
                raise ValueError(f"histories: candidate index {i} outside 0..{g.shape[0] - 1}")
        out = {i: [] for i in idx}
        if not idx:
            return out
        sub = np.ascontiguousarray(g[idx])
        for p in self.prepared:
            _, _, hist = run_kernel(p, sub, self.pid, record=True)
            t = (np.arange(p.n_steps) - p.n_transient) * p.dt
            for col, i in enumerate(idx):
                rec = {"t_s": t, "eta_cog_m": p.eta_cog.copy()}
                for s, name in enumerate(kernel.HIST_SIGNALS):
                    rec[name] = hist[s, :, col].copy()
                out[i].append(rec)
        return out


@contextlib.contextmanager
def numba_threads(n_jobs):
    """Run the enclosed kernels on ``n_jobs`` numba threads (-1: all), then restore."""
    previous = numba.get_num_threads()
    numba.set_num_threads(_threads(n_jobs))
    try:
        yield
    finally:
        numba.set_num_threads(previous)


def _threads(n_jobs):
    cores = numba.config.NUMBA_NUM_THREADS
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, (int, np.integer)) or n_jobs == 0:
        raise ValueError(f"n_jobs must be a non-zero integer (-1 for all cores), got {n_jobs!r}")
    if n_jobs < 0:
        return max(1, cores + 1 + int(n_jobs))
    return min(int(n_jobs), cores)


def simulate(vessel, gains, conditions, dt=DEFAULT_DT, histories=None, n_jobs=1,
             pid=PIDStructure()):
    """One-shot convenience: ``BatchSimulator(vessel, conditions, dt, pid).run(...)``."""
    return BatchSimulator(vessel, conditions, dt, pid).run(gains, histories, n_jobs)


__all__ = ["BatchSimulator", "SimulationResult", "simulate", "GAIN_COLUMNS", "METRICS",
           "METRIC_UNITS", "DIVERGED_PENALTY", "DEFAULT_DT"]
