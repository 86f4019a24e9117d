"""The time-fraction metrics measured at their threshold crossings.

Truth (not from the code): a margin A sin(w t + phi) - c is positive for the part
acos(c / A) / pi of every whole period. A foil whose submergence does not depend on
the state (no immersion terms, a still actuator: no lift, so the hull stays at rest)
in a regular wave of elevation A sin(w t + phi) at depth d is out of the water
(h = d + eta < 0) for acos(d / A) / pi of the time, and above its emergence ramp
depth r (lift fraction below 1) for acos((d - r) / A) / pi. The real generated kernel
is run on that layout for a range of steps dt, each at phases spread over one step
(the error of a count of steps depends on where the crossings fall between the
samples), and its fractions' RMS error over the phases must fall as dt^2 (observed
order >= 1.8), where a count of the steps at which the condition holds (the kernel's
reading before) falls as dt (order 0.7-1.3). A count's RMS error over the phases is
sqrt(f (1 - f)) / N for N steps a period, f the fractional part of the truth times N:
the truths and steps here keep f away from 0 and 1 (where a count is exact by luck). The same for the accumulator's own
function, ``optiride.metrics.crossing_portion``, on a sinusoid. The kernel equals the
plain reference (``optiride.reference``) on the same layout; on the ferry's layouts
with every optional physics on, ``tests/test_core_reference.py`` and
``tests/test_layout.py`` hold the two equal.
"""

import math

import numpy as np
import pytest

from optiride.layout import (Actuator, Controller, ControllerInput, FoilModel, Layout,
                             Output, Plant)
from optiride.loop import prepare_loop
from optiride.metrics import actuator_metrics, crossing_portion, crossing_series
from optiride.reference import simulate_one
from optiride.simulate import evaluate_chunk

#: The wave: amplitude [m], period [s]; the record is whole periods.
AMP, PERIOD = 1.0, 4.0
RECORD_S, TRANSIENT_STEPS = 10 * PERIOD, 5
DEPTH, RAMP = 0.45, 0.8
DTS = (0.08, 0.04, 0.02, 0.01)
PHASES = 8


def observed_order(dts, errors):
    """The slope of log(error) over log(dt), least squares."""
    return float(np.polyfit(np.log(dts), np.log(errors), 1)[0])


def _layout():
    """One DOF, one foil in the water whose submergence is its depth plus the wave's
    elevation (no immersion, incidence or flow terms), a P controller on the
    displacement, the foil's metrics."""
    plant = Plant(("heave",), ("m",), mass=((1.0,),), damping=((1.0,),), stiffness=((1.0,),))
    foil = Actuator("foil", "fo", "foil", area=1.0, cl_alpha=3.0, force=(1.0,), depth=DEPTH,
                    immersion=(0.0, 0.0), eta_x=0.0, incidence=(0.0, 0.0), flow_velocity=None,
                    angle_min=-0.3, angle_max=0.3, rate_max=0.5, servo_time=0.1, sign=1.0,
                    physics=FoilModel(emergence=(RAMP, 0.0), a0=6.0, section_cl_alpha=3.0))
    y = Output("y", "m", (1.0, 0.0), (0.0,), ("rad_per_m", "rad_per_m_s", "rad_s_per_m"))
    return Layout(plant, (foil,), (y,), (Controller("foil", (ControllerInput("y"),)),),
                  actuator_metrics(foil), name="foil in a regular wave")


def _loop(layout, dt, phase):
    n = TRANSIENT_STEPS + int(round(RECORD_S / dt))
    t = np.arange(n) * dt
    eta = AMP * np.sin(2.0 * math.pi / PERIOD * t + phase)
    z = np.zeros((n, 1))
    discrete = (np.array([[0.5, 0.0], [0.0, 0.5]]), np.zeros((2, 1)), ())
    return prepare_loop(layout, dt=dt, speed=10.0, n_transient=TRANSIENT_STEPS, force_out=z,
                        force_mid=z, eta=eta.reshape(-1, 1), discrete=discrete), eta


def _phases(dt):
    """Phases spread evenly over one step of the wave's phase."""
    return (np.arange(PHASES) + 0.5) / PHASES * (2.0 * math.pi / PERIOD * dt)


