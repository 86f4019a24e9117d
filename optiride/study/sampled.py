"""The chosen controller as a PLC runs it, re-simulated: sampled at the PLC's own rate,
its command held between samples, optionally with sensor noise and a sensor delay.

The compiled kernel (``optiride.kernel``) runs every controller at each simulation
step dt. A PLC samples its sensors every Ts = 1 / rate (rate <= 1 / dt), runs the
controller of ``optiride.study.plc_reference`` (the very equations the PLC export
writes, at Ts: derivative filter, back-calculation anti-windup on its own model of the
actuator) and holds its command until the next sample (zero-order hold). The physical
actuator (servo lag, rate and amplitude limits, ``optiride.actuators.actuator_update``)
and the hull keep moving at dt under the held command. Sample instants fall on the
simulation grid: the controller runs at step k when floor(k dt rate) increases (every
m-th step when Ts = m dt).

The loop here is plain Python, one candidate at a time, with the structure of the
plain reference loop (``optiride.reference``: steps 1-3 and 5 are the same physics,
read from the same layout); only step 4, the controllers, differs. At rate = 1 / dt,
no noise and no delay it equals the reference, and so the kernel, to rounding
(tests/test_study_sampled.py).

Sensor imperfections (both on what the controller reads only; the metrics are of the
true motion):

* noise: Gaussian white noise of standard deviation ``noise_std[output]`` in that
  output's unit (the WVA: m/s^2) added to every sample, from a generator seeded by
  ``noise_seed`` and the condition's index (reproducible);
* delay: the sample taken at t reads the output at t - delay_s (0 before the start),
  the delay rounded to whole simulation steps (the effective delay is reported).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from optiride import actuators as act
from optiride.foil_terms import STALL
from optiride.reference import (_ACT_KEYS, _affine, _metrics_from_histories,
                                actuator_state, measure, sum_left)
from optiride.statespace import discretise_siso
from optiride.statespace import TransferFunction

from . import plc_reference
from .plc import actuator_params

#: Samples closer than this fraction of dt to a step count as on it.
_GRID_TOL = 1e-9
#: Sensor delay [s] above which a warning says it is odd: encounter periods of the
#: seeds' seas are 3-10 s and a PLC reads its sensors within milliseconds.
DELAY_WARN_S = 1.0


@dataclasses.dataclass(frozen=True)
class Sampling:
    """How the PLC samples: rate_hz [Hz] (at most 1 / dt); noise_std: {output name:
    standard deviation in that output's unit}; delay_s [s] (>= 0); noise_seed."""

    rate_hz: float
    noise_std: dict = dataclasses.field(default_factory=dict)
    delay_s: float = 0.0
    noise_seed: int = 0

    def __post_init__(self):
        r = self.rate_hz
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not math.isfinite(r) \
                or r <= 0:
            raise ValueError(f"sample rate must be a positive number of Hz, got {r!r}")
        d = self.delay_s
        if isinstance(d, bool) or not isinstance(d, (int, float)) or not math.isfinite(d) \
                or d < 0:
            raise ValueError(f"sensor delay must be a number of seconds >= 0, got {d!r}")
        for name, std in dict(self.noise_std).items():
            if isinstance(std, bool) or not isinstance(std, (int, float)) \
                    or not math.isfinite(std) or std < 0:
                raise ValueError(f"sensor noise {name}: the standard deviation must be a "
                                 f"number >= 0, got {std!r}")

    def check(self, layout, dt, record_s=None):
        """``ValueError`` (naming the valid choices) for a rate above 1 / dt, noise on
        an output the layout does not have, or a sensor delay as long as the simulated
        record ``record_s`` [s] (the controller would never act on it); a delay above
        ``DELAY_WARN_S`` is warned about."""
        if record_s is not None and self.delay_s >= record_s:
            raise ValueError(f"--sensor-delay-s {self.delay_s:g} s is not shorter than the "
                             f"simulated record ({record_s:g} s with its transient): the "
                             f"controller would never see a measurement")
        if self.delay_s > DELAY_WARN_S:
            from optiride.plausibility import warn

            warn(f"--sensor-delay-s {self.delay_s:g} s is above {DELAY_WARN_S:g} s: a ride "
                 f"control loop's sensors are read within milliseconds, and waves meet "
                 f"the ship every few seconds")
        if self.rate_hz > 1.0 / dt * (1.0 + _GRID_TOL):
            raise ValueError(f"sample rate {self.rate_hz:g} Hz is above the simulation's "
                             f"{1.0 / dt:g} Hz (dt {dt:g} s): choose at most {1.0 / dt:g} Hz")
        names = [o.name for o in layout.outputs]
        for name in self.noise_std:
            if name not in names:
                raise ValueError(f"sensor noise on {name!r}: the loop's outputs are "
                                 f"{', '.join(names)}")

    def delay_steps(self, dt):
        return int(round(self.delay_s / dt))

    def sample_time(self, dt):
        """Ts [s]: m dt exactly when the rate divides the simulation's, else 1 / rate."""
        m = 1.0 / (self.rate_hz * dt)
        return round(m) * dt if abs(m - round(m)) < _GRID_TOL * max(1.0, m) else 1.0 / self.rate_hz


def sample_steps(n_steps, dt, rate_hz):
    """Bool (n_steps,): the simulation steps at which the controller runs."""
    k = np.arange(n_steps)
    j = np.floor(k * dt * rate_hz + _GRID_TOL)
    out = np.empty(n_steps, dtype=bool)
    out[0] = True
    out[1:] = j[1:] > j[:-1]
    return out


def simulate_sampled(loop, gains_row, sampling, condition_index=0):
    """One candidate on a prepared loop (``optiride.loop.PreparedLoop``) with its
    controllers sampled as ``sampling`` says; returns (metrics dict or None if
    diverged, diverged, histories) as ``optiride.reference.simulate_one``.

    gains_row: the layout's gains in ``layout.gain_names`` order."""
    L = loop.layout
    dt = loop.dt
    sampling.check(L, dt)
    ts = sampling.sample_time(dt)
    gains = dict(zip(L.gain_names, (float(g) for g in gains_row)))
    params = actuator_params(L, gains, 1.0 / ts, sample_time_s=ts, fitted_only=False)
    acts = L.actuators
    plcs = [plc_reference.ActuatorLoop(params[a.name]) for a in acts]
    ad = [list(r) for r in loop.ad]
    bd = [list(r) for r in loop.bd]
    outs = L.outputs
    out_index = {o.name: i for i, o in enumerate(outs)}
    out_rows = [list(o.c) + list(o.d) for o in outs]
    filt = [discretise_siso(TransferFunction(tuple(f.num), tuple(f.den)), dt) for f in L.filters]
    f_in = [[o.name for o in outs].index(f.input) for f in L.filters]
    reads = [[out_index[n] for n in params[a.name]["inputs"]] for a in acts]
    noise = [float(sampling.noise_std.get(o.name, 0.0)) for o in outs]
    rng = np.random.default_rng([int(sampling.noise_seed), int(condition_index)])
    delay = sampling.delay_steps(dt)
    n = loop.n_steps
    on_sample = sample_steps(n, dt, sampling.rate_hz)

    x = [0.0] * L.plant.n_states
    z = [np.zeros(fd[0].shape[0]) for fd in filt]
    angle = [p.angle for p in plcs]
    command = list(angle)
    lag = [act.servo_factor(a.servo_time, dt) for a in acts]
    y_past = np.zeros((n, len(outs)))
    hist = {o.name: np.zeros(n) for o in outs}
    hist.update({f.name: np.zeros(n) for f in L.filters})
    hist.update({f"{a.prefix}_{q}": np.zeros(n) for a in acts for q in _ACT_KEYS})
    for k in range(n):
        # 1. actuators at t_k (as optiride.reference: emergence, stall, orbital flow)
        h, aoa, lift, frac, hs, cavf = actuator_state(loop, k, x, angle, acts, loop.lift_gains)
        # 2-3. outputs and filters (as optiride.reference)
        y = measure(loop, k, x, acts, lift, out_rows, filt, f_in, z, hist)
        if y is None:
            return None, True, hist
        y_past[k] = y
        # 4. the PLC at its samples (delayed, noisy reading; command held between), the
        #    physical actuator every step under the held command
        if on_sample[k]:
            seen = y_past[k - delay] if k >= delay else np.zeros(len(outs))
            seen = [float(v) + (rng.normal(0.0, s) if s > 0.0 else 0.0)
                    for v, s in zip(seen, noise)]
            for ai in range(len(acts)):
                command[ai] = plcs[ai].step([seen[i] for i in reads[ai]])[0]
        mid = []
        for ai, a in enumerate(acts):
            new, rate_active, amp_active = act.actuator_update(
                angle[ai], command[ai], a.rate_max, a.angle_min, a.angle_max, dt, lag[ai])
            margins = act.actuator_margins(angle[ai], command[ai], a.rate_max, a.angle_min,
                                           a.angle_max, dt, lag[ai])
            ramp = aoa[ai] + 0.5 * (new - angle[ai])
            mid.append(loop.lift_gains[ai] * STALL.lift_curve(a, ramp) * frac[ai] * cavf[ai])
            for q, v in zip(_ACT_KEYS, (angle[ai], new, h[ai], aoa[ai], lift[ai], rate_active,
                                         amp_active, frac[ai], STALL.lift_curve(a, aoa[ai]),
                                         hs[ai], cavf[ai]) + margins):
                hist[f"{a.prefix}_{q}"][k] = v
            angle[ai] = new
        # 5. plant: one ZOH step, wave force at mid-step, actuator force averaged
        u = [loop.force_mid[k, d] + sum_left([a.force[d] * mid[ai] for ai, a in enumerate(acts)])
             for d in range(L.plant.n_dof)]
        x = [_affine(ad[i] + bd[i], x + u) for i in range(L.plant.n_states)]
    return _metrics_from_histories(loop, hist), False, hist


@dataclasses.dataclass(frozen=True)
class SampledResult:
    """The batch simulator's result shape for one candidate (``problem.score`` reads
    ``metrics`` {name: (1, n_conditions)} and ``diverged`` (1, n_conditions))."""

    metrics: dict
    diverged: np.ndarray


def simulate_problem(problem, gains, sampling):
    """The sampled controller of ``gains`` (n_gains,) on every condition of
    ``problem`` (its prepared loops); a ``SampledResult``. Diverged runs take each
    metric's finite penalty, as the batch simulator's."""
    if problem.simulator is None:
        problem.simulator = problem._build_simulator()
    loops = problem.simulator.loops
    registry = loops[0].layout.metrics
    metrics = {m.name: np.empty((1, len(loops))) for m in registry}
    diverged = np.zeros((1, len(loops)), dtype=bool)
    for ci, lp in enumerate(loops):
        fin, div, _ = simulate_sampled(lp, gains, sampling, condition_index=ci)
        for m in registry:
            v = m.penalty if div or fin is None else fin[m.name]
            metrics[m.name][0, ci] = m.penalty if not np.isfinite(v) else v
        diverged[0, ci] = div
    return SampledResult(metrics, diverged)


def sampled_check(problem, gains, sampling):
    """How much the objectives and constraints move when the controller of ``gains``
    runs as ``sampling`` says instead of every simulation step: a JSON-ready dict with
    the sampling (rate, sample time, effective delay, noise), per objective and
    constraint the continuous-rate value, the sampled value and the change (both
    absolute and, for objectives, relative), and whether the sampled controller is
    still feasible."""
    from optiride.objectives import CONSTRAINT_NAMES

    gains = np.asarray(gains, dtype=float).reshape(-1)
    dt = problem.dt_s
    if problem.simulator is None:
        problem.simulator = problem._build_simulator()
    layout = problem.simulator.layout
    config = getattr(problem, "config", {}) or {}
    record = (float(config["transient_s"]) + float(config["duration_s"])
              if "transient_s" in config and "duration_s" in config else None)
    sampling.check(layout, dt, record_s=record)
    F0, G0, _ = problem.score(problem.simulate(gains.reshape(1, -1)))
    F1, G1, _ = problem.score(simulate_problem(problem, gains, sampling))
    names = tuple(getattr(problem, "constraint_names", CONSTRAINT_NAMES))
    objectives = {}
    for j, c in enumerate(problem.settings.objective_columns()):
        a, b = float(F0[0, j]), float(F1[0, j])
        objectives[c] = {"continuous": a, "sampled": b, "change": b - a,
                         "change_frac": (b - a) / abs(a) if a != 0.0 else None}
    constraints = {nm: {"continuous": float(G0[0, j]), "sampled": float(G1[0, j]),
                        "change": float(G1[0, j] - G0[0, j])} for j, nm in enumerate(names)}
    return {"sample_rate_hz": float(sampling.rate_hz),
            "sample_time_s": sampling.sample_time(dt),
            "simulation_dt_s": dt,
            "sensor_delay_s": sampling.delay_steps(dt) * dt,
            "sensor_noise": {k: {"std": float(v), "unit": layout.output(k).unit}
                             for k, v in sampling.noise_std.items()},
            "noise_seed": int(sampling.noise_seed),
            "objectives": objectives, "constraints": constraints,
            "feasible_continuous": bool(np.all(G0 <= 0.0)),
            "feasible_sampled": bool(np.all(G1 <= 0.0))}


def render_check(check, unit_of):
    """Text lines of a ``sampled_check`` record; ``unit_of(name)`` gives a unit."""
    noise = ", ".join(f"{k} {v['std']:g} {v['unit']} RMS" for k, v in check["sensor_noise"].items())
    lines = [f"sampled controller: {check['sample_rate_hz']:g} Hz (Ts "
             f"{check['sample_time_s']:g} s, command held between samples; simulation dt "
             f"{check['simulation_dt_s']:g} s), sensor delay {check['sensor_delay_s']:g} s, "
             f"sensor noise {noise or 'none'}",
             f"  {'objective':<24s} {'every step':>12s} {'sampled':>12s} {'change':>12s}"]
    for c, v in check["objectives"].items():
        rel = "" if v["change_frac"] is None else f" (relative {100.0 * v['change_frac']:+.2f} %)"
        lines.append(f"  {c:<24s} {v['continuous']:>12.6g} {v['sampled']:>12.6g} "
                     f"{v['change']:>+12.4g} {unit_of(c)}{rel}")
    for c, v in check["constraints"].items():
        lines.append(f"  {'g ' + c:<24s} {v['continuous']:>12.4g} {v['sampled']:>12.4g} "
                     f"{v['change']:>+12.4g} {unit_of(c)}")
    lines.append("  sampled controller "
                 + ("feasible" if check["feasible_sampled"] else "INFEASIBLE")
                 + f" (every step: {'feasible' if check['feasible_continuous'] else 'infeasible'})")
    return lines
