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
  the discrete PID of ``optiride.controllers``), evaluated at z = exp(j omega dt). Its
  mean square equals the expected time-domain mean square of the unsaturated kernel.

Mean |WVA| is predicted for a Gaussian process, mean |a| = sqrt(2/pi) * rms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from . import waves
from .actuators import lift_coefficient
from .comfort import SICKNESS_FILTER, msi_percent
from .constants import knots_to_ms
from .conditions import force_gains
from .controllers import N_GAINS, PIDStructure, validate_gains
from .statespace import ship_state_space, zoh

#: Encounter-frequency band of the time-domain wave synthesis [rad/s]
#: (``waves.random_phase_components``); predictions integrate over the same band.
SYNTHESIS_BAND = (0.2, 12.0)

# ---------------------------------------------------------------------------------------
# Open-loop blocks of Fig. 10


def jw(omega_e):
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

#: Outputs of :class:`LinearLoop`, with units (per metre of wave amplitude in responses).
OUTPUTS = ("wva_ms2", "heave_m", "pitch_rad", "tf_angle_rad", "fl_angle_rad", "tf_aoa_rad",
           "tf_lift_kn", "fl_lift_kn")


@dataclass(frozen=True)
class LinearLoop:
    """xi' = A xi + B F (continuous) or xi_{k+1} = A xi_k + B_out F(t_k) + B_mid
    F(t_k + dt/2) (sampled), outputs y = C xi + D F(t_k) with rows ``OUTPUTS``; F is the
    wave (heave force [kN], pitch moment [kN m]). dt [s] is None for continuous."""

    a: np.ndarray
    b_out: np.ndarray
    b_mid: np.ndarray
    c: np.ndarray
    d: np.ndarray
    dt: float | None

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
        """[n_freq, n_outputs, 2] complex response to a unit wave force phasor."""
        omega_e = np.asarray(omega_e, dtype=float)
        n = self.a.shape[0]
        if self.dt is None:
            lam = jw(omega_e)
            b = np.broadcast_to(self.b_out, (len(lam), n, 2))
        else:
            lam = np.exp(jw(omega_e) * self.dt)
            half = np.exp(jw(omega_e) * self.dt / 2)[:, None, None]
            b = self.b_out + self.b_mid * half
        x = np.linalg.solve(lam[:, None, None] * np.eye(n) - self.a, b)
        return np.einsum("oi,fij->foj", self.c, x) + self.d


def _foil_terms(foil, speed):
    """(lift gain [kN/rad], force direction [1, -x], incidence row over (x3, dx3, x5, dx5)):
    lift = gain * (alpha - row . x); eq. 17 linearised for a foil with flow terms."""
    gain = lift_coefficient(foil.area, foil.cl_alpha, speed) * foil.lift_scale
    flow = (np.array([0.0, 1.0 / speed, 1.0, -foil.x / speed]) if foil.flow_terms
            else np.zeros(4))
    return gain, np.array([1.0, -foil.x]), flow


