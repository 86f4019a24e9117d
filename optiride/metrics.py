"""The metric registry: what a simulation reports, its unit, how it is reduced over the
scored record, and its finite value for a diverged run.

A metric reduces a per-step *quantity* of the closed loop. Quantities are named:

    out:<output>            a measured output (``optiride.layout.Output``)
    filt:<filter>           a filtered output (eq. 12's weighted acceleration)
    act:<actuator>:angle    the actuator's angle at the step [rad]
    act:<actuator>:step     its change over the step [rad]
    act:<actuator>:amp      the part of the step the amplitude limit cuts (below)
    act:<actuator>:rate     the part of the step the rate limit cuts
    act:<actuator>:lift     its lift [kN]
    act:<actuator>:dry      the part of the step it is out of the water
    act:<actuator>:cav      the part of the step it is wetted and -Cp,min > sigma
                            (cavitating)
    act:<actuator>:cav_smooth  the smooth cavitation indicator (0 when dry)
    act:<actuator>:aoa      its effective incidence [rad]
    act:<actuator>:stall    the part of the step |incidence| is past its stall angle (a
                            stall model)
    act:<actuator>:vent     the part of the step its lift fraction is below 1:
                            ventilating or out of the water (an emergence model)
    act:<actuator>:drag     its added resistance [kN] (``optiride.drag``: profile drag
                            over the wetted fraction plus induced drag of its lift)
    act:<actuator>:drag_power  that drag times the ship's speed [kW]
    act:<actuator>:area     its planform area [m^2] (constant over the record: the
                            candidate's own when it is a design variable)
    act:<actuator>:rate_max its rate limit [rad/s] (likewise)

The six condition quantities (amp, rate, dry, cav, stall, vent) are measured at their
threshold crossings, not by counting steps: each has a signed margin m (positive while
the condition holds: |step| - rate step, the unclamped angle's excess over its stop,
-submergence, min(submergence, -Cp,min - sigma), |incidence| - stall angle, 1 -
submergence / ramp depth), and its value at step k is the part of [t_(k-1), t_k] in
which the straight line between m_(k-1) and m_k is positive (``crossing_portion``: 1 or
0 when both have one sign, else the part up to or after the interpolated crossing). A
fraction's error then falls as dt^2 instead of dt (tests/test_crossing_fractions.py).

A strip surface (``optiride.strip_layout``: seed 001's wing, a roll-fin pair) has its own
quantities (``optiride.strip_layout.STRIP_QUANTITIES``): ``angle``, ``step`` (per pitch
column ``angle:<p>``, ``step:<p>`` under a local pitch law), ``angle_peak`` (largest
|pitch|), ``thrust``, ``drag`` (profile), ``net_thrust`` [N], ``pitch_power`` [W],
``rate``, ``amp``, ``stall`` (1 on the rate limit, the command beyond the stroke, a
strip past stall).

Reductions (``kind``), over the n steps of the scored record:

    mean      sum(q) / n                 rms       sqrt(sum(q^2) / n)
    mean_abs  sum(|q|) / n               rate_rms  sqrt(sum(q^2) / n) / dt
    fraction  sum(q) / n (q in [0, 1])   max_abs   max |q|
    msdv      sqrt(sum(q^2) dt)          (ISO 2631-1 motion sickness dose value)
    mean_freq sqrt(sum(a^2) / sum(v^2)), quantities (a, v): the mean frequency of a
              signal a = dv/dt [rad/s] (0 when v is identically 0)
    msi       MSI [%] (``optiride.comfort.msi_percent``) of two other metrics:
              (mean |a| [m/s^2], its frequency [rad/s])
    rms_max   the largest RMS of one or more quantities (the pitch of the strip of a
              twisting wing that moves most); rate_rms_max likewise over dt

The kernel keeps one running accumulator per distinct (op, quantity) that the metrics
need (``accumulators``); ``finalise`` turns them into metrics. The reference loop keeps
the quantities' histories and reduces them with numpy (``reduce_histories``): the two
share these definitions, not their arithmetic.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .comfort import msi_percent

KINDS = ("mean", "rms", "mean_abs", "rate_rms", "fraction", "max_abs", "msdv", "mean_freq",
         "msi", "rms_max", "rate_rms_max")
#: op per kind: what the kernel accumulates for each of the metric's quantities.
_OPS = {"mean": "sum", "rms": "sumsq", "mean_abs": "sumabs", "rate_rms": "sumsq",
        "fraction": "sum", "max_abs": "maxabs", "msdv": "sumsq", "mean_freq": "sumsq",
        "rms_max": "sumsq", "rate_rms_max": "sumsq"}
ACT_QUANTITIES = ("angle", "step", "amp", "rate", "lift", "dry", "cav", "cav_smooth", "aoa",
                  "stall", "vent", "drag", "drag_power", "area", "rate_max")


#: Added to the denominator of ``crossing_portion`` (two margins of exactly 0 give 0, not
#: 0/0); small enough to vanish in the rounding of any sum of margins above 1e-14 (the
#: models' margins are differences of O(1e-3-1) numbers), so that two positive margins
#: give exactly 1; large enough to be a normal float32 (the f32 kernel's).
CROSSING_FLOOR = 1.0e-30


def crossing_portion(m, m_prev):
    """The part of a step during which a linearly interpolated margin is positive.

    Parameters
    ----------
    m, m_prev : float or array
        The signed margin at the step's end and at its start (any unit; > 0 while the
        condition holds).

    Returns
    -------
    float or array
        1 when both are > 0, 0 when both are <= 0, else the part of the step on the
        positive side of the crossing of the straight line between them:
        (max(m, 0) + max(m_prev, 0)) / (|m| + |m_prev| + ``CROSSING_FLOOR``), in
        [0, 1]. The kernel (``optiride.kernel``) generates the same expression.
    """
    m, m_prev = np.asarray(m, dtype=float), np.asarray(m_prev, dtype=float)
    out = (np.where(m > 0.0, m, 0.0) + np.where(m_prev > 0.0, m_prev, 0.0)) \
        / (np.abs(m) + np.abs(m_prev) + CROSSING_FLOOR)
    return out if out.ndim else float(out)


def crossing_series(margin):
    """``crossing_portion`` over a record of margins, step by step.

    Parameters
    ----------
    margin : array_like
        The margin at every step of a record, transient included ([n], any unit).

    Returns
    -------
    numpy.ndarray
        [n]: step k's portion between margin[k - 1] and margin[k]; the first step's
        from a margin of 0 before it (the kernel's buffer starts at 0): 1 or 0 by the
        sign of margin[0].
    """
    m = np.asarray(margin, dtype=float)
    prev = np.concatenate(([0.0], m[:-1]))
    return crossing_portion(m, prev)


@dataclass(frozen=True)
class Metric:
    """name (with its unit's token, e.g. ``msi_pct``); unit; kind (see the module doc);
    quantities: the quantity names it reduces (two for mean_freq; for msi the two
    metric names); penalty: its value for a diverged run; actuator: the actuator it
    describes (its value is 0 when that actuator is an inactive placeholder)."""

    name: str
    unit: str
    kind: str
    quantities: tuple
    penalty: float
    actuator: str | None = None

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"metric {self.name}: kind {self.kind!r} is not one of {KINDS}")
        need = 2 if self.kind in ("mean_freq", "msi") else 1
        if self.kind in ("rms_max", "rate_rms_max"):
            need = max(1, len(self.quantities))
        if len(self.quantities) != need:
            raise ValueError(f"metric {self.name}: {self.kind} takes {need} quantities")

    def accumulators(self):
        if self.kind == "msi":
            return ()
        return tuple((_OPS[self.kind], q) for q in self.quantities)


def accumulators(metrics):
    """The distinct (op, quantity) accumulators that ``metrics`` need, in first-use order."""
    seen = []
    for m in metrics:
        for a in m.accumulators():
            if a not in seen:
                seen.append(a)
    return tuple(seen)


def needed(metrics, names):
    """The metrics of the registry ``metrics`` that computing ``names`` takes: those
    metrics and, for a derived one (MSI), the metrics it is computed from; in registry
    order. ``ValueError`` names a metric the registry does not have. A layout built with
    this subset gets a kernel that accumulates only what these metrics reduce
    (``optiride.kernel``: the search mode of ``optiride.simulate.BatchSimulator``)."""
    by_name = {m.name: m for m in metrics}
    want, todo = set(), list(names)
    while todo:
        name = todo.pop()
        if name in want:
            continue
        if name not in by_name:
            raise ValueError(f"metric {name!r}: not in the registry "
                             f"({', '.join(by_name)})")
        want.add(name)
        if by_name[name].kind == "msi":
            todo.extend(by_name[name].quantities)
    return tuple(m for m in metrics if m.name in want)


def finalise(metrics, acc, index, n_record, dt, inactive=()):
    """Accumulators ``acc[n, n_acc]`` (columns ``index``: (op, quantity) -> column) ->
    {metric name: [n]} over a record of ``n_record`` steps of ``dt`` [s]; metrics of the
    actuators named in ``inactive`` are 0."""
    n = float(n_record)
    out = {}
    for m in metrics:
        if m.kind == "msi":
            continue
        cols = [acc[:, index[a]] for a in m.accumulators()]
        s = cols[0]
        if m.kind in ("mean", "mean_abs", "fraction"):
            v = s / n
        elif m.kind == "rms":
            v = np.sqrt(s / n)
        elif m.kind == "rate_rms":
            v = np.sqrt(s / n) / dt
        elif m.kind == "max_abs":
            v = s.copy()
        elif m.kind in ("rms_max", "rate_rms_max"):
            v = np.sqrt(np.max(np.stack(cols), axis=0) / n) / (dt if m.kind == "rate_rms_max" else 1.0)
        elif m.kind == "msdv":
            v = np.sqrt(s * dt)
        else:  # mean_freq
            v2 = cols[1]
            with np.errstate(invalid="ignore", divide="ignore"):
                v = np.where(v2 > 0, np.sqrt(s / np.where(v2 > 0, v2, 1.0)), 0.0)
        out[m.name] = np.zeros_like(v) if m.actuator in inactive else v
    return _with_derived(metrics, out)


def reduce_histories(metrics, quantity, dt, inactive=()):
    """The same metrics from the scored record's per-step quantities
    (``quantity(name) -> [n]`` array), reduced with numpy: the reference's reading."""
    out = {}
    for m in metrics:
        if m.kind == "msi":
            continue
        if m.actuator in inactive:
            out[m.name] = 0.0
            continue
        q = np.asarray(quantity(m.quantities[0]), dtype=float)
        if m.kind in ("rms_max", "rate_rms_max"):
            qs = [np.asarray(quantity(x), dtype=float) for x in m.quantities]
            v = max(np.sqrt(np.mean(x ** 2)) for x in qs) / (dt if m.kind == "rate_rms_max" else 1.0)
        elif m.kind in ("mean", "fraction"):
            v = np.mean(q)
        elif m.kind == "mean_abs":
            v = np.mean(np.abs(q))
        elif m.kind == "rms":
            v = np.sqrt(np.mean(q ** 2))
        elif m.kind == "rate_rms":
            v = np.sqrt(np.mean((q / dt) ** 2))
        elif m.kind == "max_abs":
            v = np.max(np.abs(q))
        elif m.kind == "msdv":
            v = np.sqrt(np.sum(q ** 2) * dt)
        else:
            vel = np.asarray(quantity(m.quantities[1]), dtype=float)
            v = np.sqrt(np.mean(q ** 2) / np.mean(vel ** 2)) if np.mean(vel ** 2) > 0 else 0.0
        out[m.name] = float(v)
    return _with_derived(metrics, out)


def _with_derived(metrics, out):
    for m in metrics:
        if m.kind == "msi":
            a, w = (out[q] for q in m.quantities)
            out[m.name] = msi_percent(a, np.maximum(w, 1e-6))
            if np.ndim(out[m.name]) == 0:
                out[m.name] = float(out[m.name])
    return {m.name: out[m.name] for m in metrics}


# -- the standard sets -------------------------------------------------------------
def actuator_metrics(actuator):
    """Every actuator's metrics: angle mean and RMS, rate RMS, time on the amplitude
    and rate limits, lift RMS, time emerged, time cavitating and its smooth variant
    (0 for an actuator that does not cavitate, ``FoilModel.cavitates``); for a foil or a
    fin also its effective incidence's mean, RMS and largest value; the time stalled (0
    without a stall model: linear lift) and the time ventilating (lift fraction below 1,
    out of the water included; without an emergence model, the time out of the
    water); its largest lift, mean added resistance and drag power (``optiride.drag``),
    and its size (area, rate limit: the candidate's own when they are design
    variables, ``optiride.layout.DesignVariable``)."""
    a, p = actuator.name, actuator.prefix

    def q(s):
        return (f"act:{a}:{s}",)

    rows = [("angle_mean_rad", "rad", "mean", q("angle"), 1.0e3),
            ("angle_rms_rad", "rad", "rms", q("angle"), 1.0e3),
            ("rate_rms_rad_s", "rad/s", "rate_rms", q("step"), 1.0e3),
            ("frac_amp_limit", "-", "fraction", q("amp"), 1.0),
            ("frac_rate_limit", "-", "fraction", q("rate"), 1.0),
            ("lift_rms_kn", "kN", "rms", q("lift"), 1.0e3),
            ("frac_emerged", "-", "fraction", q("dry"), 1.0),
            ("frac_cavitating", "-", "fraction", q("cav"), 1.0),
            ("cavitation_smooth", "-", "mean", q("cav_smooth"), 1.0)]
    if actuator.kind in ("foil", "fin"):
        rows += [("aoa_mean_rad", "rad", "mean", q("aoa"), 1.0e3),
                 ("aoa_rms_rad", "rad", "rms", q("aoa"), 1.0e3),
                 ("aoa_maxabs_rad", "rad", "max_abs", q("aoa"), 1.0e3)]
    rows += [("frac_stalled", "-", "fraction", q("stall"), 1.0),
             ("frac_ventilated", "-", "fraction", q("vent"), 1.0),
             ("lift_maxabs_kn", "kN", "max_abs", q("lift"), 1.0e5),
             ("drag_mean_kn", "kN", "mean", q("drag"), 1.0e5),
             ("drag_power_mean_kw", "kW", "mean", q("drag_power"), 1.0e7),
             ("area_m2", "m^2", "max_abs", q("area"), 1.0e3),
             ("rate_max_rad_s", "rad/s", "max_abs", q("rate_max"), 1.0e3)]
    return tuple(Metric(f"{p}_{name}", unit, kind, qs, pen, actuator=a)
                 for name, unit, kind, qs, pen in rows)


def comfort_metrics(output="wva", velocity="wva_velocity", weighted="weighted_wva",
                    prefix="wva"):
    """The vertical-acceleration metrics of a WVA point: mean |a|, RMS, mean frequency
    (from the vertical velocity there), MSI [%] and MSDV (of the eq. 12 weighted a)."""
    a = f"out:{output}"
    return (Metric(f"{prefix}_mean_abs_ms2", "m/s^2", "mean_abs", (a,), 1.0e3),
            Metric(f"{prefix}_rms_ms2", "m/s^2", "rms", (a,), 1.0e3),
            Metric(f"{prefix}_freq_rad_s", "rad/s", "mean_freq", (a, f"out:{velocity}"), 1.0e3),
            Metric("msi_pct", "%", "msi", (f"{prefix}_mean_abs_ms2", f"{prefix}_freq_rad_s"), 100.0),
            Metric("msdv_ms15", "m/s^1.5", "msdv", (f"filt:{weighted}",), 1.0e3))


def signal_metrics(output, unit, token):
    """Mean |y|, RMS and largest |y| of an output (a roll angle, a rate) [unit]."""
    q = (f"out:{output}",)
    return (Metric(f"{output}_mean_abs_{token}", unit, "mean_abs", q, 1.0e3),
            Metric(f"{output}_rms_{token}", unit, "rms", q, 1.0e3),
            Metric(f"{output}_maxabs_{token}", unit, "max_abs", q, 1.0e3))


def strip_metrics(surface, roll="roll", sway="sway", lat_acc="lat_acc"):
    """The metrics of a strip surface's loop (``optiride.strip_layout.StripSurface``:
    seed 001's wing, a roll-fin pair; the roll problem's): RMS roll [rad], sway [m], lateral
    acceleration [m/s^2] (outputs ``roll``, ``sway``, ``lat_acc``); the surface's mean
    thrust, profile drag and net thrust [N], mean pitching power [W], largest |pitch|,
    RMS pitch [rad] and pitch rate [rad/s] (of the strip that moves most under a local
    pitch law), time over the rate limit, on the stroke (command beyond it) and stalled
    (any strip). Penalties: finite values worse than any converged run."""
    a = surface.name
    pre = f"act:{a}:"
    if surface.local_pitch:
        ang = tuple(f"{pre}angle:{p}" for p in range(surface.n_pitch))
        stp = tuple(f"{pre}step:{p}" for p in range(surface.n_pitch))
        rms, rate_rms = "rms_max", "rate_rms_max"
    else:
        ang, stp, rms, rate_rms = (pre + "angle",), (pre + "step",), "rms", "rate_rms"
    return (Metric("roll_rms_rad", "rad", "rms", (f"out:{roll}",), 1.0),
            Metric("sway_rms_m", "m", "rms", (f"out:{sway}",), 10.0),
            Metric("lat_acc_rms_ms2", "m/s^2", "rms", (f"out:{lat_acc}",), 10.0),
            Metric("thrust_mean_n", "N", "mean", (pre + "thrust",), -1e5, actuator=a),
            Metric("drag_mean_n", "N", "mean", (pre + "drag",), 1e5, actuator=a),
            Metric("net_thrust_mean_n", "N", "mean", (pre + "net_thrust",), -1e5, actuator=a),
            Metric("pitch_power_mean_w", "W", "mean", (pre + "pitch_power",), 1e6, actuator=a),
            Metric("pitch_max_abs_rad", "rad", "max_abs", (pre + "angle_peak",), 1.0, actuator=a),
            Metric("pitch_rms_rad", "rad", rms, ang, 1.0, actuator=a),
            Metric("pitch_rate_rms_rad_s", "rad/s", rate_rms, stp, 10.0, actuator=a),
            Metric("rate_over_frac", "-", "fraction", (pre + "rate",), 1.0, actuator=a),
            Metric("angle_sat_frac", "-", "fraction", (pre + "amp",), 1.0, actuator=a),
            Metric("stall_frac", "-", "fraction", (pre + "stall",), 1.0, actuator=a))


__all__ = ["ACT_QUANTITIES", "CROSSING_FLOOR", "KINDS", "Metric", "accumulators",
           "actuator_metrics", "comfort_metrics", "crossing_portion", "crossing_series", "finalise", "needed", "reduce_histories", "signal_metrics",
           "strip_metrics"]
