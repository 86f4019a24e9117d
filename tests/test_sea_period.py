"""What the synthesised sea is periodic on (``SeaCondition.period``).

The truths: a sum of sinusoids on the frequency grid of a record of T seconds, each
an integer number of periods in T, has over that record the mean square
sum |a_n|^2 / 2 exactly (the components are orthogonal over whole periods); over a
part of the grid's period it does not. The periodic continuation of the record is
the record again.
"""

from __future__ import annotations

import numpy as np
import pytest

from optiride import SeaCondition, default_vessel
from optiride.conditions import prepare_condition
from optiride.waves import random_phase_components, bretschneider, sea_state

DT = 0.05


def _prepared(period, seed=3, heading=180.0, record=300.0, transient=50.0):
    c = SeaCondition(40.0, 5, seed=seed, duration_s=record, transient_s=transient,
                     heading_deg=heading, period=period)
    return c, prepare_condition(default_vessel(), c, DT)


def _mean_square_of_whole_periods(comps):
    """sum |a|^2 / 2 over the frequency bins of a sea's components, from their complex
    amplitudes alone (no series): a component that overtakes the ship (omega_e < 0)
    enters its bin as its conjugate, and the components sharing a bin add."""
    a = np.where(comps.omega_e < 0, np.conj(comps.amplitude), comps.amplitude)
    if comps.bin is not None:
        a = np.bincount(comps.bin, a.real) + 1j * np.bincount(comps.bin, a.imag)
    return 0.5 * float(np.sum(np.abs(a) ** 2))


def _components(c, n_samples):
    return random_phase_components(
        lambda w: bretschneider(w, sea_state(5).hs, sea_state(5).tp), c.speed,
        n_samples, DT, np.random.default_rng(c.seed), c.heading)


@pytest.mark.parametrize("heading", [180.0, 150.0, 30.0])
def test_the_records_mean_square_is_the_components_own(heading):
    """Periodic on the record: the elevation's mean square over the scored record is
    sum |a|^2 / 2 of its components' amplitudes to 1e-12 (head, bow-quartering and
    stern-quartering seas, where up to three wave frequencies share a bin and add in
    it). Periodic on the whole simulated time, the record is a part-period and misses
    its components' value by more than 0.1 %."""
    c, p = _prepared("record", heading=heading)
    eta = p.eta_cog[p.n_transient:]
    expected = _mean_square_of_whole_periods(_components(c, p.n_record))
    assert np.mean(eta ** 2) == pytest.approx(expected, rel=1e-12)
    _, q = _prepared("simulation", heading=heading)
    part = q.eta_cog[q.n_transient:]
    own = _mean_square_of_whole_periods(_components(c, q.n_steps))
    assert abs(np.mean(part ** 2) / own - 1.0) > 1e-3


def test_the_transient_is_the_end_of_the_records_sea():
    """Periodic on the record, the sea of the transient (after its fade-in) is the last
    part of the record's: the wave forces and the elevation at t - T equal those at t."""
    _, p = _prepared("record", transient=50.0)
    nt, nr = p.n_transient, p.n_record
    fade = int(round(20.0 / DT))            # RAMP_S, at most half the transient
    k = np.arange(fade, nt)
    np.testing.assert_allclose(p.eta_cog[k], p.eta_cog[k + nr], rtol=0, atol=1e-12)
    np.testing.assert_allclose(p.force_out[k], p.force_out[k + nr], rtol=0, atol=1e-9)
    np.testing.assert_allclose(p.force_mid[k], p.force_mid[k + nr], rtol=0, atol=1e-9)


def test_a_transient_longer_than_the_record_repeats_it():
    """A transient of 150 s before a 60 s record holds two and a half periods of the
    record's sea (the fade-in over its first 20 s)."""
    _, p = _prepared("record", record=60.0, transient=150.0)
    nr = p.n_record
    tail = p.eta_cog[-nr:]
    np.testing.assert_allclose(p.eta_cog[-2 * nr:-nr], tail, rtol=0, atol=1e-12)
    np.testing.assert_allclose(p.eta_cog[-3 * nr:-2 * nr], tail, rtol=0, atol=1e-12)


def test_the_legacy_period_is_the_whole_simulated_time():
    """Periodic on the simulation, the grid's spacing is 2 pi / (transient + record):
    the first sample after the record's end would be the simulation's first."""
    c, p = _prepared("simulation")
    comps = _components(c, p.n_steps)
    ramp_end = int(round(min(20.0, 0.5 * c.transient_s) / DT))
    np.testing.assert_allclose(p.eta_cog[ramp_end:], comps.series(None)[ramp_end:],
                               rtol=0, atol=1e-12)


def test_a_bad_period_names_the_field():
    with pytest.raises(ValueError, match=r"SeaCondition.period must be one of"):
        SeaCondition(40.0, 5, period="day")


def test_the_default_settings_are_the_measured_choice():
    """``SETTINGS["default"]`` is the setting the accuracy measurement chose
    (``bench/results/2026-12-22_accuracy_period.json``, ``best_setting``): at the legacy
    setting's error or less on every objective of the paper and grid fronts, by a margin
    the measurement resolves, and at least 3 times cheaper."""
    import json
    from pathlib import Path

    from optiride.sea_settings import SETTINGS

    out = json.loads((Path(__file__).resolve().parent.parent / "bench" / "results"
                      / "2026-12-22_accuracy_period.json").read_text())
    best, d, legacy = out["best_setting"], SETTINGS["default"], SETTINGS["legacy"]
    assert (d.dt_s, d.transient_s, d.duration_s, d.n_seeds, d.sea_period) == (
        best["dt_s"], best["transient_s"], best["record_s"], best["realisations"], best["period"])
    assert (legacy.dt_s, legacy.transient_s, legacy.duration_s, legacy.n_seeds,
            legacy.sea_period) == tuple(out["today"][k] for k in (
                "dt_s", "transient_s", "record_s", "realisations", "period"))
    assert out["speedup_at_equal_error"] >= 3.0
    steps = (legacy.n_seeds * (legacy.transient_s + legacy.duration_s) / legacy.dt_s) / (
        d.n_seeds * (d.transient_s + d.duration_s) / d.dt_s)
    assert steps == pytest.approx(out["speedup_at_equal_error"], rel=1e-3)
