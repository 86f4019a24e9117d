"""Actuators: saturations, lift (eq. 15), the T-foil's flow incidence (eq. 17), emergence
and cavitation. Angles [rad], rates [rad/s], forces [kN], speeds [m/s], depths [m].

These scalar functions are the reference definitions; the compiled kernel
(``optiride.kernel``) inlines the same arithmetic and is tested equal to them through
``optiride.reference``.
"""

from __future__ import annotations

import math

from .constants import G, P_ATM_KPA, P_VAPOUR_KPA, RHO_SEA


def servo_factor(servo_time, dt):
    """Fraction of the gap to its command that a first-order servo of time constant
    servo_time [s] closes in one step dt [s] under a held command: 1 - exp(-dt/tau)
    (1 for tau = 0: no lag)."""
    return 1.0 if servo_time <= 0.0 else 1.0 - math.exp(-dt / servo_time)


def actuator_update(angle, command, rate_max, angle_min, angle_max, dt, lag=1.0):
    """One sample of a physical actuator, eqs 16-17's AmpSat(RateSat(command)).

    The servo closes the fraction ``lag`` (``servo_factor``) of the gap to the command
    [rad], at no more than ``rate_max`` [rad/s], and the position stays within
    [angle_min, angle_max] [rad] (the ram cannot travel past its stops, so the rate
    limiter does not wind up beyond them). Returns (new angle [rad], rate limit active,
    amplitude limit active): a limit is *active* when it cut the step.
    """
    step = (command - angle) * lag
    max_step = rate_max * dt
    rate_active = step > max_step or step < -max_step
    if step > max_step:
        step = max_step
    elif step < -max_step:
        step = -max_step
    new = angle + step
    amp_active = new > angle_max or new < angle_min
    if new > angle_max:
        new = angle_max
    elif new < angle_min:
        new = angle_min
    return new, rate_active, amp_active


def actuator_margins(angle, command, rate_max, angle_min, angle_max, dt, lag=1.0):
    """The signed margins of :func:`actuator_update`'s limits, positive while a limit
    cuts the step (the crossing-time fractions, ``optiride.metrics.crossing_portion``).

    Parameters
    ----------
    angle, command : float
        The angle and the command [rad].
    rate_max : float
        The rate limit [rad/s].
    angle_min, angle_max : float
        The stops [rad].
    dt : float
        The step [s].
    lag : float
        The servo's factor (``servo_factor``).

    Returns
    -------
    (float, float)
        Rate margin |step| - rate_max dt [rad] (the unlimited step's excess over the
        rate step) and amplitude margin max(new - angle_max, angle_min - new) [rad] (the
        rate-limited angle's excess over its nearer stop), in the order and arithmetic
        of :func:`actuator_update`, whose flags are these margins > 0.
    """
    step = (command - angle) * lag
    max_step = rate_max * dt
    rate = abs(step) - max_step
    new = angle + min(max(step, -max_step), max_step)
    return rate, max(new - angle_max, angle_min - new)


def actuator_step(angle, command, rate_max, angle_min, angle_max, dt, lag=1.0):
    """The new angle [rad] of :func:`actuator_update`."""
    return actuator_update(angle, command, rate_max, angle_min, angle_max, dt, lag)[0]


# Cephes atan.c (S. L. Moshier), double precision: relative error about 1e-16.
ATAN_P = (-8.750608600031904122785e-01, -1.615753718733365076637e01,
           -7.500855792314704667340e01, -1.228866684490136173410e02,
           -6.485021904942025371773e01)
ATAN_Q = (2.485846490142306297962e01, 1.650270098316988542046e02,
           4.328810604912902668951e02, 4.853903996359136964868e02,
           1.945506571482613964425e02)
_T3P8 = 2.41421356237309504880
_MOREBITS = 6.123233995736765886130e-17


