"""A plain, one-candidate-at-a-time implementation of the closed loop, for clarity.

This is the oracle that the compiled kernel (``optiride.kernel``) must equal: it uses
the scalar physics functions of ``optiride.actuators`` and computes every metric from
stored time histories with numpy, so that the kernel's fused, accumulate-as-you-go
arithmetic is checked against an independent reading of the same equations. It is
slow on purpose (pure Python per step).

The loop at step k (t = k dt), the same in the kernel:
 1. each foil's submergence, effective angle (eq. 17 for the T-foil) and lift (eq. 15,
    zero when out of the water);
 2. forces = wave forces at t_k + actuator forces; WVA = C_wva x + D_wva F (eq. 14);
 3. the eq. 12 filter gives the weighted acceleration;
 4. each PID computes its command from the WVA; the actuator moves (first-order servo
    lag, rate and amplitude saturation); the integrator is corrected by
    back-calculation;
 5. the plant advances one ZOH step under the wave force at t_k + dt/2 plus the
    actuator force over the step: the foil's incidence of step 1 with the angle's
    ramp from its old to its new value averaged (trapezoid), zero if out of water.
"""

from __future__ import annotations

import math

import numpy as np

from . import actuators as act
from .comfort import msi_percent
from .controllers import PIDStructure, pid_coefficients

#: A run is declared diverged when |WVA| exceeds this [m/s^2] (about 100 g) or is not finite.
DIVERGENCE_WVA = 1.0e3


def _foil_step(foil, angle, x3, dx3, x5, dx5, eta, speed):
    """(submergence [m], effective angle [rad], lift [kN]) of one foil at one step."""
    h = act.submergence(foil.depth, foil.x, x3, x5, eta)
    if foil.flow_terms:
        aoa = act.effective_tfoil_angle(angle, x5, dx3, dx5, foil.x, speed)
    else:
        aoa = angle
    lift = foil.lift_gain * aoa if (foil.present and h > 0.0) else 0.0
    return h, aoa, lift


def _affine(row, values):
    """sum_i row[i] * values[i], summed left to right (the kernel's order)."""
    total = row[0] * values[0]
    for r, v in zip(row[1:], values[1:]):
        total = total + r * v
    return total


def simulate_one(prepared, gains_row, pid=PIDStructure()):
    """Simulate one candidate; returns (metrics dict or None if diverged, diverged,
    histories dict of per-step arrays).

    gains_row: 7 gains in the order of ``optiride.controllers.GAIN_COLUMNS``.
    """
    p = prepared
    dt, speed = p.dt, p.speed
    tf_kp, tf_ki, tf_kd, fl_kp, fl_ki, fl_kd, fl_mean = (float(g) for g in gains_row)
    foils = (("tf", p.tfoil, (tf_kp, tf_ki, tf_kd), 0.0),
             ("fl", p.flaps, (fl_kp, fl_ki, fl_kd), fl_mean))
    a_d, b_d, k_t = pid_coefficients(pid.derivative_filter_s, pid.tracking_time_s, dt)
    ad = [list(r) for r in p.ad]
    bd = [list(r) for r in p.bd]
    c_wva, d_wva = list(p.c_wva), list(p.d_wva)

    x = [0.0, 0.0, 0.0, 0.0]                      # x3, dx3, x5, dx5
    z = np.zeros(p.sick_ad.shape[0])              # eq. 12 filter state
    angle = {name: min(max(u0, f.angle_min), f.angle_max) for name, f, _, u0 in foils}
    lag = {name: act.servo_factor(f.servo_time, dt) for name, f, _, _ in foils}
    integ = {"tf": 0.0, "fl": 0.0}
    deriv = {"tf": 0.0, "fl": 0.0}
    e_prev = 0.0
    n = p.n_steps
    keys = ["wva", "aw", "v_bow"] + [f"{nm}_{q}" for nm in ("tf", "fl")
                                     for q in ("angle", "new_angle", "h", "aoa", "lift",
                                               "rate_active", "amp_active")]
    hist = {k: np.zeros(n) for k in keys}
    for k in range(n):
        x3, dx3, x5, dx5 = x
        # 1. foils at t_k
        state = {name: _foil_step(foil, angle[name], x3, dx3, x5, dx5, foil.eta[k], speed)
                 for name, foil, _, _ in foils}
        l_tf, l_fl = state["tf"][2], state["fl"][2]
        # An upward force at x (ahead +) gives a bow-up pitch moment -x F (x5 bow down +).
        f3 = l_tf + l_fl
        f5 = -p.tfoil.x * l_tf - p.flaps.x * l_fl
        # 2. WVA (eq. 14) from the state and the total force at t_k
        wva = _affine(c_wva + d_wva, x + [p.force_out[k, 0] + f3, p.force_out[k, 1] + f5])
        if not abs(wva) < DIVERGENCE_WVA:
            return None, True, hist
        # 3. eq. 12 weighting
        aw = float(p.sick_c @ z + p.sick_d * wva)
        z = p.sick_ad @ z + p.sick_bd * wva
        hist["wva"][k], hist["aw"][k] = wva, aw
        hist["v_bow"][k] = dx3 - p.wva_x * dx5      # vertical velocity at the WVA point
        # 4. controllers and actuators; the lift over the step follows the angle's ramp
        mid = {}
        for name, foil, (kp, ki, kd), u0 in foils:
            h, aoa, lift = state[name]
            deriv[name] = a_d * deriv[name] + b_d * kd * (wva - e_prev)
            command = u0 + foil.sign * (kp * wva + integ[name] + deriv[name])
            new, rate_active, amp_active = act.actuator_update(
                angle[name], command, foil.rate_max, foil.angle_min, foil.angle_max, dt,
                lag[name])
            # back-calculation: the command that would have produced the step without
            # the limits, minus the command (zero unless a limit cut the step)
            achieved = (new - angle[name]) * (1.0 / lag[name]) - (command - angle[name])
            integ[name] += dt * ki * wva + k_t * foil.sign * achieved
            wet = foil.present and h > 0.0
            mid[name] = foil.lift_gain * (aoa + 0.5 * (new - angle[name])) if wet else 0.0
            for q, v in (("angle", angle[name]), ("new_angle", new), ("h", h), ("aoa", aoa),
                         ("lift", lift), ("rate_active", rate_active),
                         ("amp_active", amp_active)):
                hist[f"{name}_{q}"][k] = v
            angle[name] = new
        e_prev = wva
        # 5. plant: one ZOH step, wave force at mid-step, actuator force averaged
        m3 = mid["tf"] + mid["fl"]
        m5 = -p.tfoil.x * mid["tf"] - p.flaps.x * mid["fl"]
        u = [p.force_mid[k, 0] + m3, p.force_mid[k, 1] + m5]
        x = [_affine(ad[i] + bd[i], x + u) for i in range(4)]
    return _metrics_from_histories(p, hist), False, hist


