"""A plain, one-candidate-at-a-time implementation of the closed loop, for clarity.

This is the oracle that the compiled kernel (``optiride.kernel``) must equal. It reads
the same layout (``optiride.layout``) but nothing of the kernel's generated code: it
steps the loop in plain Python with the scalar physics functions of
``optiride.actuators`` and of the physics objects, runs each filter in its direct ZOH form (the kernel uses the
modal form), stores every per-step quantity, and reduces the stored record with numpy
(``optiride.metrics.reduce_histories``). It shares with the kernel only the layout, the
metric definitions and the objects of the optional physics (``optiride.foil_terms``:
their plain scalar functions here, the lines they generate there). It is slow on
purpose (pure Python per step).

The loop at step k (t = k dt), the same in the kernel:
 1. each actuator's submergence (its depth plus the local wave elevation minus the
    hull's displacement there), effective incidence (the angle plus the incidence form,
    minus the flow angle atan(v/U) for a foil with eq. 17's terms) and lift (eq. 15,
    zero when out of the water, times the cavity's lift factor of a foil past the
    partial-cavity limit, ``optiride.cavitation``);
 2. forces = wave forces at t_k + actuator forces; every output y = c x + d F
    (eq. 14 for the WVA);
 3. each filter (eq. 12) gives its filtered output;
 4. each controller computes its command from its outputs; the actuator moves
    (first-order servo lag, rate and amplitude saturation); the integrator is corrected
    by back-calculation;
 5. the plant advances one ZOH step under the wave force at t_k + dt/2 plus the
    actuator force over the step: the incidence of step 1 with the angle's ramp from
    its old to its new value averaged (trapezoid), zero if out of the water.
The metrics reduce the quantities at t_k (the outputs, filters, and each actuator's of
steps 1 and 4): stored here and reduced at the end, accumulated in the kernel between
its steps 4 and 5.
"""

from __future__ import annotations

import numpy as np

from . import actuators as act
from .controllers import pid_coefficients
from .drag import added_resistance
from .foil_terms import CAVITY_LIFT, EMERGENCE, ORBITAL, PHYSICS, SMITH, STALL
from .heave_pitch import DIVERGENCE_WVA
from .metrics import crossing_series, reduce_histories
from .statespace import discretise_siso
from .statespace import TransferFunction

__all__ = ["DIVERGENCE_WVA", "simulate_one"]

_ACT_KEYS = ("angle", "new_angle", "h", "aoa", "lift", "rate_active", "amp_active", "frac",
             "eff", "hs", "cavf", "rate_margin", "amp_margin")


def _affine(row, values):
    """sum_i row[i] * values[i], summed left to right (the kernel's order)."""
    total = row[0] * values[0]
    for r, v in zip(row[1:], values[1:]):
        total = total + r * v
    return total


def _gains_by_slot(layout, gains_row):
    """{(actuator index, input index or None, term): gain} from one gain row."""
    return {slot: float(g) for slot, g in zip(layout.gain_slots(), gains_row)}


def actuator_state(loop, k, x, angle, acts, lift_gains):
    """Step 1 of the loop at step k: per actuator its submergence h [m], effective
    incidence [rad] (eq. 17 with the orbital velocity where asked), lift [kN] (eq. 15
    with stall, the lift fraction and the cavity's lift factor), lift fraction [-], the
    pressure head for its cavitation number [m] (Smith: still-water depth plus the wave's
    dynamic head, else the local submergence) and the cavity's lift factor [-]
    (``optiride.cavitation.cavity_lift_factor``, 1 without the model; held over the
    step), from the state ``x``, the angles ``angle`` [rad], the actuators ``acts`` (the
    layout's, or one candidate's sized ones) and their lift gains [kN/rad]. Shared with
    ``optiride.study.sampled``."""
    h, aoa, lift, frac, hs, cavf = [], [], [], [], [], []
    inv_u = 1.0 / loop.speed
    for ai, a in enumerate(acts):
        rise = _affine(a.immersion, x)
        hh = a.depth + loop.eta[k, ai] - rise
        al = angle[ai] + _affine(a.incidence, x)
        if a.flow_velocity is not None:
            v = ORBITAL.flow(a, loop, k, ai, _affine(a.flow_velocity, x))
            al = al - act.atan(v * inv_u)
        f = EMERGENCE.fraction(a, hh) if a.active else 0.0
        h.append(hh)
        aoa.append(al)
        frac.append(f)
        hs.append(SMITH.head(a, loop, k, ai, rise, hh))
        eff = STALL.lift_curve(a, al)
        cavf.append(CAVITY_LIFT.factor(a, eff, hs[-1], loop.speed))
        lift.append(lift_gains[ai] * eff * f * cavf[-1])
    return h, aoa, lift, frac, hs, cavf