def atan(x):
    """arctan(x) [rad] to about 1 ulp: Cephes' rational approximation P4/Q5 with its range
    reduction (|x| <= 0.66; 0.66-2.414 via (x-1)/(x+1); beyond via -1/x), evaluated with
    ONE division.

    With the reduced argument t = N/D and z = t^2, t + t z P(z)/Q(z) equals
    N (Q~ + N^2 P~) / (D Q~), where P~ = D^8 P(N^2/D^2) and Q~ = D^10 Q(N^2/D^2) are
    homogeneous polynomials in (N^2, D^2). Written with selects rather than branches so
    that the compiled kernel, which jits this very function, vectorises it; the
    reference uses it too, so both take the same rounding. For |x| > 1e20, D is clamped
    at 1e20 (the term 1/|x| is then below half an ulp of pi/2)."""
    ax = abs(x)
    big = ax > _T3P8
    mid = (ax > 0.66) and not big
    y = 0.5 * math.pi if big else (0.25 * math.pi if mid else 0.0)
    more = _MOREBITS if big else (0.5 * _MOREBITS if mid else 0.0)
    n = -1.0 if big else (ax - 1.0 if mid else ax)
    d = min(ax, 1e20) if big else (ax + 1.0 if mid else 1.0)
    a = n * n
    b = d * d
    b2 = b * b
    b3 = b2 * b
    b4 = b2 * b2
    p = (((ATAN_P[0] * a + ATAN_P[1] * b) * a + ATAN_P[2] * b2) * a + ATAN_P[3] * b3) * a \
        + ATAN_P[4] * b4
    q = ((((a + ATAN_Q[0] * b) * a + ATAN_Q[1] * b2) * a + ATAN_Q[2] * b3) * a
         + ATAN_Q[3] * b4) * a + ATAN_Q[4] * b4 * b
    r = y + (n * (q + a * p) / (d * q) + more)
    return r if x >= 0.0 else -r


def effective_foil_angle(angle, pitch, heave_rate, pitch_rate, x_foil, speed):
    """Eq. 17: alpha_eff = alpha - x5 - atan((dx3 - x_foil dx5) / U) [rad].

    angle: mechanical foil angle [rad]; pitch x5 [rad, bow down +]; heave_rate dx3 [m/s,
    up +]; pitch_rate dx5 [rad/s]; x_foil [m ahead of c.o.g.]; speed U [m/s]. The foil
    rising through the water (dx3 - x dx5 > 0) sees the flow from above: less incidence.
    The OCR of eq. 17 is garbled; these signs follow from the conventions of eq. 1-2.
    """
    return angle - pitch - atan((heave_rate - x_foil * pitch_rate) * (1.0 / speed))


def lift_coefficient(area, cl_alpha, speed, rho=RHO_SEA):
    """Eq. 15 gain: 0.5 rho A C_L_alpha U^2 [kN/rad] (rho in t/m^3 gives kN)."""
    return 0.5 * rho * area * cl_alpha * speed * speed


def submergence(depth, x_foil, heave, pitch, eta_local):
    """Depth of the foil below the local wave surface [m]: its still-water depth, plus
    the local elevation, minus the hull's vertical displacement there (x3 - x x5)."""
    return depth + eta_local - (heave - x_foil * pitch)


def cavitation_number(depth, speed, rho=RHO_SEA):
    """sigma = (p_atm + rho g h - p_v) / (0.5 rho U^2) [-] at depth h [m], speed U [m/s]
    (MODEL_REFERENCE s8). Pressures in kPa, rho in t/m^3."""
    h = depth if depth > 0.0 else 0.0
    return (P_ATM_KPA + rho * G * h - P_VAPOUR_KPA) / (0.5 * rho * speed * speed)


def minus_cp_min(alpha, c0, c1, c2):
    """-Cp,min(alpha) = c0 + c1 |alpha_deg| + c2 alpha_deg^2 [-] (alpha in rad).

    The default coefficients (0.41, 0.16, 0.035) fit approximate inviscid suction peaks
    of a NACA 0012 section (-Cp,min about 0.41, 1.6 and 3.9 at 0, 4 and 8 deg; the growth
    with incidence is thin-aerofoil leading-edge suction). Not in the seed: foil
    parameters that users should replace with their section's data.
    """
    a = abs(alpha) * (180.0 / math.pi)
    return c0 + c1 * a + c2 * a * a


#: Half-width of the smooth cavitation indicator's ramp [-, in units of Cp].
CAVITATION_SMOOTH_WIDTH = 0.1


def smooth_cavitation(margin):
    """A smooth 0-1 cavitation indicator of margin = -Cp,min - sigma [-]: the C1
    smoothstep 0.5 + 0.75 z - 0.25 z^3 of z = margin / w clipped to [-1, 1],
    w = CAVITATION_SMOOTH_WIDTH. It is 0.5 at inception, 1 when cavitating by more than
    w, 0 with a margin of w or more, and has no kinks (for the search it smooths the
    step of the cavitating-time fraction)."""
    z = margin * (1.0 / CAVITATION_SMOOTH_WIDTH)
    z = 1.0 if z > 1.0 else (-1.0 if z < -1.0 else z)
    return 0.5 + 0.75 * z - 0.25 * z * z * z