def _metrics_from_histories(p, hist):
    """Every returned metric, from the stored histories of the scored record."""
    dt = p.dt
    rec = slice(p.n_transient, p.n_steps)
    wva = hist["wva"][rec]
    m = {}
    m["wva_mean_abs_ms2"] = float(np.mean(np.abs(wva)))
    m["wva_rms_ms2"] = float(np.sqrt(np.mean(wva**2)))
    # Mean frequency of the WVA: sqrt(E[a^2] / E[v^2]), v the vertical velocity at the
    # WVA point (a = dv/dt): exact for a sinusoid, and v stays smooth where a jumps.
    v = hist["v_bow"][rec]
    m["wva_freq_rad_s"] = math.sqrt(np.mean(wva**2) / np.mean(v**2)) if np.mean(v**2) > 0 else 0.0
    m["msdv_ms15"] = float(math.sqrt(np.sum(hist["aw"][rec] ** 2) * dt))
    for name, foil in (("tf", p.tfoil), ("fl", p.flaps)):
        ang = hist[f"{name}_angle"][rec]
        new = hist[f"{name}_new_angle"][rec]
        h = hist[f"{name}_h"][rec]
        aoa = hist[f"{name}_aoa"][rec]
        lift = hist[f"{name}_lift"][rec]
        if not foil.present:
            for q in ("angle_mean_rad", "angle_rms_rad", "rate_rms_rad_s", "frac_amp_limit",
                      "frac_rate_limit", "lift_rms_kn", "frac_emerged", "frac_cavitating",
                      "cavitation_smooth"):
                m[f"{name}_{q}"] = 0.0
            if name == "tf":
                m.update(tf_aoa_mean_rad=0.0, tf_aoa_rms_rad=0.0, tf_aoa_maxabs_rad=0.0)
            continue
        rate = (new - ang) / dt
        m[f"{name}_angle_mean_rad"] = float(np.mean(ang))
        m[f"{name}_angle_rms_rad"] = float(np.sqrt(np.mean(ang**2)))
        m[f"{name}_rate_rms_rad_s"] = float(np.sqrt(np.mean(rate**2)))
        m[f"{name}_frac_amp_limit"] = float(np.mean(hist[f"{name}_amp_active"][rec]))
        m[f"{name}_frac_rate_limit"] = float(np.mean(hist[f"{name}_rate_active"][rec]))
        m[f"{name}_lift_rms_kn"] = float(np.sqrt(np.mean(lift**2)))
        wet = h > 0.0
        m[f"{name}_frac_emerged"] = float(np.mean(~wet))
        sigma = np.array([act.cavitation_number(hh, p.speed) for hh in h])
        margin = np.array([act.minus_cp_min(a, *foil.cpmin) for a in aoa]) - sigma
        m[f"{name}_frac_cavitating"] = float(np.mean(wet & (margin > 0.0)))
        smooth = np.array([act.smooth_cavitation(mg) for mg in margin])
        m[f"{name}_cavitation_smooth"] = float(np.mean(np.where(wet, smooth, 0.0)))
        if name == "tf":
            m["tf_aoa_mean_rad"] = float(np.mean(aoa))
            m["tf_aoa_rms_rad"] = float(np.sqrt(np.mean(aoa**2)))
            m["tf_aoa_maxabs_rad"] = float(np.max(np.abs(aoa)))
    m["msi_pct"] = float(msi_percent(m["wva_mean_abs_ms2"], m["wva_freq_rad_s"]))
    return m