def measure(loop, k, x, acts, lift, out_rows, filt, f_in, z, hist):
    """Steps 2-3 of the loop at step k: every output y = c x + d F from the state and
    the total force (wave forces at t_k plus the actuators' ``lift`` [kN]), each filter
    stepped (its state ``z`` updated in place), both stored in ``hist``; None when an
    output leaves its ``diverge_above`` (the run has diverged). Shared with
    ``optiride.study.sampled``."""
    L = loop.layout
    force = [sum_left([a.force[d] * lift[ai] for ai, a in enumerate(acts)])
             for d in range(L.plant.n_dof)]
    total = [loop.force_out[k, d] + force[d] for d in range(L.plant.n_dof)]
    y = [_affine(row, x + total) for row in out_rows]
    for o, v in zip(L.outputs, y):
        if o.diverge_above is not None and not abs(v) < o.diverge_above:
            return None
    for fi, (fad, fbd, fc, fdd) in enumerate(filt):
        u = y[f_in[fi]]
        hist[L.filters[fi].name][k] = float(fc @ z[fi] + fdd * u)
        z[fi] = fad @ z[fi] + fbd * u
    for o, v in zip(L.outputs, y):
        hist[o.name][k] = v
    return y


def simulate_one(loop, gains_row):
    """Simulate one candidate on a prepared loop (``optiride.loop.PreparedLoop``);
    returns (metrics dict or None if diverged, diverged, histories dict of per-step
    arrays: each output and filter by name, and per actuator ``<prefix>_<q>`` for q in
    angle, new_angle, h, aoa, lift, rate_active, amp_active, rate_margin, amp_margin, ...).

    gains_row: the layout's gains in ``layout.gain_names`` order.
    """
    L = loop.layout
    dt = loop.dt
    gain = _gains_by_slot(L, gains_row)
    acts, lift_gains = _sized_actuators(L, loop, gains_row)
    a_d, b_d, k_t = pid_coefficients(L.pid.derivative_filter_s, L.pid.tracking_time_s, dt)
    ad = [list(r) for r in loop.ad]
    bd = [list(r) for r in loop.bd]
    outs = L.outputs
    out_rows = [list(o.c) + list(o.d) for o in outs]
    filt = [discretise_siso(TransferFunction(tuple(f.num), tuple(f.den)), dt) for f in L.filters]
    f_in = [[o.name for o in outs].index(f.input) for f in L.filters]
    ctrl = L.controllers
    out_index = {o.name: i for i, o in enumerate(outs)}

    x = [0.0] * L.plant.n_states
    z = [np.zeros(fd[0].shape[0]) for fd in filt]
    bias = [gain.get((ai, None, "bias"), 0.0) for ai in range(len(acts))]
    angle = [min(max(bias[ai], a.angle_min), a.angle_max) for ai, a in enumerate(acts)]
    lag = [act.servo_factor(a.servo_time, dt) for a in acts]
    integ = [0.0] * len(acts)
    deriv = [0.0] * len(acts)
    e_prev = [0.0] * len(outs)
    n = loop.n_steps
    hist = {o.name: np.zeros(n) for o in outs}
    hist.update({f.name: np.zeros(n) for f in L.filters})
    hist.update({f"{a.prefix}_{q}": np.zeros(n) for a in acts for q in _ACT_KEYS})
    for k in range(n):
        # 1. actuators at t_k
        h, aoa, lift, frac, hs, cavf = actuator_state(loop, k, x, angle, acts, lift_gains)
        # 2-3. outputs from the state and the total force at t_k; filters
        y = measure(loop, k, x, acts, lift, out_rows, filt, f_in, z, hist)
        if y is None:
            return None, True, hist
        # 4. controllers and actuators; the lift over the step follows the angle's ramp
        mid = []
        for ai, (a, c) in enumerate(zip(acts, ctrl)):
            p_sum, i_sum, d_sum = 0.0, 0.0, 0.0
            for ii, ci in enumerate(c.inputs):
                oi = out_index[ci.output]
                p_sum += gain.get((ai, ii, "p"), 0.0) * y[oi]
                i_sum += gain.get((ai, ii, "i"), 0.0) * y[oi]
                d_sum += gain.get((ai, ii, "d"), 0.0) * (y[oi] - e_prev[oi])
            deriv[ai] = a_d * deriv[ai] + b_d * d_sum
            command = bias[ai] + a.sign * (p_sum + integ[ai] + deriv[ai])
            new, rate_active, amp_active = act.actuator_update(
                angle[ai], command, a.rate_max, a.angle_min, a.angle_max, dt, lag[ai])
            margins = act.actuator_margins(angle[ai], command, a.rate_max, a.angle_min,
                                           a.angle_max, dt, lag[ai])
            # back-calculation: the command that would have produced the step without
            # the limits, minus the command (zero unless a limit cut the step)
            achieved = (new - angle[ai]) * (1.0 / lag[ai]) - (command - angle[ai])
            integ[ai] += dt * i_sum + k_t * a.sign * achieved
            ramp = aoa[ai] + 0.5 * (new - angle[ai])
            mid.append(lift_gains[ai] * STALL.lift_curve(a, ramp) * frac[ai] * cavf[ai])
            for q, v in zip(_ACT_KEYS, (angle[ai], new, h[ai], aoa[ai], lift[ai], rate_active,
                                         amp_active, frac[ai], STALL.lift_curve(a, aoa[ai]),
                                         hs[ai], cavf[ai]) + margins):
                hist[f"{a.prefix}_{q}"][k] = v
            angle[ai] = new
        e_prev = y
        # 5. plant: one ZOH step, wave force at mid-step, actuator force averaged
        u = [loop.force_mid[k, d] + sum_left([a.force[d] * mid[ai] for ai, a in enumerate(acts)])
             for d in range(L.plant.n_dof)]
        x = [_affine(ad[i] + bd[i], x + u) for i in range(L.plant.n_states)]
    return _metrics_from_histories(loop, hist, acts), False, hist


