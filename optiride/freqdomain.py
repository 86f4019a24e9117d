"""Frequency-domain model: the cascade of seed 000 Fig. 10, open and closed loop.

    sea --(S_e, eq. 13)--> waves --(eqs 9-10)--> forces --(eq. 8)--> motions
        --(eq. 14)--> WVA --(eq. 12)--> weighted (sickness) acceleration

Every response is complex, over an array of encounter frequencies ``omega_e``
[rad/s] (shape ``[n_freq]``; outputs ``[n_freq]`` or ``[n_freq, ...]``). Spectra are
one-sided, [unit^2 s/rad]; "per metre" means per metre of wave amplitude at the c.o.g.

The closed loop (:func:`closed_loop`) is the LINEAR version of the time-domain loop
of ``optiride.reference``: the T-foil's eq. 17 incidence linearised,
alpha_eff = alpha - x5 - (dx3 - x_tf dx5) / U, lift = lift_gain * alpha_eff (eq. 15),
the flaps' lift = lift_gain * alpha (eq. 16, no flow terms), each angle the command of a
PID fed back from the WVA, ``feedback_sign * C(s) * WVA``,
C(s) = Kp + Ki/s + Kd s/(Tf s + 1), with NO saturation, NO emergence and NO cavitation.
Two forms:

* ``dt=None``: the ideal continuous loop (no delay);
* ``dt`` [s]: the sampled loop exactly as the kernel steps it (the ZOH-discretised
  plant, the actuator force held over each step, the wave force sampled at t_k for the
  WVA and at t_k + dt/2 for the plant, the one-sample delay from WVA to actuator angle,
  the discrete PID of ``optiride.controllers``), evaluated at z = exp(j omega dt). With
  saturation, emergence and cavitation made inactive, the kernel's mean square WVA
  matches it to within the statistical error of the record (tests/test_freqdomain.py);
  the continuous form differs by up to ~6 % for a PID (the delay matters).

Mean |WVA| is predicted for a Gaussian process, mean |a| = sqrt(2/pi) * rms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import NamedTuple

import numpy as np

from . import waves
from .actuators import servo_factor
from .comfort import SICKNESS_FILTER, msi_percent
from .constants import knots_to_ms
from .conditions import force_gains
from .controllers import PIDStructure, validate_gains
from .heave_pitch import vessel_layout
from .statespace import ship_state_space, zoh

#: Encounter-frequency band of the time-domain wave synthesis [rad/s]
#: (``waves.random_phase_components``); predictions integrate over the same band.
SYNTHESIS_BAND = (0.2, 12.0)

# ---------------------------------------------------------------------------------------
# Open-loop blocks of Fig. 10


def jw(omega_e):
    """s = j omega [rad/s] as a complex array."""
    return 1j * np.asarray(omega_e, dtype=float)


def shaping_filter_response(omega_e, peak_omega_e=waves.SHAPING_FILTER_PEAK):
    """Eq. 13, H_w(j omega_e) [m sqrt(s/rad), shape only]; ``peak_omega_e`` [rad/s]
    other than 1.56 stretches the frequency axis as ``waves.shaping_filter_components``."""
    s = jw(omega_e) * (waves.SHAPING_FILTER_PEAK / peak_omega_e)
    return np.polyval(waves.SHAPING_FILTER_NUM, s) / np.polyval(waves.SHAPING_FILTER_DEN, s)


def sea_spectrum(omega_e, condition, band=SYNTHESIS_BAND):
    """Encountered sea spectrum S_e(omega_e) [m^2 s/rad] of a ``SeaCondition``, zero
    outside ``band`` [rad/s], as the time-domain synthesis sees it.

    method 'spectrum': the named spectrum through the encounter transform (eqs 3-7);
    'shaping_filter': |H_w|^2 of eq. 13 (stretched to the condition's peak unless it is
    SSN5 at 40 kn), scaled so that 4 sqrt(m0) = Hs over the band."""
    c = condition
    omega_e = np.asarray(omega_e, dtype=float)
    inside = (omega_e >= band[0]) & (omega_e <= band[1])
    hs, tp = c.significant_height, c.modal_period
    out = np.zeros_like(omega_e)
    if c.method == "spectrum":
        spec = waves.spectrum_function(c.spectrum)
        out[inside] = waves.encountered_spectrum(omega_e[inside], lambda w: spec(w, hs, tp),
                                                 c.speed, c.heading)
        return out
    exact = (c.ssn == 5 and abs(c.speed_kn - 40.0) < 1e-9 and c.heading_deg == 180.0
             and c.hs is None and c.tp is None)
    peak = waves.SHAPING_FILTER_PEAK if exact else c.peak_encounter_frequency
    grid = np.linspace(band[0], band[1], 20001)
    m0 = np.trapezoid(np.abs(shaping_filter_response(grid, peak)) ** 2, grid)
    out[inside] = np.abs(shaping_filter_response(omega_e[inside], peak)) ** 2
    return out * (hs / 4.0) ** 2 / m0


def wave_force_response(vessel, speed_kn, omega_e, heading=math.pi):
    """Waves -> forces (eqs 9-10): (heave force [kN/m], pitch moment [kN m/m], note).

    At a speed without a printed model the nearest speed's transfer functions are kept
    fixed in wave frequency and remapped (``conditions.force_gains``); ``note`` then
    says so (it is None for the printed 40 kn model)."""
    omega_e = np.asarray(omega_e, dtype=float)
    speed = knots_to_ms(speed_kn)
    comps = SimpleNamespace(omega_e=omega_e, heading=heading, amplitude=np.ones_like(omega_e),
                            omega=waves.wave_frequency(omega_e, speed, heading))
    return force_gains(vessel, comps, speed_kn)


def _branched_response_spectrum(vessel, condition, w, h):
    """Response spectra [n_freq, n_out] of the loop's frequency response ``h`` [n_freq,
    n_out, 2] (per kN, kN m) at |omega_e| = ``w`` [rad/s] in a following or quartering
    sea: the branches of the transform (``waves.encounter_branches``) each with its own
    wave forces, their spectra added (independent waves). A branch met with omega_e < 0
    drives the loop at |omega_e| with the conjugate of its force gain, as the time domain
    folds it (``waves.WaveComponents.series``). Returns (spectra, note)."""
    c = condition
    fn = waves.spectrum_function(c.spectrum)
    hs, tp = c.significant_height, c.modal_period
    br = waves.encounter_branches(w, lambda om: fn(om, hs, tp), c.speed, c.heading)
    s_y = np.zeros(h.shape[:2])
    note = None
    for j, sign in enumerate(br.sign):
        on = br.density[j] > 0
        comps = SimpleNamespace(omega_e=sign * w, omega=br.omega[j], heading=c.heading,
                                amplitude=on.astype(float))
        f3, f5, note = force_gains(vessel, comps, c.speed_kn)
        if sign < 0:
            f3, f5 = np.conj(f3), np.conj(f5)
        y = h[:, :, 0] * f3[:, None] + h[:, :, 1] * f5[:, None]
        s_y += np.abs(y) ** 2 * br.density[j][:, None]
    return s_y, note


def forces_to_motions(vessel, omega_e):
    """Forces -> motions (eq. 8), [n_freq, 5, 2]: rows x3 [m], dx3 [m/s], x5 [rad],
    dx5 [rad/s], WVA [m/s^2] (eq. 14); columns per kN of heave force and per kN m of
    pitch moment."""
    a, b, c_wva, d_wva = ship_state_space(vessel.hull, vessel.wva_x)
    s = jw(omega_e)[:, None, None]
    x = np.linalg.solve(s * np.eye(4) - a, np.broadcast_to(b, (len(s), 4, 2)))
    wva = np.einsum("i,fij->fj", c_wva, x) + d_wva
    return np.concatenate([x, wva[:, None, :]], axis=1)


def waves_to_wva(vessel, speed_kn, omega_e, heading=math.pi):
    """Waves -> WVA of the ship alone (no actuators) [m/s^2 per m]."""
    f3, f5, _ = wave_force_response(vessel, speed_kn, omega_e, heading)
    h = forces_to_motions(vessel, omega_e)[:, 4, :]
    return h[:, 0] * f3 + h[:, 1] * f5


def sickness_filter_response(omega_e):
    """Eq. 12, WVA -> weighted acceleration [-]."""
    return SICKNESS_FILTER(jw(omega_e))


def pid_response(kp, ki, kd, derivative_filter_s, omega_e, dt=None):
    """PID C [rad per m/s^2]: Kp + Ki/s + Kd s/(Tf s + 1), or with ``dt`` [s] the
    kernel's discrete PID Kp + dt Ki/(z - 1) + Kd (1 - 1/z)/(Tf + dt - Tf/z) at
    z = exp(j omega dt) (without its one-sample delay)."""
    if dt is None:
        s = jw(omega_e)
        return kp + ki / s + kd * s / (derivative_filter_s * s + 1.0)
    z = np.exp(jw(omega_e) * dt)
    tf = derivative_filter_s
    return kp + dt * ki / (z - 1.0) + kd * (1.0 - 1.0 / z) / (tf + dt - tf / z)


# ---------------------------------------------------------------------------------------
# The closed loop with actuators, as a state-space system

@dataclass(frozen=True)
class LinearLoop:
    """xi' = A xi + B F (continuous) or xi_{k+1} = A xi_k + B_out F(t_k) + B_mid
    F(t_k + dt/2) (sampled), outputs y = C xi + D F(t_k) with rows ``outputs``; F is the
    wave's generalised force per DOF (heave force [kN], pitch moment [kN m]). dt [s] is
    None for continuous."""

    a: np.ndarray
    b_out: np.ndarray
    b_mid: np.ndarray
    c: np.ndarray
    d: np.ndarray
    dt: float | None
    outputs: tuple = ()

    def poles(self):
        """Eigenvalues of A [rad/s, or z for the sampled loop]."""
        return np.linalg.eigvals(self.a)

    def is_stable(self, tol=1e-7):
        """All poles in the open left half plane (inside the unit circle), except a pole
        within ``tol`` of s = 0 (z = 1): the integral of the WVA, an acceleration, has
        a constant mode that only shifts the mean angle, since the plant from angle to
        acceleration has a double zero at s = 0; it neither grows nor shows in the WVA."""
        p = self.poles()
        if self.dt is None:
            return bool(np.all((np.real(p) < 0) | (np.abs(p) < tol)))
        return bool(np.all((np.abs(p) < 1) | (np.abs(p - 1.0) < tol)))

    def response(self, omega_e):
        """[n_freq, n_outputs, n_dof] complex response to a unit wave force phasor."""
        omega_e = np.asarray(omega_e, dtype=float)
        n, m = self.a.shape[0], self.b_out.shape[1]
        if self.dt is None:
            lam = jw(omega_e)
            b = np.broadcast_to(self.b_out, (len(lam), n, m))
        else:
            lam = np.exp(jw(omega_e) * self.dt)
            half = np.exp(jw(omega_e) * self.dt / 2)[:, None, None]
            b = self.b_out + self.b_mid * half
        x = np.linalg.solve(lam[:, None, None] * np.eye(n) - self.a, b)
        return np.einsum("oi,fij->foj", self.c, x) + self.d


class _LoopActuator(NamedTuple):
    """An actuator in the linear loop: lift = gain * (alpha + inc . x), force = dirn *
    lift, with eq. 17's arctan linearised into inc (the flow velocity over U)."""

    tag: str            # the actuator's prefix
    kind: str
    sign: float         # feedback sign
    kp: np.ndarray      # per output of the layout (0 where not fed back)
    ki: np.ndarray
    kd: np.ndarray
    gain: float         # 0.5 rho A C_La U^2 [kN/rad] (the effective area A)
    dirn: np.ndarray    # generalised force per kN of lift, per DOF
    inc: np.ndarray     # linearised incidence terms over the plant state
    tau: float          # servo time constant [s] (0: none)


