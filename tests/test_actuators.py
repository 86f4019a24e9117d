"""The actuator physics functions (optiride.actuators) that kernel and reference share."""

import math

import numpy as np
import pytest

from optiride import actuators as act
from optiride import kernel
from optiride.constants import knots_to_ms


def _grid():
    return np.concatenate([np.linspace(-5.0, 5.0, 20001), np.geomspace(1e-300, 1e300, 4001),
                           -np.geomspace(1e-300, 1e300, 4001),
                           [0.0, 0.66, np.nextafter(0.66, 1.0), act._T3P8,
                            np.nextafter(act._T3P8, 3.0), 1e20, 1e21]])


def test_atan_matches_libm_to_an_ulp_or_two():
    """The one-division Cephes arctan against math.atan over 600 decades: relative error
    below 4.5e-16 (2 ulp of double precision)."""
    x = _grid()
    ours = np.array([act.atan(v) for v in x])
    ref = np.array([math.atan(v) for v in x])
    rel = np.abs(ours - ref) / np.maximum(np.abs(ref), 1e-300)
    assert rel.max() < 4.5e-16, x[np.argmax(rel)]


def test_kernel_atan_is_the_same_function_bit_for_bit():
    """The kernel jits actuators.atan itself: identical results, so the kernel and the
    reference take the same rounding (tests/test_core_reference.py relies on it)."""
    x = _grid()
    assert np.array_equal(kernel.atan_array(x), np.array([act.atan(v) for v in x]))


def test_actuator_update_limits_and_flags():
    rate, lo, hi, dt = math.radians(13.5), 0.0, math.radians(15.0), 0.025
    max_step = rate * dt
    # small command: no lag, no limit
    new, r, a = act.actuator_update(0.1, 0.1 + 0.5 * max_step, rate, lo, hi, dt)
    assert new == pytest.approx(0.1 + 0.5 * max_step) and not r and not a
    # large command: the rate limit cuts the step
    new, r, a = act.actuator_update(0.1, 0.2, rate, lo, hi, dt)
    assert new == pytest.approx(0.1 + max_step) and r and not a
    # at the stop with a command beyond it: the amplitude limit cuts the step
    new, r, a = act.actuator_update(hi, hi + 1.0, rate, lo, hi, dt)
    assert new == hi and a
    # resting on the stop with the command at the stop: no limit is active
    new, r, a = act.actuator_update(lo, lo, rate, lo, hi, dt)
    assert new == lo and not r and not a
    # first-order servo: the fraction 1 - exp(-dt/tau) of the gap is closed
    lam = act.servo_factor(0.1, dt)
    assert lam == pytest.approx(1.0 - math.exp(-0.25))
    new, r, a = act.actuator_update(0.0, 0.001, rate, -hi, hi, dt, lam)
    assert new == pytest.approx(0.001 * lam) and not r
    assert act.servo_factor(0.0, dt) == 1.0


def test_cavitation_number_at_the_t_foil():
    """sigma = (p_atm + rho g h - p_v) / (0.5 rho U^2) (MODEL_REFERENCE s8) at 40 kn and
    3 m: (101.325 + 1.025 * 9.81 * 3 - 1.70) / (0.5 * 1.025 * 20.578^2) = 0.598."""
    u = knots_to_ms(40.0)
    expected = (101.325 + 1.025 * 9.81 * 3.0 - 1.70) / (0.5 * 1.025 * u * u)
    assert act.cavitation_number(3.0, u) == pytest.approx(expected, rel=1e-12)
    assert expected == pytest.approx(0.598, abs=5e-4)
    # out of the water the hydrostatic term is not negative
    assert act.cavitation_number(-1.0, u) == act.cavitation_number(0.0, u)


def test_smooth_cavitation_is_a_smooth_step():
    w = act.CAVITATION_SMOOTH_WIDTH
    assert act.smooth_cavitation(0.0) == 0.5
    assert act.smooth_cavitation(-w) == 0.0 and act.smooth_cavitation(-10 * w) == 0.0
    assert act.smooth_cavitation(w) == 1.0 and act.smooth_cavitation(10 * w) == 1.0
    m = np.linspace(-w, w, 101)
    s = np.array([act.smooth_cavitation(v) for v in m])
    assert np.all(np.diff(s) > 0)
    # C1 at the ends: the slope tends to 0 at +-w
    eps = 1e-6 * w
    assert (act.smooth_cavitation(w) - act.smooth_cavitation(w - eps)) / eps < 1e-4


def test_minus_cp_min_fit():
    """Default section data: -Cp,min about 0.41, 1.6 and 3.9 at 0, 4 and 8 deg (the fit's
    anchor points, actuators.minus_cp_min), within 0.1."""
    c = (0.41, 0.16, 0.035)
    for deg, want in ((0.0, 0.41), (4.0, 1.6), (8.0, 3.9)):
        assert act.minus_cp_min(math.radians(deg), *c) == pytest.approx(want, abs=0.1)
        assert act.minus_cp_min(-math.radians(deg), *c) == act.minus_cp_min(math.radians(deg), *c)
