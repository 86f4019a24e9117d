"""Following and quartering seas: the encounter transform where omega_e goes through zero.

Truths used (none from the code under test):

* the Bretschneider spectrum's variance and its cumulative form, by integration of
  S = 5/16 Hs^2 wp^4 w^-5 exp(-5/4 (wp/w)^4): int_0^w S = Hs^2/16 exp(-5/4 (wp/w)^4),
  so int_0^inf S = Hs^2 / 16 (MODEL_REFERENCE s5);
* omega_e = omega - a omega^2, a = U cos(beta) / g (seed 000 eqs 3-6), solved here as
  quadratics: |omega_e| = w is met at omega = (1 -+ sqrt(1 - 4 a w)) / (2a) (omega_e > 0,
  w <= 1/(4a)) and at (1 + sqrt(1 + 4 a w)) / (2a) (omega_e = -w: the wave overtakes);
  the density there is sum S(omega_j) / |1 - 2 a omega_j| (energy kept on each branch);
* a sum of sinusoids written out term by term (the component's physical wave
  A e^{i(omega_e t - k x cos beta)} with its signed encounter frequency);
* the head-seas synthesis as it was before following seas were added, written out
  below (``_head_seas_reference``): head seas must give the same wave inputs, bit for bit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from optiride import waves
from optiride.conditions import SeaCondition, prepare_condition
from optiride.constants import G, knots_to_ms
from optiride.vessel import default_vessel

HS, TP = 3.25, 2 * math.pi / 0.628          # SSN5 (MODEL_REFERENCE s5)
WP = 2 * math.pi / TP


def spec(w):
    return waves.bretschneider(w, HS, TP)


def cdf(w):
    """int_0^w S d omega [m^2] of the Bretschneider spectrum (closed form)."""
    w = np.asarray(w, dtype=float)
    return HS**2 / 16.0 * np.exp(-1.25 * (WP / w) ** 4)


def doppler(speed_kn, heading_deg):
    return knots_to_ms(speed_kn) * math.cos(math.radians(heading_deg)) / G


def energy_met_between(lo, hi, a):
    """Variance [m^2] of the waves met at lo <= |omega_e| <= hi (a > 0, hi > 1/(4a)):
    omega in [r1(lo), r2(lo)] (met from ahead, if lo < 1/(4a)) and [r3(lo), r3(hi)]
    (overtaking)."""
    r3 = lambda w: (1 + math.sqrt(1 + 4 * a * w)) / (2 * a)     # noqa: E731
    ahead = 0.0
    if lo < 1 / (4 * a):
        r1 = (1 - math.sqrt(1 - 4 * a * lo)) / (2 * a)
        r2 = (1 + math.sqrt(1 - 4 * a * lo)) / (2 * a)
        ahead = float(cdf(r2) - cdf(r1))
    return ahead + float(cdf(r3(hi)) - cdf(r3(lo)))


# ---------------------------------------------------------------------------------------
# (a) the encounter spectrum: finite everywhere, its integral the sea's variance

@pytest.mark.parametrize("heading_deg", [0.0, 30.0, 45.0, 60.0])
@pytest.mark.parametrize("speed_kn", [10.0, 20.0, 30.0, 40.0])
def test_encounter_spectrum_is_finite_and_keeps_the_variance(speed_kn, heading_deg):
    """On a grid of |omega_e| that holds the turning point 1/(4a) (where d omega_e / d omega
    = 0 and S / |d omega_e / d omega| is infinite) as a grid point, S_e is finite and its
    integral is int S d omega over the waves met within the grid: Hs^2/16 but the tail
    beyond the last overtaking wave frequency (closed form), to 1e-12 (Gauss-Legendre on
    each cell's wave-frequency intervals; measured 2e-15); the tail is < 2e-5 of the
    variance here, so the variance itself holds to 1e-4."""
    a = doppler(speed_kn, heading_deg)
    top = 1 / (4 * a)                                  # largest omega_e met from ahead
    d = top / 100.0                                    # 100 cells up to the turning point
    w = d * np.arange(0, int(300.0 / d) + 1)           # up to 300 rad/s; top on the grid
    assert np.min(np.abs(w - top)) < 1e-12 * top
    s_e = waves.encountered_spectrum(w, spec, knots_to_ms(speed_kn), math.radians(heading_deg))
    assert np.all(np.isfinite(s_e)) and np.all(s_e >= 0)
    m0 = np.sum(s_e) * d - 0.5 * d * (s_e[0] + s_e[-1])    # the end cells are half cells
    w_max = (1 + math.sqrt(1 + 4 * a * w[-1])) / (2 * a)
    assert m0 == pytest.approx(float(cdf(w_max)), rel=1e-12)
    assert m0 == pytest.approx(HS**2 / 16.0, rel=1e-4)


def test_the_ferrys_turning_point_is_inside_the_spectrum():
    """At 40 kn and 60 deg the wave frequency g / (2 U cos beta) = 0.477 rad/s, where
    omega_e turns back, carries a spectral density of 0.32 of the peak's: the folding
    matters for the ferry's own sea (not a tail effect)."""
    w_turn = G / (2 * knots_to_ms(40.0) * math.cos(math.radians(60.0)))
    assert w_turn == pytest.approx(0.4767, abs=1e-3)
    assert spec(np.array([w_turn]))[0] > 0.3 * spec(np.array([WP]))[0]


@pytest.mark.parametrize("speed_kn,heading_deg,omega_e", [(20.0, 0.0, 0.3), (40.0, 45.0, 0.15),
                                                          (30.0, 60.0, 0.8)])
def test_encounter_spectrum_folds_the_three_branches(speed_kn, heading_deg, omega_e):
    """Away from the turning point the cell average tends to the folded point density
    sum_j S(omega_j) / |1 - 2 a omega_j| over the roots of |omega - a omega^2| = omega_e
    (numpy.roots), to 1e-6 on a 1e-4 rad/s grid."""
    a = doppler(speed_kn, heading_deg)
    roots = np.concatenate([np.roots([a, -1.0, omega_e]), np.roots([a, -1.0, -omega_e])])
    roots = np.real(roots[(np.abs(np.imag(roots)) < 1e-12) & (np.real(roots) > 0)])
    assert roots.size == (3 if omega_e < 1 / (4 * a) else 1)
    expected = np.sum(spec(roots) / np.abs(1 - 2 * a * roots))
    grid = omega_e + 1e-4 * np.arange(-50, 51)
    got = waves.encountered_spectrum(grid, spec, knots_to_ms(speed_kn),
                                     math.radians(heading_deg))[50]
    assert got == pytest.approx(expected, rel=1e-6)


def test_a_single_point_in_following_seas_is_refused():
    with pytest.raises(ValueError, match="omega_e: .*grid"):
        waves.encountered_spectrum(np.array([0.5]), spec, knots_to_ms(40.0), 0.0)


# ---------------------------------------------------------------------------------------
# (b) the synthesised sea: its components, and its variance over a long record

@pytest.mark.parametrize("heading_deg", [0.0, 30.0, 60.0])
def test_synthesised_elevation_has_the_seas_variance(heading_deg):
    """40 kn, SSN5, a record of 2^18 x 0.05 s (3.6 h) with every |omega_e| kept from the
    first cell to 40 rad/s: the elevation's variance at the origin over the record is the
    variance of the waves met there (closed form; > 0.995 of Hs^2/16: the zero-frequency
    cell |omega_e| < 2.4e-4 rad/s, a wave riding with the ship, holds 0.1 % at 30 deg,
    the waves met faster than 40 rad/s 0.03 %), within 4 of its
    sampling standard deviations (the bins where two or three branches meet add with
    random phases: var of the record's m0 = 1/2 sum_bins sum_{j<k} |A_j|^2 |A_k|^2)."""
    n, dt = 2**18, 0.05
    d_omega = 2 * math.pi / (n * dt)
    band = (0.9 * d_omega, 40.0)
    a = doppler(40.0, heading_deg)
    hi = math.floor(band[1] / d_omega) * d_omega + 0.5 * d_omega
    expected = energy_met_between(0.5 * d_omega, hi, a)
    assert expected > 0.995 * HS**2 / 16
    for seed in (0, 1):
        comps = waves.random_phase_components(spec, knots_to_ms(40.0), n, dt,
                                              np.random.default_rng(seed),
                                              math.radians(heading_deg), band=band)
        eta = comps.series()
        p = np.abs(comps.amplitude) ** 2
        cross = np.bincount(comps.bin, p, minlength=n // 2 + 1) ** 2 \
            - np.bincount(comps.bin, p**2, minlength=n // 2 + 1)     # 2 sum_{j<k} p_j p_k
        sigma = math.sqrt(0.25 * np.sum(cross))
        assert abs(np.mean(eta**2) - expected) < 4 * sigma
        assert sigma < 0.03 * expected
        assert 0.5 * np.sum(p) == pytest.approx(expected, rel=1e-9)


def test_folded_series_is_the_sum_of_the_physical_waves():
    """WaveComponents.series against the components written out, each the physical wave
    Re A g e^{i(omega_e (t + t0) - k x cos beta)} at its signed encounter frequency, at
    20 kn in following seas where some bins hold three branches and some waves overtake."""
    n, dt = 512, 0.25
    comps = waves.random_phase_components(spec, knots_to_ms(20.0), n, dt,
                                          np.random.default_rng(3), math.radians(20.0))
    assert np.any(comps.omega_e < 0) and np.bincount(comps.bin).max() == 3
    gain = (1.5 - 0.7j) * comps.omega + 0.2j * comps.omega_e      # any complex gain
    t = np.arange(n) * dt
    x, t0 = 37.0, 0.013
    arg = comps.omega_e[None, :] * (t[:, None] + t0) - comps.k * x * math.cos(comps.heading)
    direct = np.real(np.exp(1j * arg) @ (comps.amplitude * gain))
    np.testing.assert_allclose(comps.series(gain, x=x, t_offset=t0), direct, rtol=0,
                               atol=1e-12 * np.abs(direct).max())


def test_the_ferrys_following_sea_is_flagged_and_kept_in_band():
    """The ferry at 40 kn in following seas (0 deg): the synthesis band 0.2-12 rad/s of
    the force fits leaves out the waves met slower than 0.2 rad/s (the spectral peak is
    met at |omega_e| = 0.20 rad/s), and the prepared condition says how much, and what the
    head-seas force fits assume there. The elevation's variance over the record is the
    energy met within the band (closed form), within 10 %: one 600 s record, the period
    of the sea's frequency grid (``SeaCondition.period`` "record")."""
    c = SeaCondition(40.0, 5, heading_deg=0.0, duration_s=600.0, transient_s=50.0)
    p = prepare_condition(default_vessel(), c, 0.05)
    a = doppler(40.0, 0.0)
    d_omega = 2 * math.pi / (p.n_record * 0.05)
    lo = math.ceil(0.2 / d_omega) * d_omega - 0.5 * d_omega
    hi = math.floor(12.0 / d_omega) * d_omega + 0.5 * d_omega
    kept = energy_met_between(lo, hi, a) / (HS**2 / 16)
    note = [s for s in p.approximations if "outside the synthesis band" in s]
    assert len(note) == 1 and f"{100 * (1 - kept):.1f} %" in note[0]
    assert any("overtakes the ship" in s and "eqs 9-10" in s for s in p.approximations)
    eta = p.eta_cog[p.n_transient:]
    assert np.var(eta) == pytest.approx(kept * HS**2 / 16, rel=0.10)


# ---------------------------------------------------------------------------------------
# (c) head seas unchanged, bit for bit

def _head_seas_reference(spectrum, speed, n_samples, dt, rng, heading, band=(0.2, 12.0)):
    """The random-phase synthesis as written before following seas: (omega_e, omega, k,
    amplitude) on the grid; and its series."""
    d_omega = 2 * np.pi / (n_samples * dt)
    omega_e = d_omega * np.arange(n_samples // 2 + 1)
    keep = (omega_e >= band[0]) & (omega_e <= band[1])
    a = -speed * np.cos(heading) / G
    omega = np.zeros_like(omega_e)
    if abs(a) < 1e-12:
        omega[keep] = omega_e[keep].copy()
    else:
        omega[keep] = (np.sqrt(1.0 + 4.0 * a * omega_e[keep]) - 1.0) / (2.0 * a)
    s_e = np.zeros_like(omega_e)
    s_e[keep] = spectrum(omega[keep]) / np.abs(1.0 - 2.0 * omega[keep] * speed
                                               * np.cos(heading) / G)
    phases = rng.uniform(0.0, 2 * np.pi, size=omega_e.shape)
    amp = np.sqrt(2.0 * s_e * d_omega) * np.exp(1j * phases)
    amp[~keep] = 0.0
    k = omega**2 / G

    def series(gain=None, x=0.0, t_offset=0.0):
        c = amp.copy() if gain is None else amp * gain
        c = c * np.exp(1j * (k * x * (-np.cos(heading)) + omega_e * t_offset))
        return np.fft.irfft(c * (n_samples / 2.0), n=n_samples)

    return omega_e, omega, k, amp, series


@pytest.mark.parametrize("heading_deg", [180.0, 150.0])
def test_head_and_bow_seas_are_bit_identical_to_the_one_to_one_synthesis(heading_deg):
    n, dt, speed = 4096, 0.05, knots_to_ms(40.0)
    beta = math.radians(heading_deg)
    ref = _head_seas_reference(spec, speed, n, dt, np.random.default_rng(7), beta)
    comps = waves.random_phase_components(spec, speed, n, dt, np.random.default_rng(7), beta)
    assert comps.bin is None
    for got, want in zip((comps.omega_e, comps.omega, comps.k, comps.amplitude), ref[:4]):
        assert np.array_equal(got, want)
    gain = np.where(comps.amplitude != 0, 3.0 - 2.0j, 0.0) * comps.omega
    assert np.array_equal(comps.series(gain, x=40.0, t_offset=dt / 2),
                          ref[4](gain, x=40.0, t_offset=dt / 2))
    assert np.array_equal(comps.series(), ref[4]())


# ---------------------------------------------------------------------------------------
# (d) beam seas, and port / starboard

@pytest.mark.parametrize("heading_deg", [90.0, 270.0])
def test_beam_seas_have_no_doppler_shift(heading_deg):
    w = np.linspace(0.05, 5.0, 400)
    beta = math.radians(heading_deg)
    assert np.array_equal(waves.encounter_frequency(w, knots_to_ms(40.0), beta), w)
    assert np.array_equal(waves.encountered_spectrum(w, spec, knots_to_ms(40.0), beta), spec(w))
    comps = waves.random_phase_components(spec, knots_to_ms(40.0), 1024, 0.1,
                                          np.random.default_rng(0), beta)
    kept = comps.amplitude != 0
    assert kept.sum() > 100 and np.array_equal(comps.omega[kept], comps.omega_e[kept])


@pytest.mark.parametrize("heading_deg", [30.0, 120.0])
def test_port_and_starboard_seas_are_the_same_heave_pitch_sea(heading_deg):
    """beta and 360 - beta share cos(beta): the same encounter frequencies, wavenumbers
    and amplitudes (the same seed), so the same elevation along the centreline."""
    u = knots_to_ms(30.0)
    c1, c2 = (waves.random_phase_components(spec, u, 2048, 0.1, np.random.default_rng(2),
                                            math.radians(h))
              for h in (heading_deg, 360.0 - heading_deg))
    np.testing.assert_allclose(c1.omega, c2.omega, rtol=1e-12)
    np.testing.assert_allclose(c1.series(x=40.0), c2.series(x=40.0), rtol=0, atol=1e-12)


# ---------------------------------------------------------------------------------------
# (e) bad headings, named

@pytest.mark.parametrize("heading", [-0.5, 360.01, math.nan, math.inf])
def test_a_heading_outside_0_360_is_refused_naming_the_field(heading):
    with pytest.raises(ValueError, match=r"^SeaCondition\.heading_deg must be") as e:
        SeaCondition(40.0, 5, heading_deg=heading)
    assert len(str(e.value).splitlines()) == 1


@pytest.mark.parametrize("heading_deg", [0.0, 45.0, 360.0, 270.0])
def test_every_heading_within_0_360_is_a_sea_condition(heading_deg):
    c = SeaCondition(40.0, 5, heading_deg=heading_deg)
    assert c.peak_encounter_frequency >= 0


@pytest.mark.parametrize("value", ["400", "nan", "-5"])
def test_the_roll_clis_headings_outside_0_360_are_refused_on_one_line(capsys, value):
    from optiride.cli import main

    assert main(["evaluate", "--problem", "roll", "--headings", value]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1
    assert err.startswith("optiride: error: --headings: give headings within 0-360 deg")