def _loop_actuators(layout, speed, g):
    """The layout's fitted actuators with their PID gains per output (a bias drops out)."""
    out_names = [o.name for o in layout.outputs]
    terms = {slot: float(v) for slot, v in zip(layout.gain_slots(), g)}
    acts = []
    for ai, (a, c) in enumerate(zip(layout.actuators, layout.controllers)):
        if not a.active:
            continue
        k = {t: np.zeros(len(out_names)) for t in "pid"}
        for ii, ci in enumerate(c.inputs):
            for t in ci.terms:
                k[t][out_names.index(ci.output)] += terms[(ai, ii, t)]
        inc = np.array(a.incidence, dtype=float)
        if a.flow_velocity is not None:
            inc = inc - np.array(a.flow_velocity) / speed
        acts.append(_LoopActuator(a.prefix, a.kind, a.sign, k["p"], k["i"], k["d"],
                                  a.lift_gain(speed), np.array(a.force), inc, float(a.servo_time)))
    return acts


def _state_names(layout, acts, sampled):
    """Loop states beyond the plant's: the applied angle of each actuator (sampled loop,
    or with a servo lag), an integrator per actuator with an integral gain, a
    derivative-filter state per actuator with a derivative gain and, sampled, the
    previous value of each output a derivative acts on."""
    names = list(layout.plant.state_names)
    names += [f"{f.tag}_angle" for f in acts if sampled or f.tau > 0.0]
    names += [f"{f.tag}_int" for f in acts if f.ki.any()]
    names += [f"{f.tag}_der" for f in acts if f.kd.any()]
    if sampled:
        used = np.any([f.kd != 0 for f in acts], axis=0) if acts else []
        names += [f"{o.name}_prev" for o, u in zip(layout.outputs, used) if u]
    return {n: j for j, n in enumerate(names)}


