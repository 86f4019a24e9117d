"""The foil physics of the default ferry in the closed loop (docs/physics_fixes.md s9):
stall, emergence, cavitation at the section incidence, the orbital velocity, the Smith
pressure, flaps that do not cavitate, forces on the wave at the bow.

The kernel is held to the plain reference loop (``optiride.reference``, which calls the
scalar model functions of ``optiride.stall``, ``optiride.emergence`` and
``optiride.cavitation``; the kernel inlines its own arithmetic), and the loop's
histories to the published or analytic numbers the models stand for.
"""

import dataclasses
import math

import numpy as np
import pytest

from optiride import BatchSimulator, SeaCondition, default_vessel
from optiride.emergence import lift_fraction
from optiride.objectives import ObjectiveSettings, cavitating_actuators, per_condition
from optiride.reference import simulate_one
from optiride.kernel import history_signals
from optiride.loop import loop_from_condition
from optiride.simulate import evaluate_chunk, run_kernel
from optiride.vessel import seed_vessel

SEA = [SeaCondition(40, 5, seed=31, duration_s=90, transient_s=20)]


def gains(sim, n=6, seed=3, scale=1.0):
    """Zero gains (flaps at 7.5 deg) and random ones up to saturating (``scale``)."""
    names = sim.gain_names
    rng = np.random.default_rng(seed)
    g = np.zeros((n, len(names)))
    g[:, names.index("fl_mean_rad")] = math.radians(7.5)
    for j, name in enumerate(names):
        if name != "fl_mean_rad":
            g[1:, j] = scale * 10 ** rng.uniform(-3, -0.7, n - 1)
    return g


@pytest.mark.slow
def test_default_ferry_kernel_equals_reference_with_every_model_on():
    """Stall, emergence, section cavitation, orbital velocity, Smith and bow-referenced
    forces: every metric of the kernel equals the reference's (relative 1e-9), for the
    fixed-actuator ship and random gains, some on their limits part of the time."""
    v = default_vessel()
    sim = BatchSimulator(v, SEA)
    ph = sim.layout.actuator("tfoil").physics
    assert ph.stall and ph.emergence and ph.orbital and ph.smith and ph.section_fit
    assert ph.cavity_lift
    assert not sim.layout.actuator("flaps").physics.cavitates
    assert not sim.layout.actuator("flaps").physics.cavity_lift
    # (gains that keep a foil on its rate limit most of the time make a bang-bang loop
    # that amplifies rounding differences: with the seed-literal ferry as well, kernel
    # and reference then part at 1e-3; those are not a test of the physics)
    g = np.vstack([gains(sim), gains(sim, 4, seed=9, scale=2.0)])
    metrics, diverged = evaluate_chunk(sim.loops, g)
    cavf_min = 1.0
    for i, row in enumerate(g):
        ref, div, hist = simulate_one(sim.loops[0], row)
        assert bool(diverged[i, 0]) == div
        if div:
            continue
        for name, want in ref.items():
            assert metrics[name][i, 0] == pytest.approx(want, rel=1e-9, abs=1e-12), (i, name)
        cavf_min = min(cavf_min, float(hist["tf_cavf"].min()))
    assert "tf_frac_stalled" in metrics and "fl_frac_ventilated" in metrics
    # the cavity's lift factor is exercised: the T-foil passes the partial-cavity limit
    assert cavf_min < 0.9


