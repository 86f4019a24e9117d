"""Physical constants and unit conversions, in one place.

optiride works in SI and radians inside, with the seed paper's mass and force units
(tonnes and kN, so that kN / t = m/s^2). Knots and degrees appear only at the edges.
"""

import math

#: Standard gravity [m/s^2] (the value used by the seed paper's MSI formula, ref. [23]).
G = 9.81
#: One international knot [m/s].
KNOT = 0.514444
#: Sea-water density [t/m^3] (ITTC 7.5-02-01-03, 15 degC; MODEL_REFERENCE section 7).
RHO_SEA = 1.025
#: Standard atmospheric pressure [kPa].
P_ATM_KPA = 101.325
#: Vapour pressure of sea water at 15 degC [kPa] (ITTC 7.5-02-01-03: 1.70 kPa at 15 degC).
P_VAPOUR_KPA = 1.70


def knots_to_ms(speed_kn):
    """Ship speed [kn] -> [m/s]."""
    return speed_kn * KNOT


def ms_to_knots(speed_ms):
    """Ship speed [m/s] -> [kn]."""
    return speed_ms / KNOT


def deg(angle_rad):
    """Angle [rad] -> [deg]."""
    return angle_rad * 180.0 / math.pi


def rad(angle_deg):
    """Angle [deg] -> [rad]."""
    return angle_deg * math.pi / 180.0