def output_names(layout):
    """Rows of the linear loop's outputs: each output with a history name (``wva_ms2``),
    each DOF's position, and per fitted actuator its angle, lift and, for a foil or a
    fin, its incidence."""
    names = [o.history for o in layout.outputs if o.history]
    names += [f"{d}_{u}" for d, u in zip(layout.plant.dofs, layout.plant.dof_units)]
    for a in layout.actuators:
        if a.active:
            names += [f"{a.prefix}_angle_rad", f"{a.prefix}_lift_kn"]
            if a.kind in ("foil", "fin"):
                names.append(f"{a.prefix}_aoa_rad")
    return tuple(names)


class _Loop(NamedTuple):
    layout: object
    acts: list
    idx: dict
    a: np.ndarray       # plant (continuous A or discrete Ad)
    b: np.ndarray
    c: np.ndarray       # outputs [n_out, n_states]
    d: np.ndarray       # outputs [n_out, n_dof]
    pid_tf: float
    dt: float | None


def _outputs(lp, y, x, angle):
    L = lp.layout
    vals = {o.history: v for o, v in zip(L.outputs, y) if o.history}
    for i, (d, u) in enumerate(zip(L.plant.dofs, L.plant.dof_units)):
        vals[f"{d}_{u}"] = x[2 * i]
    for f in lp.acts:
        aoa = angle[f.tag] + f.inc @ x
        vals[f"{f.tag}_angle_rad"] = angle[f.tag]
        vals[f"{f.tag}_lift_kn"] = f.gain * aoa
        vals[f"{f.tag}_aoa_rad"] = aoa
    return np.array([vals[k] for k in output_names(L)])


