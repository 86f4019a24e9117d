"""The seed 000 ferry on strip theory (optiride.hydro.ferry): its hull coefficients and
wave forces through the ferry's own pipeline (conditions, freqdomain, the kernel)."""

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest

from optiride import BatchSimulator, SeaCondition, default_vessel
from optiride import freqdomain as fd
from optiride import waves
from optiride.hydro import strip
from optiride.hydro.ferry import strip_theory_ferry
from optiride.hydro.hull import load_hull


@pytest.fixture(scope="module")
def ferry30():
    return strip_theory_ferry(default_vessel(), SeaCondition(30.0, 5, heading_deg=135.0))


def test_wva_response_at_the_frozen_frequency_is_strip_theorys(ferry30):
    # At omega_freeze the frozen coefficients are the frequency-dependent ones, so the
    # ferry pipeline's WVA per metre (forces in kN, eq. 8 plant, eq. 14 WVA = d2x3 -
    # x_wva d2x5) must equal strip theory's own RAO, -omega_e^2 (X3 - x_wva X5)
    v = ferry30.without_actuators()
    we = ferry30.omega_freeze
    h = math.radians(135.0)
    wva = fd.waves_to_wva(v, 30.0, np.array([we]), h)[0]
    om = waves.wave_frequency(we, 30.0 * 0.514444, h)
    r = strip.raos(load_hull("ferry110"), 30.0 * 0.514444, [h], [om])
    x3, x5 = r.dof("heave")[0, 0], r.dof("pitch")[0, 0]
    ref = -we**2 * (x3 - v.wva_x * x5)
    assert abs(wva - ref) < 1e-6 * abs(ref)


def test_coefficients_and_notes(ferry30):
    # Table 1's hydrostatics from the hull (seed 000: c33 12128 kN/m, c55 8.419e6 kN m)
    assert ferry30.hull.c33 == pytest.approx(12128.0, rel=1e-3)
    assert ferry30.hull.c55 == pytest.approx(8.419e6, rel=1e-3)
    # the speed terms make the couplings antisymmetric (SEAKEEPING_REFERENCE s3)
    assert ferry30.hull.a35 * ferry30.hull.a53 < 0 and ferry30.hull.b35 * ferry30.hull.b53 < 0
    p = fd.predict(ferry30.without_actuators(), SeaCondition(30.0, 5, heading_deg=135.0),
                   n_freq=400)
    notes = " ".join(p["approximations"])
    assert "strip theory" in notes and "frozen at omega_e = 1.067" in notes
    assert "the 40 kn set" not in notes and "remapped" not in notes
    rec = ferry30.describe()
    assert rec["strip_theory"]["replaces"] == ["hull", "forces"]
    assert rec["hull"]["c33"] == pytest.approx(12128.0, rel=1e-3)
    with pytest.raises(ValueError, match="speed_kn"):
        fd.predict(ferry30, SeaCondition(40.0, 5, heading_deg=135.0), n_freq=50)
    with pytest.raises(ValueError, match="speed_kn"):
        strip_theory_ferry(default_vessel(), SeaCondition(0.0, 5))


@pytest.mark.statistical
def test_kernel_matches_the_frequency_domain_on_strip_theory_forces(ferry30):
    # the ship alone at 30 kn in bow-quartering SSN5 seas: the kernel's mean square WVA
    # against the sampled-loop linear prediction (as tests/test_freqdomain.py does for
    # the printed model), 2 seeds x 1200 s (8 seeds: -0.06 % +- 0.7 %; these two -0.7 %)
    v = ferry30.without_actuators()
    conds = [SeaCondition(30.0, 5, heading_deg=135.0, seed=s, duration_s=1200.0)
             for s in range(2)]
    sim = BatchSimulator(v, conds, dt=0.05)
    assert any("strip theory" in a for a in sim.approximations)
    res = sim.run(np.zeros((1, len(sim.gain_names))))
    ms = res.metrics["wva_rms_ms2"][0] ** 2
    pred = fd.predict(v, conds[0], dt=0.05, n_freq=600)["wva_mean_square_m2s4"]
    assert abs(ms.mean() / pred - 1) < 0.03


def test_seeds_of_one_grid_share_the_force_solve_and_variants_do_not(ferry30):
    # same frequencies, other phases: the second call returns the same forces (strip
    # theory's, in kN); a variant on another hull does not reuse the first one's
    om = np.linspace(0.3, 1.5, 7)
    a = SimpleNamespace(omega=om, heading=math.radians(135.0), amplitude=np.ones(7))
    b = SimpleNamespace(omega=om, heading=math.radians(135.0), amplitude=1j * np.ones(7))
    h1 = ferry30.wave_force_gains(a, 30.0)[0]
    h2 = ferry30.wave_force_gains(b, 30.0)[0]
    np.testing.assert_array_equal(h1, h2)
    ref = strip.raos(load_hull("ferry110"), 30.0 * 0.514444, [math.radians(135.0)], om)
    np.testing.assert_allclose(h1, ref.force[0, :, 1] * 1e-3, rtol=1e-12)
    other = dataclasses.replace(ferry30, strip_hull=load_hull("series60-50m"))
    assert np.max(np.abs(other.wave_force_gains(a, 30.0)[0] - h1)) > 0.5 * np.max(np.abs(h1))


