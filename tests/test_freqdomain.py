"""Frequency-domain model (optiride.freqdomain) against the seed's published numbers,
physical limits, and the time-domain simulator in the linear limit."""

import dataclasses
import math

import numpy as np
import pytest

from optiride import BatchSimulator, SeaCondition, default_vessel
from optiride import freqdomain as fd
from optiride import waves
from optiride.constants import knots_to_ms

W = np.linspace(0.2, 6.0, 58001)


@pytest.fixture(scope="module")
def vessel():
    """The seed's equations as printed (MODEL_REFERENCE s3's numbers are for them)."""
    from optiride.vessel import seed_vessel

    return seed_vessel(calibrated=False)


def test_encounter_frequency_of_ssn5_peak_at_40_kn():
    # seed 000 eqs 3-7: omega0 = 0.628 rad/s is met at 1.46 rad/s at 40 kn (2 decimals).
    assert abs(waves.encounter_frequency(0.628, knots_to_ms(40.0)) - 1.46) <= 0.005


def test_sickness_filter_peak():
    # seed 000 eq. 12 / Fig. 11: peak gain 1.0 near 1.03 rad/s (MODEL_REFERENCE s6).
    g = np.abs(fd.sickness_filter_response(W))
    assert abs(g.max() - 1.0) < 0.01
    assert abs(W[g.argmax()] - 1.03) < 0.01


def test_shaping_filter_peak():
    # seed 000 eq. 13 / Fig. 13: peak 1.21 at 1.56 rad/s (MODEL_REFERENCE s5, 3 figures).
    g = np.abs(fd.shaping_filter_response(W))
    assert abs(g.max() - 1.21) < 0.005
    assert abs(W[g.argmax()] - 1.56) < 0.005


def test_wave_force_gains_at_encounter_peak(vessel):
    # seed 000 Figs 5 and 7 (read off the plots, hence 5 %): |G_F3(1.46j)| ~ 4.4e3 kN/m,
    # |G_F5(1.46j)| ~ 1.8e5 kN m/m at 40 kn; the 40 kn model is the printed one.
    f3, f5, note = fd.wave_force_response(vessel, 40.0, np.array([1.46]))
    assert note is None
    assert abs(abs(f3[0]) / 4.4e3 - 1) < 0.05
    assert abs(abs(f5[0]) / 1.8e5 - 1) < 0.05


def test_20_and_30_kn_forces_are_flagged_as_remapped(vessel):
    # MODEL_REFERENCE s4: only 40 kn is printed; the remap keeps G fixed in wave
    # frequency, so at 20 kn G(omega_e) = G_40(omega_e,40(omega)).
    for u in (20.0, 30.0):
        w_e = np.array([0.8, 1.2])
        f3, _, note = fd.wave_force_response(vessel, u, w_e)
        assert note is not None and "remapped" in note
        w = waves.wave_frequency(w_e, knots_to_ms(u))
        expected = vessel.force_model(40.0)[0].heave(1j * waves.encounter_frequency(w, knots_to_ms(40.0)))
        np.testing.assert_allclose(f3, expected, rtol=1e-12)


def test_static_limit_of_forces_to_motions(vessel):
    # eq. 8 at omega -> 0: the displacement is the stiffness matrix's inverse times the
    # force, and the acceleration (WVA) vanishes as omega^2.
    h = fd.forces_to_motions(vessel, np.array([1e-5]))[0]
    k_inv = np.linalg.inv(vessel.hull.stiffness_matrix())
    np.testing.assert_allclose(h[[0, 2], :].real, k_inv, rtol=1e-6)
    assert np.all(np.abs(h[4]) < 1e-8)


def test_encountered_spectrum_keeps_the_energy():
    # eqs 3-7: S_e d omega_e = S d omega, so the encountered spectrum keeps Hs; the
    # synthesis band 0.2-12 rad/s keeps all but a sliver of SSN5 at 40 kn.
    c = SeaCondition(40.0, 5)
    w = np.linspace(0.2, 12.0, 200001)
    m0 = np.trapezoid(fd.sea_spectrum(w, c), w)
    assert abs(4 * math.sqrt(m0) / 3.25 - 1) < 0.01
    m0f = np.trapezoid(fd.sea_spectrum(w, dataclasses.replace(c, method="shaping_filter")), w)
    assert abs(4 * math.sqrt(m0f) / 3.25 - 1) < 1e-4   # eq. 13 scaled to Hs by construction


def test_ship_alone_equals_closed_loop_without_actuators(vessel):
    w = np.linspace(0.5, 3.0, 11)
    bare = vessel.without_actuators()
    a = fd.waves_to_wva(bare, 40.0, w)
    for dt in (None, 1e-4):
        b = fd.closed_loop_response(bare, 40.0, w, dt=dt)["wva_ms2"]
        np.testing.assert_allclose(b, a, rtol=1e-3 if dt else 1e-10)


def test_sampled_loop_tends_to_continuous_loop(vessel):
    # The kernel's sampled loop (one-sample delay, ZOH) tends to C(s) as dt -> 0.
    g = np.array([0.05, 0.05, 0.005, 0.05, 0.05, 0.005, 0.1])
    w = np.linspace(0.5, 3.0, 11)
    cont = fd.closed_loop_response(vessel, 40.0, w, g)["wva_ms2"]
    samp = fd.closed_loop_response(vessel, 40.0, w, g, dt=1e-4)["wva_ms2"]
    np.testing.assert_allclose(samp, cont, rtol=2e-3)
    np.testing.assert_allclose(fd.pid_response(0.1, 0.2, 0.01, 0.1, w, dt=1e-5),
                               fd.pid_response(0.1, 0.2, 0.01, 0.1, w), rtol=1e-3)