def _y_from_state(lp, xi, f_out):
    """(plant state x, applied angles, actuator force, outputs y) at one instant."""
    n = lp.layout.plant.n_states
    x = xi[:n]
    angle = {f.tag: xi[lp.idx[f"{f.tag}_angle"]] for f in lp.acts}
    f_act = sum((f.dirn * f.gain * (angle[f.tag] + f.inc @ x) for f in lp.acts),
                np.zeros(lp.layout.plant.n_dof))
    return x, angle, f_act, lp.c @ x + lp.d @ (f_out + f_act)


def _sampled_step(lp, xi, f_out, f_mid):
    """One step k -> k+1 of the kernel's loop, linearised (see ``optiride.reference``):
    outputs from the state and the applied angles, each servo closes the fraction
    1 - exp(-dt/tau) of the gap to its PID's command, the plant advances under the
    wave force at t_k + dt/2 and the lift with the angle's ramp averaged."""
    idx, dt, n = lp.idx, lp.dt, lp.layout.plant.n_states
    x, angle, f_act, y = _y_from_state(lp, xi, f_out)
    prev = np.array([xi[idx[f"{o.name}_prev"]] if f"{o.name}_prev" in idx else 0.0
                     for o in lp.layout.outputs])
    new = np.zeros_like(xi)
    f_step = np.zeros(lp.layout.plant.n_dof)
    for f in lp.acts:
        integ = xi[idx[f"{f.tag}_int"]] if f.ki.any() else 0.0
        der = 0.0
        if f.kd.any():
            der = (lp.pid_tf * xi[idx[f"{f.tag}_der"]] + f.kd @ (y - prev)) / (lp.pid_tf + dt)
            new[idx[f"{f.tag}_der"]] = der
        command = f.sign * (f.kp @ y + integ + der)
        lam = servo_factor(f.tau, dt)
        new_angle = angle[f.tag] + lam * (command - angle[f.tag])
        new[idx[f"{f.tag}_angle"]] = new_angle
        mean_angle = angle[f.tag] + 0.5 * (new_angle - angle[f.tag])
        f_step = f_step + f.dirn * f.gain * (mean_angle + f.inc @ x)
        if f.ki.any():
            new[idx[f"{f.tag}_int"]] = integ + dt * (f.ki @ y)
    for o, v in zip(lp.layout.outputs, y):
        if f"{o.name}_prev" in idx:
            new[idx[f"{o.name}_prev"]] = v
    new[:n] = lp.a @ x + lp.b @ (f_mid + f_step)
    return new, _outputs(lp, y, x, angle)