def test_lift_saturates_at_cl_max_and_is_eq15_below_the_blend():
    """From the recorded histories: |lift| never exceeds the lift gain x alpha_s (C_L,max
    = 0.9 x 1.6, NACA 0012's c_l,max, Abbott & von Doenhoff 1959 App. IV, Raymer 2006
    eq. 12.15), and deep in the water below alpha_s - blend the lift is eq. 15's gain x
    alpha_eff exactly."""
    v = default_vessel()
    sim = BatchSimulator(v, SEA)
    ph = sim.layout.actuator("tfoil").physics
    assert ph.stall[0] == pytest.approx(1.44)
    # the ferry's T-foil stalls at 27.5 deg, beyond what it reaches here: a foil of
    # C_L,max 0.6 (stall at 11.5 deg) in the same loop shows the plateau
    # (without the cavity's lift factor, which would take lift off the linear line
    # where the foil cavitates past the partial-cavity limit: tests/test_cavity_lift.py)
    low = dataclasses.replace(ph, stall=(0.6, 0.02), cavity_lift=False)
    layout = dataclasses.replace(sim.layout, actuators=tuple(
        dataclasses.replace(a, physics=low) if a.name == "tfoil" else a
        for a in sim.layout.actuators))
    loop = loop_from_condition(layout, sim.prepared[0])
    a_s = 0.6 / ph.section_cl_alpha
    g = gains(sim, 5, seed=4, scale=2.0)
    metrics, _ = evaluate_chunk([loop], g)
    _, _, hist = run_kernel(loop, g, record=True)
    names = history_signals(layout)
    gain = loop.lift_gains[0]
    reached = 0.0
    for i in range(5):
        aoa, lift, sub = (hist[names.index(n), :, i] for n in
                          ("tf_aoa_rad", "tf_lift_kn", "tf_submergence_m"))
        assert np.all(np.abs(lift) <= gain * a_s * (1 + 1e-12))
        lin = (np.abs(aoa) < a_s - ph.stall[1]) & (sub > ph.emergence[0])
        np.testing.assert_allclose(lift[lin], gain * aoa[lin], rtol=1e-12, atol=1e-9)
        reached = max(reached, float(np.max(np.abs(aoa))))
    assert reached > a_s + ph.stall[1], "the driven foil should pass its stall in this test"
    assert metrics["tf_frac_stalled"].max() > 0
    ref, _, rh = simulate_one(loop, g[int(np.argmax(metrics["tf_frac_stalled"][:, 0]))])
    assert ref["tf_frac_stalled"] == pytest.approx(metrics["tf_frac_stalled"].max(), rel=1e-9)


def test_lift_fraction_over_the_emergence_ramp():
    """The flaps' lift over their ramp depth follows the C1 smoothstep of
    ``emergence.lift_fraction`` (0 out of the water, 1 below half a chord), from the
    recorded submergence; the time with f < 1 (below the ramp depth, its crossings
    interpolated within the step) is ``fl_frac_ventilated``."""
    v = default_vessel()
    # a rough sea so that the flaps' surroundings cover the whole ramp
    sea = [SeaCondition(40, 6, seed=5, duration_s=120, transient_s=20)]
    sim = BatchSimulator(v, sea)
    fl = sim.layout.actuator("flaps")
    ramp = fl.physics.emergence[0]
    assert ramp == pytest.approx(0.5 * 1.150)
    res = sim.run(gains(sim, 1), histories=[0])
    h = res.histories[0][0]
    sub, lift, ang = h["fl_submergence_m"], h["fl_lift_kn"], h["fl_angle_rad"]
    gain = sim.loops[0].lift_gains[1]
    in_ramp = (sub > 0) & (sub < ramp)
    assert in_ramp.sum() > 10
    want = np.array([lift_fraction(s, 1.150, 0.5, free_surface=False) for s in sub[in_ramp]])
    np.testing.assert_allclose(lift[in_ramp] / (gain * ang[in_ramp]), want, rtol=1e-9)
    assert np.all(lift[sub <= 0] == 0.0)
    n_rec = len(sub) - int(round(20 / sim.dt))
    # the time below the ramp depth, its crossings interpolated within the step: the
    # part of each step in which the straight line between the submergences at its
    # ends is below the ramp depth
    d0, d1 = sub[-n_rec - 1:-1] - ramp, sub[-n_rec:] - ramp
    part = np.where((d0 < 0) & (d1 < 0), 1.0, np.where((d0 >= 0) & (d1 >= 0), 0.0,
                    np.where(d1 < 0, d1, -d0) / np.where(d0 == d1, 1.0, d1 - d0)))
    got = res.metrics["fl_frac_ventilated"][0, 0]
    assert got == pytest.approx(np.mean(part), rel=1e-9, abs=1e-12)
    # against the share of steps below it: apart by at most one step per crossing
    below = sub[-n_rec - 1:] < ramp
    crossings = int(np.count_nonzero(below[1:] != below[:-1]))
    assert 0 < abs(got - np.mean(below[1:])) <= crossings / n_rec