# -- the ferry problems on strip theory (strip_hull, --strip-hull) --------------------
FAST = dict(duration_s=60.0, transient_s=10.0, n_seeds=1)


@pytest.mark.slow
def test_a_problem_on_strip_theory_is_the_strip_theory_ferry():
    """make_problem("paper", strip_hull="ferry110"): the problem's vessel is strip
    theory's ferry at 40 kn SSN 5 head seas, its config records the hull and rebuilds the
    same problem, and its objectives are those of a simulator built on
    strip_theory_ferry directly (truth: that function, tested above against strip
    theory's RAO) and not the assumed hull's."""
    from optiride.hydro.ferry import StripTheoryFerry
    from optiride.problems import make_problem, problem_from_config

    p = make_problem("paper", strip_hull="ferry110", **FAST)
    assert isinstance(p.vessel, StripTheoryFerry) and p.config["strip_hull"] == "ferry110"
    assert problem_from_config(p.config).config == p.config
    assert "strip_hull" not in make_problem("paper", **FAST).config     # default: as before
    rng = np.random.default_rng(2)
    X = rng.uniform(p.xl, p.xu, size=(8, p.n_var))
    g = p.space.to_gains(X)
    F, _, _ = p.score(p.simulate(g))
    direct = strip_theory_ferry(default_vessel(), SeaCondition(40.0, 5, heading_deg=180.0))
    F_direct, _, _ = p.score(p.simulate(g, vessel=direct))
    np.testing.assert_allclose(F, F_direct, rtol=1e-12)
    assumed = make_problem("paper", **FAST)
    F_assumed, _, _ = assumed.score(assumed.simulate(g))
    assert not np.allclose(F[:, 0], F_assumed[:, 0], rtol=1e-3)


def test_strip_hull_needs_one_condition_group_and_a_hull():
    from optiride.problems import make_problem

    with pytest.raises(ValueError, match="strip_hull.*9 condition groups"):
        make_problem("grid", strip_hull="ferry110", **FAST)
    with pytest.raises(ValueError, match="strip_hull.*neither a built-in hull"):
        make_problem("paper", strip_hull="no-such-hull", **FAST)


@pytest.mark.slow
def test_run_on_strip_theory_from_the_command_line(tmp_path):
    """optiride run --strip-hull ferry110 (in process): the run records the hull, its
    approximations say strip theory, and inspect and resume rebuild the problem."""
    import json

    from optiride.cli import main

    out = tmp_path / "run"
    args = ["run", "--problem", "paper", "--pop", "8", "--gens", "2", "--duration", "40",
            "--transient", "5", "--seeds", "1", "--validation-seeds", "0",
            "--strip-hull", "ferry110", "--out", str(out)]
    assert main(args) in (0, None)
    record = json.loads((out / "run.json").read_text())
    assert record["config"]["strip_hull"] == "ferry110"
    assert any("strip theory" in a for a in record["approximations"])
    assert main(["run", "--resume", str(out), "--gens", "3"]) in (0, None)
    assert json.loads((out / "run.json").read_text())["n_gen"] == 3


def test_following_seas_forces_are_strip_theorys_overtaking_convention():
    """In following seas at 40 kn (20 deg) some waves overtake the ship: strip theory
    writes their force at |omega_e| on the conjugate wave, F amp cos-form
    Re F amp e^{i(|omega_e| t + s phase)} (s = sign(omega_e); the convention of
    hydro.timedomain.random_phase_force, whose sea_at is checked against the physical
    waves in test_hydro_loop). The ferry's heave force and pitch moment through
    WaveComponents (gain at the signed omega_e, folded by the components) must be that
    sum written out, component by component, from strip.raos's own forces."""
    c = SeaCondition(40.0, 5, heading_deg=20.0)
    ferry = strip_theory_ferry(default_vessel(), c, omega_freeze=1.0)
    n, dt = 256, 0.25
    comps = waves.random_phase_components(
        lambda w: waves.bretschneider(w, 3.25, c.modal_period), c.speed, n, dt,
        np.random.default_rng(1), c.heading)
    assert comps.bin is not None and np.sum(comps.omega_e < 0) > 20
    heave, pitch, _ = ferry.wave_force_gains(comps, 40.0)
    r = strip.raos(load_hull("ferry110"), c.speed, [c.heading], comps.omega)
    assert np.array_equal(np.sign(r.omega_e[0]), np.sign(comps.omega_e))
    t = np.arange(n) * dt
    s = np.sign(comps.omega_e)
    amp, phase = np.abs(comps.amplitude), np.angle(comps.amplitude)
    rot = np.exp(1j * (np.abs(comps.omega_e)[None, :] * t[:, None] + (s * phase)[None, :]))
    for gain, dof in ((heave, "heave"), (pitch, "pitch")):
        f = r.force[0, :, strip.DOFS.index(dof)] * 1e-3            # kN, kN m
        direct = np.real(rot @ (f * amp))
        np.testing.assert_allclose(comps.series(gain), direct, rtol=0,
                                   atol=1e-9 * np.abs(direct).max())