def _continuous_step(lp, xi, f_out, f_mid):
    """The time derivative of the ideal continuous loop. Each PID's command is
    u = s (K0 . y + I - der/Tf), K0 = Kp + Kd/Tf, I' = Ki . y, der' = (Kd . y - der)/Tf.
    With a servo lag the angle is a state, alpha' = (u - alpha) / tau; without one
    alpha = u, and y = C x + D (F + f_act(alpha)) holds alpha: that algebraic loop is
    solved (one linear system over the outputs)."""
    idx, tf, n = lp.idx, lp.pid_tf, lp.layout.plant.n_states
    x = xi[:n]
    lagged = [f for f in lp.acts if f.tau > 0.0]
    direct = [f for f in lp.acts if f.tau <= 0.0]

    def rest(f):
        return f.sign * ((xi[idx[f"{f.tag}_int"]] if f.ki.any() else 0.0)
                         - (xi[idx[f"{f.tag}_der"]] / tf if f.kd.any() else 0.0))
    angle = {f.tag: xi[idx[f"{f.tag}_angle"]] for f in lagged}
    # y = y0 + sum over direct actuators of push_f * angle_f, angle_f = k0_f . y + r_f
    f_known = sum((f.dirn * f.gain * (angle[f.tag] + f.inc @ x) for f in lagged),
                  np.zeros(lp.layout.plant.n_dof))
    y0 = lp.c @ x + lp.d @ (f_out + f_known)
    m = np.eye(len(y0))
    for f in direct:
        push = lp.d @ (f.dirn * f.gain)
        k0 = f.sign * (f.kp + f.kd / tf)
        y0 = y0 + push * (rest(f) + f.inc @ x)
        m = m - np.outer(push, k0)
    y = np.linalg.solve(m, y0)
    for f in direct:
        angle[f.tag] = f.sign * ((f.kp + f.kd / tf) @ y) + rest(f)
    f_act = sum((f.dirn * f.gain * (angle[f.tag] + f.inc @ x) for f in lp.acts),
                np.zeros(lp.layout.plant.n_dof))
    new = np.zeros_like(xi)
    for f in lp.acts:
        if f.ki.any():
            new[idx[f"{f.tag}_int"]] = f.ki @ y
        if f.kd.any():
            new[idx[f"{f.tag}_der"]] = (f.kd @ y - xi[idx[f"{f.tag}_der"]]) / tf
        if f.tau > 0.0:
            command = f.sign * ((f.kp + f.kd / tf) @ y) + rest(f)
            new[idx[f"{f.tag}_angle"]] = (command - angle[f.tag]) / f.tau
    new[:n] = lp.a @ x + lp.b @ (f_mid + f_act)
    return new, _outputs(lp, y, x, angle)


