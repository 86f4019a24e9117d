"""Actuators: saturations, lift (eq. 15), the T-foil's flow incidence (eq. 17), emergence
and cavitation. Angles [rad], rates [rad/s], forces [kN], speeds [m/s], depths [m].

These scalar functions are the reference definitions; the compiled kernel
(``optiride.kernel``) inlines the same arithmetic and is tested equal to them through
``optiride.reference``.
"""

from __future__ import annotations

import math

from .constants import G, P_ATM_KPA, P_VAPOUR_KPA, RHO_SEA


def actuator_step(angle, command, rate_max, angle_min, angle_max, dt):
    """One sample of a physical actuator: the position moves toward the command at no
    more than ``rate_max`` [rad/s] and stays within [angle_min, angle_max] [rad].

    This is eqs 16-17's AmpSat(RateSat(command)) for an actuator whose position is both
    rate- and amplitude-limited (the hydraulic ram cannot travel past its stops, so the
    rate limiter does not wind up beyond them). Returns the new angle [rad].
    """
    step = command - angle
    max_step = rate_max * dt
    if step > max_step:
        step = max_step
    elif step < -max_step:
        step = -max_step
    new = angle + step
    if new > angle_max:
        new = angle_max
    elif new < angle_min:
        new = angle_min
    return new


def effective_tfoil_angle(angle, pitch, heave_rate, pitch_rate, x_foil, speed):
    """Eq. 17: alpha_eff = alpha - x5 - atan((dx3 - x_foil dx5) / U) [rad].

    angle: mechanical foil angle [rad]; pitch x5 [rad, bow down +]; heave_rate dx3 [m/s,
    up +]; pitch_rate dx5 [rad/s]; x_foil [m ahead of c.o.g.]; speed U [m/s]. The foil
    rising through the water (dx3 - x dx5 > 0) sees the flow from above: less incidence.
    The OCR of eq. 17 is garbled; these signs follow from the conventions of eq. 1-2.
    """
    return angle - pitch - math.atan((heave_rate - x_foil * pitch_rate) / speed)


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


#: Width of the logistic in the smooth cavitation variant [-, in units of Cp].
CAVITATION_SMOOTH_WIDTH = 0.05


def smooth_cavitation(margin):
    """A smooth 0-1 cavitation indicator of margin = -Cp,min - sigma [-]:
    0.5 (1 + z / sqrt(1 + z^2)), z = margin / w, w = CAVITATION_SMOOTH_WIDTH.

    An algebraic sigmoid: 0.5 at the cavitation inception point, -> 1 when cavitating,
    -> 0 with margin; differentiable everywhere (for gradient-free search it smooths the
    step of the cavitating-time fraction)."""
    z = margin / CAVITATION_SMOOTH_WIDTH
    return 0.5 * (1.0 + z / math.sqrt(1.0 + z * z))
