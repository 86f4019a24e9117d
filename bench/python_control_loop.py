"""The closed loop of ``optiride.reference``, rebuilt as a python-control system.

This is the "how would one write it with a general-purpose tool" baseline of
``bench/bench_simulator.py``: one ``control.nlsys`` in discrete time (dt = the prepared
condition's step), stepped by ``control.input_output_response``. Written from the
equations (the loop of ``optiride.reference``, steps 1-5 of its module doc), using only
the public scalar physics of ``optiride.actuators`` and the numbers of a
``PreparedCondition``. It computes the same WVA as the reference: every operation that
feeds back into the dynamics is done in the same order (left-to-right affine sums, the
shared Cephes arctan), so the two agree to rounding (in practice bit for bit).

The system, at step k (t = k dt):

    state x  (11): STATES  - plant (x3, dx3, x5, dx5), the two actuator angles, the two
                             PID integrators, the two derivative-filter states, e_{k-1}
    input u   (6): INPUTS  - the open-loop wave signals of the PreparedCondition at t_k
                             (force at t_k, force at mid-step, elevation at each foil)
    output y  (3): OUTPUTS - WVA [m/s^2] and the two actuator angles at t_k [rad]
    params:        the 7 gains, named by ``optiride.controllers.GAIN_COLUMNS``

The eq. 12 sickness filter is left out: it is an output filter (nothing feeds back from
it), and the benchmark compares the WVA. Divergence is not detected here (the reference
stops at |WVA| >= 1e3 m/s^2): use gains that do not diverge.

The actuator (``optiride.actuators.actuator_step``) is a first-order servo of time
constant ``FoilData.servo_time`` that closes ``servo_factor`` of the gap to its command
each step, rate- then amplitude-limited; the PID's back-calculation acts only where a
limit cut the step; the plant step sees each foil's lift averaged over the angle's ramp
from its old to its new value (trapezoid).

Like the kernel, this is a second reading of the loop: a change to the loop's equations
in ``optiride.reference`` must be made here too (tests/test_bench_python_control.py
fails until it is).
"""

from __future__ import annotations

import control
import numpy as np

from optiride import actuators as act
from optiride.controllers import GAIN_COLUMNS, PIDStructure, pid_coefficients

STATES = ("heave_m", "heave_rate_m_s", "pitch_rad", "pitch_rate_rad_s",
          "tf_angle_rad", "fl_angle_rad", "tf_integrator_rad", "fl_integrator_rad",
          "tf_derivative_rad", "fl_derivative_rad", "wva_prev_ms2")
INPUTS = ("force_heave_kn", "force_pitch_knm", "force_mid_heave_kn", "force_mid_pitch_knm",
          "eta_tf_m", "eta_fl_m")
OUTPUTS = ("wva_ms2", "tf_angle_rad", "fl_angle_rad")


def _foil(foil, angle, x3, dx3, x5, dx5, eta, speed):
    """Submergence [m], effective angle [rad] (eq. 17 if the foil has flow terms) and
    lift [kN] (eq. 15; zero out of the water) of one foil."""
    h = act.submergence(foil.depth, foil.x, x3, x5, eta)
    aoa = act.effective_tfoil_angle(angle, x5, dx3, dx5, foil.x, speed) if foil.flow_terms else angle
    lift = foil.lift_gain * aoa if (foil.present and h > 0.0) else 0.0
    return h, aoa, lift