def layout_closed_loop(layout, speed, gains=None, dt=None):
    """The linear closed loop (module doc) of a layout at speed [m/s] as a
    :class:`LinearLoop`. gains: the layout's gains (``layout.gain_names``; a mean
    deflection only shifts mean values and drops out), None for zero gains (actuators
    held fixed); dt [s]: None for the continuous loop, else the kernel's sampled loop.
    The step functions are linear in (state, wave force), so the matrices are read off
    them column by column."""
    g = np.zeros(layout.n_gains) if gains is None else validate_gains(gains, layout.gain_names)[0]
    acts = _loop_actuators(layout, speed, g)
    a, b = layout.plant.state_space()
    c = np.array([o.c for o in layout.outputs])
    d = np.array([o.d for o in layout.outputs])
    idx = _state_names(layout, acts, dt is not None)
    if dt is None:
        step, plant = _continuous_step, (a, b)
    else:
        step, plant = _sampled_step, zoh(a, b, dt)
    lp = _Loop(layout, acts, idx, plant[0], plant[1], c, d, layout.pid.derivative_filter_s, dt)
    n, m = len(idx), layout.plant.n_dof
    zero, zf = np.zeros(n), np.zeros(m)
    a_cl, c_cl = (np.array(v).T for v in zip(*(step(lp, col, zf, zf) for col in np.eye(n))))
    b_out, d_cl = (np.array(v).T for v in zip(*(step(lp, zero, col, zf) for col in np.eye(m))))
    b_mid = np.array([step(lp, zero, zf, col)[0] for col in np.eye(m)]).T
    if dt is None:  # continuous: F(t_k) and F(t_k + dt/2) are one and the same input
        b_out, b_mid = b_out + b_mid, np.zeros_like(b_mid)
    return LinearLoop(a_cl, b_out, b_mid, c_cl, d_cl, dt, output_names(layout))


def closed_loop(vessel, speed_kn, gains=None, pid=PIDStructure(), dt=None,
                controllers="wva-pid"):
    """The linear closed loop of a heave-pitch vessel (``optiride.heave_pitch``'s layout
    with ``controllers``) at speed_kn [kn]; see :func:`layout_closed_loop`."""
    return layout_closed_loop(vessel_layout(vessel, controllers, pid), knots_to_ms(speed_kn),
                              gains, dt)


def closed_loop_response(vessel, speed_kn, omega_e, gains=None, pid=PIDStructure(), dt=None,
                         heading=math.pi):
    """Waves -> every output of the loop (``output_names``) with actuators and control,
    per metre of wave amplitude: dict name -> complex [n_freq] (units: the name's, per m)."""
    f3, f5, _ = wave_force_response(vessel, speed_kn, omega_e, heading)
    loop = closed_loop(vessel, speed_kn, gains, pid, dt)
    h = loop.response(omega_e)
    y = h[:, :, 0] * f3[:, None] + h[:, :, 1] * f5[:, None]
    return {name: y[:, j] for j, name in enumerate(loop.outputs)}