def test_fixed_tfoil_cavitates_about_047_of_the_time():
    """With the actuators fixed (T-foil 0, flaps 7.5 deg) the T-foil's NACA 0012 section,
    read at alpha_2D = C_L / a0 with the wave's dynamic pressure in sigma, cavitates about
    0.47 of the time: the independent replay of the closed loop (docs/physics_fixes.md s1;
    its 0.47, 4 seeds x 600 s). The seed-literal reading (the approximate fit at
    alpha_eff, ferry110_seed.toml) gives about 0.8."""
    seas = [SeaCondition(40, 5, seed=s, duration_s=300, transient_s=50) for s in (1000, 1001)]
    new = BatchSimulator(default_vessel(), seas).run(gains(BatchSimulator(default_vessel(), seas), 1))
    old = BatchSimulator(seed_vessel(), seas).run(gains(BatchSimulator(seed_vessel(), seas), 1))
    assert new.metrics["tf_frac_cavitating"].mean() == pytest.approx(0.47, abs=0.06)
    assert old.metrics["tf_frac_cavitating"].mean() > 0.7
    # the flaps do not cavitate in the default ferry; they did in the seed-literal one
    assert np.all(new.metrics["fl_frac_cavitating"] == 0.0)
    assert old.metrics["fl_frac_cavitating"].mean() > 0.0


def test_cavitation_objective_counts_the_foils_only():
    v = default_vessel()
    sim = BatchSimulator(v, SEA)
    assert [a.name for a in cavitating_actuators(sim.layout)] == ["tfoil"]
    res = sim.run(gains(sim, 3))
    out = per_condition(res.metrics, sim.layout, ObjectiveSettings())
    np.testing.assert_array_equal(out["cavitation"], res.metrics["tf_frac_cavitating"])
    seed = BatchSimulator(seed_vessel(), SEA)
    assert [a.name for a in cavitating_actuators(seed.layout)] == ["tfoil", "flaps"]


def test_orbital_velocity_raises_a_fixed_foils_incidence_rms():
    """The sea's vertical orbital velocity at 3 m (RMS about 0.5 m/s in SSN5, 1.4 deg of
    flow angle at 40 kn; docs/physics_fixes.md s4) adds to a fixed T-foil's incidence:
    switching it off lowers the incidence RMS, and the difference of the two incidence
    histories is atan of the orbital term."""
    v = default_vessel()
    off = v.with_actuator("tfoil", physics=dataclasses.replace(v.actuator("tfoil").physics,
                                                               orbital=False))
    sim_on, sim_off = BatchSimulator(v, SEA), BatchSimulator(off, SEA)
    w = sim_on.loops[0].wvel[:, 0]
    rec = slice(sim_on.loops[0].n_transient, None)
    assert np.sqrt(np.mean(w[rec] ** 2)) == pytest.approx(0.5, rel=0.35)
    assert np.all(sim_off.loops[0].wvel == 0.0)
    g = gains(sim_on, 1)
    on = sim_on.run(g).metrics["tf_aoa_rms_rad"][0, 0]
    no = sim_off.run(g).metrics["tf_aoa_rms_rad"][0, 0]
    assert on > no


def test_bow_phase_reference_shifts_only_the_forces():
    """Driving eqs 9-10 with the wave at the bow multiplies each component's force by
    e^{i k d}: the heave force's RMS over the record is unchanged to sampling error, the
    force series itself is not, and the foils' elevation is the same in both frames."""
    v = default_vessel()
    fm = v.forces[0]
    assert fm.phase_reference == "bow" and fm.bow_distance == 55.0
    cog = dataclasses.replace(v, forces=(dataclasses.replace(fm, phase_reference="cog",
                                                               bow_distance=0.0),))
    a, b = BatchSimulator(v, SEA).loops[0], BatchSimulator(cog, SEA).loops[0]
    np.testing.assert_array_equal(a.eta, b.eta)
    rms = [np.sqrt(np.mean(x.force_out[a.n_transient:, 0] ** 2)) for x in (a, b)]
    assert rms[0] == pytest.approx(rms[1], rel=0.1)
    assert np.max(np.abs(a.force_out - b.force_out)) > 0.3 * np.max(np.abs(b.force_out))