def _sized_actuators(layout, loop, gains_row):
    """(actuators, lift gains [kN/rad]) of one candidate: the layout's, with each design
    column (``layout.design``) applied: area A scales the lift gain by A / A_0 and the
    emergence ramp depth and chord by sqrt(A / A_0); rate_max replaces the rate limit."""
    import dataclasses

    acts = list(layout.actuators)
    gains = list(loop.lift_gains)
    n_ctrl = len(layout.gain_slots())
    for k, (ai, q) in enumerate(layout.design_slots()):
        v = float(gains_row[n_ctrl + k])
        a = acts[ai]
        if q == "rate_max":
            acts[ai] = dataclasses.replace(a, rate_max=v)
            continue
        ratio = v / layout.actuators[ai].area
        gains[ai] = loop.lift_gains[ai] * ratio
        acts[ai] = dataclasses.replace(a, area=v, physics=EMERGENCE.resized(a, ratio))
    return tuple(acts), gains


def sum_left(values):
    """Sum, left to right (0.0 for none)."""
    total = 0.0
    for i, v in enumerate(values):
        total = v if i == 0 else total + v
    return total


def _metrics_from_histories(loop, hist, acts=None):
    """Every metric of the layout, from the stored histories of the scored record
    (``acts``: the candidate's actuators, with its sizes)."""
    L = loop.layout
    rec = slice(loop.n_transient, loop.n_steps)
    prefix = {a.name: a for a in (L.actuators if acts is None else acts)}

    def quantity(name):
        kind, _, rest = name.partition(":")
        if kind in ("out", "filt"):
            return hist[rest][rec]
        a_name, q = rest.split(":")
        a = prefix[a_name]
        p = a.prefix

        def hs(key):
            return hist[f"{p}_{key}"][rec]

        def full(key):                  # the whole record, transient included
            return hist[f"{p}_{key}"]
        if q == "step":
            return hs("new_angle") - hs("angle")
        if q in ("angle", "lift", "aoa"):
            return hs(q)
        # the condition quantities: the part of each step their margin is > 0, from the
        # margins at the step and the one before (optiride.metrics.crossing_series)
        if q == "amp":
            return crossing_series(full("amp_margin"))[rec]
        if q == "rate":
            return crossing_series(full("rate_margin"))[rec]
        if q == "dry":
            return crossing_series(-full("h"))[rec]
        if q in ("area", "rate_max"):
            return np.full(len(hs("h")), float(getattr(a, q)))
        if q in ("drag", "drag_power"):
            # over the whole record at once: the surface's drag constants (a root solve
            # for its aspect ratio) are the same at every sample
            d = added_resistance(hs("lift"), hs("frac"), a.area, a.cl_alpha, loop.speed,
                                 a.physics.a0)
            if CAVITY_LIFT.on(a):
                d = d + CAVITY_LIFT.drag(a, hs("lift"), hs("hs"), hs("eff"), loop.speed)
            return d if q == "drag" else d * loop.speed
        for term in PHYSICS:            # stall, vent, cav, cav_smooth (optiride.foil_terms)
            if q in term.quantities:
                return term.quantity(a, q, full, loop.speed)[rec]
        raise KeyError(f"metric quantity {name!r}: not a quantity of this layout")

    return reduce_histories(L.metrics, quantity, loop.dt, loop.inactive)