# ---------------------------------------------------------------------------------------
# Predictions for a sea condition


def predict(vessel, condition, gains=None, pid=PIDStructure(), dt=None, n_freq=6000,
            band=SYNTHESIS_BAND):
    """Linear prediction of the WVA statistics in a ``SeaCondition``.

    Returns a dict: ``wva_mean_square_m2s4`` [m^2/s^4], ``wva_rms_ms2``,
    ``wva_mean_abs_ms2`` (Gaussian, sqrt(2/pi) rms) [m/s^2], ``wva_freq_rad_s``
    (sqrt(m0/m_-2), the simulator's mean frequency), ``msi_pct`` (from mean |WVA|
    and that frequency), ``weighted_rms_ms2`` (eq. 12), ``msdv_ms15`` over the record
    [m/s^1.5], the rms of each of the loop's outputs named as the simulator's metrics
    (``tf_angle_rms_rad``, ``tf_aoa_rms_rad``, ``tf_lift_rms_kn``, ...), ``omega_e`` [rad/s] and
    ``wva_spectrum`` [m^2 s^-3 rad^-1], ``stable`` and ``approximations``.
    Raises ``ValueError`` when the closed loop is unstable.
    """
    c = condition
    loop = closed_loop(vessel, c.speed_kn, gains, pid, dt)
    if not loop.is_stable():
        raise ValueError(f"predict: the linear closed loop is unstable for gains {gains!r}")
    w = np.linspace(band[0], band[1], int(n_freq))
    h = loop.response(w)
    if waves.is_one_to_one(c.speed, c.heading):
        s_e = sea_spectrum(w, c, band)
        f3, f5, note = wave_force_response(vessel, c.speed_kn, w, c.heading)
        y = h[:, :, 0] * f3[:, None] + h[:, :, 1] * f5[:, None]
        s_y = np.abs(y) ** 2 * s_e[:, None]
    else:
        s_y, note = _branched_response_spectrum(vessel, c, w, h)
    ms = np.trapezoid(s_y, w, axis=0)
    j_wva = loop.outputs.index("wva_ms2")
    s_wva = s_y[:, j_wva]
    m0 = ms[j_wva]
    # The simulator's mean frequency sqrt(E[a^2] / E[v^2]), v = the bow velocity whose
    # spectrum is S_a / omega^2: sqrt(m0 / m_-2).
    freq = math.sqrt(m0 / np.trapezoid(s_wva / w**2, w))
    weighted_ms = np.trapezoid(np.abs(sickness_filter_response(w)) ** 2 * s_wva, w)
    rms = math.sqrt(m0)
    mean_abs = math.sqrt(2.0 / math.pi) * rms
    out = {"wva_mean_square_m2s4": float(m0), "wva_rms_ms2": rms, "wva_mean_abs_ms2": mean_abs,
           "wva_freq_rad_s": freq, "msi_pct": float(msi_percent(mean_abs, freq)),
           "weighted_rms_ms2": math.sqrt(weighted_ms),
           "msdv_ms15": math.sqrt(weighted_ms * c.duration_s),
           "omega_e": w, "wva_spectrum": s_wva, "stable": True}
    for j, name in enumerate(loop.outputs):  # e.g. tf_angle_rad -> tf_angle_rms_rad
        base, unit = name.rsplit("_", 1)
        out[f"{base}_rms_{unit}"] = float(math.sqrt(ms[j]))
    approx = ["linear: no saturation, emergence or cavitation; eq. 17 incidence linearised"]
    if note:
        approx.append(note)
    if abs(c.speed_kn - 40.0) > 1e-9 and not hasattr(vessel, "wave_force_gains"):
        approx.append(f"hull coefficients at {c.speed_kn:g} kn: the 40 kn set")
    out["approximations"] = tuple(approx)
    return out