def closed_loop(vessel, speed_kn, gains=None, pid=PIDStructure(), dt=None):
    """The linear closed loop (module doc) as a :class:`LinearLoop`.

    gains: 7 gains (``controllers.GAIN_COLUMNS``; the flaps' mean ``fl_mean_rad`` only
    shifts mean values and drops out), None for zero gains (actuators held fixed);
    dt [s]: None for the continuous loop, else the kernel's sampled loop."""
    g = np.zeros(N_GAINS) if gains is None else validate_gains(gains)[0]
    speed = knots_to_ms(speed_kn)
    a, b, c_wva, d_wva = ship_state_space(vessel.hull, vessel.wva_x)
    foils = []  # (index 0 = T-foil / 1 = flaps, foil, (kp, ki, kd), gain, direction, flow)
    for i, (foil, k) in enumerate(((vessel.tfoil, g[0:3]), (vessel.flaps, g[3:6]))):
        if foil is not None:
            foils.append((i, foil, k) + _foil_terms(foil, speed))
    # States beyond the plant's four: [angle per foil (sampled only)], integrator per
    # foil with Ki != 0, derivative-filter state per foil with Kd != 0, [previous WVA].
    names = ["x3", "dx3", "x5", "dx5"]
    if dt is not None:
        names += [f"ang{i}" for i, *_ in foils]
    names += [f"int{i}" for i, _, k, *_ in foils if k[1] != 0.0]
    names += [f"der{i}" for i, _, k, *_ in foils if k[2] != 0.0]
    if dt is not None and any(f"der{i}" in names for i, *_ in foils):
        names.append("e_prev")
    idx = {n: j for j, n in enumerate(names)}
    tf = pid.derivative_filter_s
    ad, bd = (a, b) if dt is None else zoh(a, b, dt)

    def step(xi, f_out, f_mid):
        """One step (sampled) or the derivative (continuous) of the loop: linear in its
        arguments, so its matrices are read off unit vectors below."""
        x = xi[:4]
        new = np.zeros_like(xi)
        y = np.zeros(len(OUTPUTS))
        if dt is None:
            # Continuous: alpha = s (K0 e + Ki int - Kd/Tf der), K0 = Kp + Kd/Tf, and
            # e = C x + D (F + f_act(alpha)): solve this algebraic loop for e.
            e0, de, parts = c_wva @ x + d_wva @ f_out, 0.0, {}
            for i, foil, (kp, ki, kd), gain, dirn, flow in foils:
                k0 = foil.feedback_sign * (kp + kd / tf)
                rest = foil.feedback_sign * (ki * xi[idx[f"int{i}"]] if ki else 0.0)
                rest -= foil.feedback_sign * (kd / tf * xi[idx[f"der{i}"]] if kd else 0.0)
                push = d_wva @ dirn * gain
                e0 += push * (rest - flow @ x)
                de += push * k0
                parts[i] = (k0, rest)
            e = e0 / (1.0 - de)
            angle = {i: parts[i][0] * e + parts[i][1] for i in parts}
        else:
            e = c_wva @ x + d_wva @ f_out
            angle = {i: xi[idx[f"ang{i}"]] for i, *_ in foils}
            for i, foil, k, gain, dirn, flow in foils:
                e += d_wva @ dirn * gain * (angle[i] - flow @ x)
        f_act = np.zeros(2)
        for i, foil, (kp, ki, kd), gain, dirn, flow in foils:
            lift = gain * (angle[i] - flow @ x)
            f_act += dirn * lift
            y[OUTPUTS.index(("tf" if i == 0 else "fl") + "_lift_kn")] = lift
            if dt is None:
                if ki:
                    new[idx[f"int{i}"]] = e
                if kd:
                    new[idx[f"der{i}"]] = (e - xi[idx[f"der{i}"]]) / tf
                continue
            integ = xi[idx[f"int{i}"]] if ki else 0.0
            der = 0.0
            if kd:
                der = (tf * xi[idx[f"der{i}"]] + kd * (e - xi[idx["e_prev"]])) / (tf + dt)
                new[idx[f"der{i}"]] = der
            new[idx[f"ang{i}"]] = foil.feedback_sign * (kp * e + integ + der)
            if ki:
                new[idx[f"int{i}"]] = integ + dt * ki * e
        if "e_prev" in idx:
            new[idx["e_prev"]] = e
        new[:4] = ad @ x + bd @ (f_mid + f_act)
        y[0], y[1], y[2] = e, x[0], x[2]
        for i, foil, k, gain, dirn, flow in foils:
            y[3 + i] = angle[i]
            if i == 0:
                y[5] = angle[i] - flow @ x
        return new, y

    n = len(names)
    zero_f = np.zeros(2)
    cols = [step(col, zero_f, zero_f) for col in np.eye(n)]
    a_cl = np.array([c[0] for c in cols]).T
    c_cl = np.array([c[1] for c in cols]).T
    out = [step(np.zeros(n), col, zero_f) for col in np.eye(2)]
    mid = [step(np.zeros(n), zero_f, col) for col in np.eye(2)]
    b_out = np.array([o[0] for o in out]).T
    d_cl = np.array([o[1] for o in out]).T
    b_mid = np.array([m[0] for m in mid]).T
    if dt is None:  # continuous: one wave-force input
        b_out, b_mid = b_out + b_mid, np.zeros_like(b_mid)
    return LinearLoop(a_cl, b_out, b_mid, c_cl, d_cl, dt)