def test_frequency_domain_estimates_of_model_reference(vessel):
    # MODEL_REFERENCE s3: ~1.44 m/s^2 uncalibrated; b_ij x 0.85 and A C_La = 21 m^2/rad
    # give ~1.61 (ship alone) and ~1.35 (fixed T-foil).
    c = SeaCondition(40.0, 5)
    assert abs(fd.predict(vessel.without_actuators(), c)["wva_mean_abs_ms2"] - 1.44) < 0.01
    v = vessel.with_hull(damping_scale=0.85)
    v = v.with_actuator("tfoil", area=21.0 / v.actuator("tfoil").cl_alpha)   # A C_La = 21
    assert abs(fd.predict(v.without_actuators(), c)["wva_mean_abs_ms2"] - 1.61) < 0.01
    assert abs(fd.predict(v, c)["wva_mean_abs_ms2"] - 1.35) < 0.01


def test_unstable_gains_are_refused(vessel):
    g = np.array([-3.0, 0, 0, 0, 0, 0, 0])   # strong positive feedback of the T-foil
    assert not fd.closed_loop(vessel, 40.0, g, dt=0.05).is_stable()
    with pytest.raises(ValueError, match="unstable"):
        fd.predict(vessel, SeaCondition(40.0, 5), g, dt=0.05)


def _linear(vessel):
    """Saturations made inactive: huge amplitude and rate limits, foils 10 km deep (no
    emergence; cavitation only enters metrics)."""
    def lin(f):
        return dataclasses.replace(f, angle_min=-1e3, angle_max=1e3, rate_max=1e6, depth=1e4)
    return dataclasses.replace(vessel, actuators=tuple(lin(a) for a in vessel.actuators))


def _linear_case(case):
    """(vessel, gains [7]) of a linear-limit case: "ship alone" (no actuators) or
    "moderate PID" (small PID gains on both actuators)."""
    v = _linear(default_vessel())
    if case == "ship alone":
        return v.without_actuators(), np.zeros(7)
    return v, np.array([0.05, 0.05, 0.005, 0.05, 0.05, 0.005, 0.0])


def _mean_square_holds_the_prediction(v, g, conds, dt=0.05):
    """The linear loop's mean square WVA over the records ``conds`` against the sampled
    prediction (``freqdomain.predict``): within 5 % and 4 standard errors of the mean,
    which must be under 1 %, plus 1e-3 for the sea's own grid. (With the sea periodic on
    the record, ``SeaCondition.period``, a record's mean square of a linear response is
    the spectrum's on the record's frequency grid whatever the phases, so its standard
    error all but vanishes and what is left is that grid's quadrature of the
    prediction's integral and the transient's remainder: 3e-7 to 4.2e-4 here.) Returns
    (the time-domain result, the prediction)."""
    res = BatchSimulator(v, conds, dt=dt).run(g[None, :])
    ms = res.metrics["wva_rms_ms2"][0] ** 2
    mean, se = ms.mean(), ms.std(ddof=1) / math.sqrt(len(ms))
    pred = fd.predict(v, conds[0], g, dt=dt)
    rel = mean / pred["wva_mean_square_m2s4"] - 1
    assert se / mean < 0.01
    assert abs(rel) < 0.05 and abs(rel) < 4 * se / mean + 1e-3
    return res, pred


@pytest.mark.parametrize("case", ["ship alone", "moderate PID"])
@pytest.mark.statistical
def test_time_domain_matches_frequency_domain_in_the_linear_limit(case):
    # STYLE.md limit case: infinite saturation = the linear case. The sampled prediction
    # (``dt``) models the kernel's loop exactly, so the time-domain mean square differs
    # from it only by the finite record: with 16 seeds x 1200 s the seed-to-seed standard
    # error of the mean is ~0.5 %; we require 5 % (the spec) and 4 standard errors.
    # The moderate PID moves the T-foil by ~4 deg rms (MODEL_REFERENCE s7 travel 15 deg).
    v, g = _linear_case(case)
    conds = [SeaCondition(40.0, 5, seed=s, duration_s=1200.0) for s in range(16)]
    res, pred = _mean_square_holds_the_prediction(v, g, conds)
    if case == "moderate PID":
        tf_ms = (res.metrics["tf_angle_rms_rad"][0] ** 2).mean()
        assert abs(tf_ms / pred["tf_angle_rms_rad"] ** 2 - 1) < 0.05
        # and the controller does something: 30 % less mean square than fixed actuators
        assert pred["wva_mean_square_m2s4"] < 0.7 * fd.predict(v, conds[0], dt=0.05)["wva_mean_square_m2s4"]


@pytest.mark.parametrize("heading_deg", [0.0, 30.0])
@pytest.mark.parametrize("case", ["ship alone", "moderate PID"])
@pytest.mark.statistical
def test_following_seas_time_domain_matches_the_branched_prediction(case, heading_deg):
    """Following and quartering seas at 40 kn (the peak wave overtakes the ship): the
    time domain folds each overtaking wave onto |omega_e| with its phase reversed and
    adds the up to three branches met at one |omega_e| (``waves.WaveComponents``); the
    frequency domain sums the branches' response spectra, each with its own forces and
    the conjugate force gain where omega_e < 0 (``freqdomain.predict``). The linear
    loop's mean square WVA agrees within 5 % and 4 standard errors of 8 x 1200 s
    (measured within 0.3 %, standard error 0.5 %). The fold's phase matters: leaving the
    conjugate out of the prediction lowers it by 44 % at both headings."""
    v, g = _linear_case(case)
    conds = [SeaCondition(40.0, 5, seed=s, duration_s=1200.0, heading_deg=heading_deg)
             for s in range(8)]
    _, pred = _mean_square_holds_the_prediction(v, g, conds)