TRUTHS = {"fo_frac_emerged": math.acos(DEPTH / AMP) / math.pi,
          "fo_frac_ventilated": math.acos((DEPTH - RAMP) / AMP) / math.pi}
#: The margin of each (> 0 while the condition holds), for the count of steps.
MARGINS = {"fo_frac_emerged": lambda eta: -(DEPTH + eta),
           "fo_frac_ventilated": lambda eta: 1.0 - (DEPTH + eta) / RAMP}


@pytest.fixture(scope="module")
def errors():
    """{metric: (crossing errors, count errors)} (RMS over the phases) per dt."""
    layout = _layout()
    gains = np.zeros((1, len(layout.gain_names)))
    out = {k: ([], []) for k in TRUTHS}
    for dt in DTS:
        loops, etas = zip(*(_loop(layout, dt, ph) for ph in _phases(dt)))
        metrics, diverged = evaluate_chunk(list(loops), gains)
        assert not diverged.any()
        for k, truth in TRUTHS.items():
            cross = metrics[k][0] - truth
            count = [np.mean(MARGINS[k](eta[TRANSIENT_STEPS:]) > 0.0) - truth for eta in etas]
            out[k][0].append(float(np.sqrt(np.mean(np.square(cross)))))
            out[k][1].append(float(np.sqrt(np.mean(np.square(count)))))
    return out


@pytest.mark.parametrize("metric", sorted(TRUTHS))
def test_the_kernels_crossing_fractions_converge_as_dt_squared(errors, metric):
    cross, count = errors[metric]
    p_cross, p_count = observed_order(DTS, cross), observed_order(DTS, count)
    assert p_cross >= 1.8, (metric, p_cross, cross)
    assert 0.7 <= p_count <= 1.3, (metric, p_count, count)
    # and smaller at every step: at dt 0.08 s by more than ten times
    assert all(a < b for a, b in zip(cross, count)), (cross, count)
    assert cross[0] < 0.1 * count[0], (cross, count)


def test_the_accumulators_function_on_a_sinusoid():
    """crossing_series of A sin(w t + phi) - c over whole periods: acos(c / A) / pi
    to O(dt^2); the share of samples with a positive margin: to O(dt)."""
    a, c, w = 1.3, 0.55, 2.0 * math.pi / 3.0
    truth = math.acos(c / a) / math.pi
    dts = (0.1, 0.05, 0.025, 0.0125)
    cross, count = [], []
    for dt in dts:
        n = int(round(5 * 3.0 / dt))
        ec, en = [], []
        for ph in (np.arange(PHASES) + 0.5) / PHASES * w * dt:
            m = a * np.sin(w * np.arange(n + 1) * dt + ph) - c
            ec.append(np.mean(crossing_series(m)[1:]) - truth)
            en.append(np.mean(m[1:] > 0.0) - truth)
        cross.append(np.sqrt(np.mean(np.square(ec))))
        count.append(np.sqrt(np.mean(np.square(en))))
    assert observed_order(dts, cross) >= 1.8, cross
    assert 0.7 <= observed_order(dts, count) <= 1.3, count


def test_the_portion_of_a_step():
    """Both signs, a crossing either way, the exact zeros."""
    assert crossing_portion(2.0, 1.0) == 1.0
    assert crossing_portion(-2.0, -1.0) == 0.0
    assert crossing_portion(0.0, 0.0) == 0.0
    assert crossing_portion(3.0, -1.0) == 0.75      # positive after t = 1/4 of the step
    assert crossing_portion(-1.0, 3.0) == 0.75      # positive until 3/4
    assert crossing_portion(0.0, 1.0) == 1.0
    assert crossing_portion(1.0e-3, -1.0e-3) == 0.5


def test_the_kernel_equals_the_reference_on_the_wave_layout():
    layout = _layout()
    gains = np.array([[0.0], [0.4]])
    loop, _ = _loop(layout, 0.04, 0.3)
    metrics, diverged = evaluate_chunk([loop], gains)
    for i, row in enumerate(gains):
        ref, div, _ = simulate_one(loop, row)
        assert not div and not diverged[i, 0]
        for name, want in ref.items():
            assert metrics[name][i, 0] == pytest.approx(want, rel=1e-9, abs=1e-12), name
    assert metrics["fo_frac_emerged"][0, 0] == pytest.approx(TRUTHS["fo_frac_emerged"],
                                                             abs=2e-3)