def closed_loop_response(vessel, speed_kn, omega_e, gains=None, pid=PIDStructure(), dt=None,
                         heading=math.pi):
    """Waves -> every output of ``OUTPUTS`` with actuators and control, per metre of
    wave amplitude: dict name -> complex [n_freq] (units: the name's, per m)."""
    f3, f5, _ = wave_force_response(vessel, speed_kn, omega_e, heading)
    h = closed_loop(vessel, speed_kn, gains, pid, dt).response(omega_e)
    y = h[:, :, 0] * f3[:, None] + h[:, :, 1] * f5[:, None]
    return {name: y[:, j] for j, name in enumerate(OUTPUTS)}


# ---------------------------------------------------------------------------------------
# Predictions for a sea condition


def predict(vessel, condition, gains=None, pid=PIDStructure(), dt=None, n_freq=6000,
            band=SYNTHESIS_BAND):
    """Linear prediction of the WVA statistics in a ``SeaCondition``.

    Returns a dict: ``wva_ms_m2s4`` mean square [m^2/s^4], ``wva_rms_ms2``,
    ``wva_mean_abs_ms2`` (Gaussian, sqrt(2/pi) rms) [m/s^2], ``wva_freq_rad_s``
    (sqrt(m2/m0), the simulator's jerk-based frequency), ``msi_pct`` (from mean |WVA|
    and that frequency), ``weighted_rms_ms2`` (eq. 12), ``msdv_ms15`` over the record
    [m/s^1.5], each output's rms (``<name>_rms``), ``omega_e`` [rad/s] and
    ``wva_spectrum`` [m^2 s^-3 rad^-1], ``stable`` and ``approximations``.
    Raises ``ValueError`` when the closed loop is unstable.
    """
    c = condition
    loop = closed_loop(vessel, c.speed_kn, gains, pid, dt)
    if not loop.is_stable():
        raise ValueError(f"predict: the linear closed loop is unstable for gains {gains!r}")
    w = np.linspace(band[0], band[1], int(n_freq))
    s_e = sea_spectrum(w, c, band)
    f3, f5, note = wave_force_response(vessel, c.speed_kn, w, c.heading)
    h = loop.response(w)
    y = h[:, :, 0] * f3[:, None] + h[:, :, 1] * f5[:, None]
    s_y = np.abs(y) ** 2 * s_e[:, None]
    ms = np.trapezoid(s_y, w, axis=0)
    s_wva = s_y[:, 0]
    m0 = ms[0]
    m2 = np.trapezoid(w**2 * s_wva, w)
    if dt is not None:  # the simulator's finite-difference jerk, undone for a sinusoid
        m2 = np.trapezoid((2.0 / dt * np.sin(w * dt / 2)) ** 2 * s_wva, w)
        freq = 2.0 / dt * math.asin(min(1.0, math.sqrt(m2 / m0) * dt / 2))
    else:
        freq = math.sqrt(m2 / m0)
    weighted_ms = np.trapezoid(np.abs(sickness_filter_response(w)) ** 2 * s_wva, w)
    rms = math.sqrt(m0)
    mean_abs = math.sqrt(2.0 / math.pi) * rms
    out = {"wva_ms_m2s4": float(m0), "wva_rms_ms2": rms, "wva_mean_abs_ms2": mean_abs,
           "wva_freq_rad_s": freq, "msi_pct": float(msi_percent(mean_abs, freq)),
           "weighted_rms_ms2": math.sqrt(weighted_ms),
           "msdv_ms15": math.sqrt(weighted_ms * c.duration_s),
           "omega_e": w, "wva_spectrum": s_wva, "stable": True}
    for j, name in enumerate(OUTPUTS):
        out[f"{name}_rms"] = float(math.sqrt(ms[j]))
    approx = ["linear: no saturation, emergence or cavitation; eq. 17 incidence linearised"]
    if note:
        approx.append(note)
    if abs(c.speed_kn - 40.0) > 1e-9:
        approx.append(f"hull coefficients at {c.speed_kn:g} kn: the 40 kn set")
    out["approximations"] = tuple(approx)
    return out