def closed_loop_system(prepared, pid=PIDStructure()):
    """The closed loop on one prepared condition as a discrete-time ``control.nlsys``
    (see the module doc for its states, inputs, outputs and parameters)."""
    p = prepared
    dt, speed = p.dt, p.speed
    tf, fl = p.tfoil, p.flaps
    lag_tf, lag_fl = act.servo_factor(tf.servo_time, dt), act.servo_factor(fl.servo_time, dt)
    a_d, b_d, k_t = pid_coefficients(pid.derivative_filter_s, pid.tracking_time_s, dt)
    ad = [[float(v) for v in row] for row in p.ad]
    bd = [[float(v) for v in row] for row in p.bd]
    cw = [float(v) for v in p.c_wva]
    dw = [float(v) for v in p.d_wva]

    def foils_and_wva(x, u):
        """Each foil's (submergence [m], incidence [rad], lift [kN]) at t_k and the WVA
        (eq. 14) [m/s^2] under the wave force and the foils' lift at t_k."""
        x3, dx3, x5, dx5 = x[0], x[1], x[2], x[3]
        s_tf = _foil(tf, x[4], x3, dx3, x5, dx5, u[4], speed)
        s_fl = _foil(fl, x[5], x3, dx3, x5, dx5, u[5], speed)
        f3 = s_tf[2] + s_fl[2]
        f5 = -tf.x * s_tf[2] - fl.x * s_fl[2]        # upward force at x: pitch moment -x F
        wva = (cw[0] * x3 + cw[1] * dx3 + cw[2] * x5 + cw[3] * dx5
               + dw[0] * (u[0] + f3) + dw[1] * (u[1] + f5))
        return s_tf, s_fl, wva

    def pid_actuator(foil, lag, angle, integ, deriv, wva, e_prev, kp, ki, kd, u0):
        """One sampled PID (derivative filter, back-calculation) and its actuator."""
        deriv = a_d * deriv + b_d * kd * (wva - e_prev)
        command = u0 + foil.sign * (kp * wva + integ + deriv)
        new = act.actuator_step(angle, command, foil.rate_max, foil.angle_min,
                                foil.angle_max, dt, lag)
        # back-calculation: the command that would have made this step had no limit cut
        # it, minus the command (the servo's lag alone does not wind the integrator back)
        unlimited = (new - angle) * (1.0 / lag) - (command - angle)
        integ = integ + (dt * ki * wva + k_t * foil.sign * unlimited)
        return new, integ, deriv

    def ramp_lift(foil, state, angle, new):
        """Lift [kN] over the step: the incidence of t_k plus half the angle's move."""
        h, aoa, _ = state
        return foil.lift_gain * (aoa + 0.5 * (new - angle)) if (foil.present and h > 0.0) else 0.0

    def update(t, x, u, params):
        s_tf, s_fl, wva = foils_and_wva(x, u)
        g = [params[name] for name in GAIN_COLUMNS]
        e_prev = x[10]
        a_tf, i_tf, d_tf = pid_actuator(tf, lag_tf, x[4], x[6], x[8], wva, e_prev,
                                        g[0], g[1], g[2], 0.0)
        a_fl, i_fl, d_fl = pid_actuator(fl, lag_fl, x[5], x[7], x[9], wva, e_prev,
                                        g[3], g[4], g[5], g[6])
        # plant: one ZOH step under the wave force at mid-step and the actuator force
        # averaged over the angle's ramp
        m_tf, m_fl = ramp_lift(tf, s_tf, x[4], a_tf), ramp_lift(fl, s_fl, x[5], a_fl)
        x3, dx3, x5, dx5 = x[0], x[1], x[2], x[3]
        v0, v1 = u[2] + (m_tf + m_fl), u[3] + (-tf.x * m_tf - fl.x * m_fl)
        plant = [ad[i][0] * x3 + ad[i][1] * dx3 + ad[i][2] * x5 + ad[i][3] * dx5
                 + bd[i][0] * v0 + bd[i][1] * v1 for i in range(4)]
        return plant + [a_tf, a_fl, i_tf, i_fl, d_tf, d_fl, wva]

    def output(t, x, u, params):
        return [foils_and_wva(x, u)[2], x[4], x[5]]

    return control.nlsys(update, output, inputs=list(INPUTS), outputs=list(OUTPUTS),
                         states=list(STATES), dt=dt, params=dict.fromkeys(GAIN_COLUMNS, 0.0),
                         name="optiride_closed_loop")


def input_signals(prepared):
    """Time points T [n_steps] (t_k = k dt [s]) and inputs U [6, n_steps] (INPUTS)."""
    p = prepared
    t = np.arange(p.n_steps) * p.dt
    u = np.vstack([p.force_out[:, 0], p.force_out[:, 1], p.force_mid[:, 0],
                   p.force_mid[:, 1], p.tfoil.eta, p.flaps.eta])
    return t, u


def initial_state(prepared, gains_row):
    """At rest, each actuator at its bias (0 for the T-foil, fl_mean for the flaps),
    clipped to its stroke."""
    tf, fl = prepared.tfoil, prepared.flaps
    x0 = np.zeros(len(STATES))
    x0[4] = min(max(0.0, tf.angle_min), tf.angle_max)
    x0[5] = min(max(float(gains_row[6]), fl.angle_min), fl.angle_max)
    return x0


def simulate(prepared, gains_row, pid=PIDStructure(), system=None):
    """Run the python-control closed loop for one gain row (GAIN_COLUMNS order); returns
    the ``control.TimeResponseData`` (outputs [3, n_steps], OUTPUTS)."""
    sys = closed_loop_system(prepared, pid) if system is None else system
    t, u = input_signals(prepared)
    params = {name: float(g) for name, g in zip(GAIN_COLUMNS, gains_row)}
    return control.input_output_response(sys, t, u, initial_state(prepared, gains_row),
                                         params=params)


def wva_mean_abs(prepared, response):
    """Mean |WVA| [m/s^2] over the scored record (after the transient), as the metric
    ``wva_mean_abs_ms2`` of the reference."""
    return float(np.mean(np.abs(response.outputs[0][prepared.n_transient:])))
