"""The closed loop as data: a new actuator, DOF set or controller structure is a change of
description, and the generated kernel equals the plain reference loop on it.

Truths used: the ferry's metrics stored from the kernel before the loop became a layout
(tests/data/ferry_kernel_fixture.npz, written by tests/make_kernel_fixture.py at commit
382ee25), and the reference loop (optiride.reference), which reads the same layout but
steps it in plain Python with its own filter form and numpy reductions. Tolerance 1e-9
relative to each metric (or absolute for metrics that are ~0): the two implementations
do the same operations in nearly the same order; a wrong coefficient, sign or wiring
shows at 1e-3 or more.
"""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import numpy as np
import pytest

from optiride import BatchSimulator, SeaCondition, default_vessel
from optiride.layout import (Actuator, Controller, ControllerInput, Layout, Output, Plant)
from optiride.loop import prepare_loop
from optiride.metrics import actuator_metrics, signal_metrics
from optiride.reference import simulate_one
from optiride.simulate import evaluate_chunk, numba_threads
from optiride.vessel import Foil, seed_vessel

sys.path.insert(0, str(Path(__file__).parent))
from make_kernel_fixture import CONDITIONS, fixture_gains  # noqa: E402

FIXTURE = Path(__file__).parent / "data" / "ferry_kernel_fixture.npz"
RTOL = 1e-9
SEA = [SeaCondition(40, 5, seed=21, duration_s=60, transient_s=20)]


def assert_equal_to_reference(loop, gains):
    """Kernel metrics (every metric of the registry) = reference, candidate by candidate."""
    metrics, diverged = evaluate_chunk([loop], gains)
    for i, row in enumerate(gains):
        ref, div, _ = simulate_one(loop, row)
        assert bool(diverged[i, 0]) == div, i
        assert not div, "the cases here are chosen stable"
        for name, want in ref.items():
            got = metrics[name][i, 0]
            assert got == pytest.approx(want, rel=RTOL, abs=1e-12), (i, name)


#: Relative change of the wave forcing that marks a (candidate, sea) pair as sensitive to
#: rounding (``_rounding_sensitive``), and the move of any metric (scaled by its largest
#: magnitude over the candidates) that counts as sensitive.
PERTURBATION = 1e-12
SENSITIVE = 1e-9
#: The fixture's seas were prepared on another CPU (AVX-512); BLAS/LAPACK kernels and
#: numpy's vectorised sin, cos and power are chosen by CPU, so the prepared inputs agree
#: across CPUs only to rounding. For the random-phase seas (conditions 0, 1) that stays
#: below 1e-9 of every metric; eq. 13's shaping-filter sea (condition 2) is white noise
#: through scipy's dlsim (BLAS matrix products, step by step over 240 s), where the
#: bare hull's MSI came out 2.5e-8 apart between an Intel AVX-512 and an AMD AVX2
#: machine: its pairs are held to 1e-5 of each metric's scale (a wrong coefficient,
#: sign or wiring moves a metric by 1e-3 or more).
SCALED_TOL = (1e-9, 1e-9, 1e-5)
#: The time fractions, stored as counts of steps and now measured at their threshold
#: crossings (``optiride.metrics.crossing_portion``): held to the bound of that change.
CROSSING_FRACTIONS = ("frac_amp_limit", "frac_rate_limit", "frac_emerged", "frac_cavitating")


def _rounding_sensitive(loops, gains, metrics):
    """[n, n_conditions] bool: the pairs whose metrics move by more than ``SENSITIVE``
    of their scale when the wave forcing changes by ``PERTURBATION`` (relative). A
    rate-limited, saturated loop in chatter amplifies rounding without bound: for such a
    pair the inputs' rounding on the machine decides the value, not the kernel."""
    moved = [dataclasses.replace(lp, force_out=lp.force_out * (1 + PERTURBATION),
                                 force_mid=lp.force_mid * (1 + PERTURBATION)) for lp in loops]
    other, _ = evaluate_chunk(moved, gains)
    out = np.zeros(next(iter(metrics.values())).shape, bool)
    for k, v in metrics.items():
        out |= np.abs(other[k] - v) > SENSITIVE * np.abs(v).max(axis=0)
    return out


def test_ferry_metrics_equal_the_stored_fixture():
    """Every metric of the generated kernel equals the previous kernel's, on 3 seas x 200
    gain rows (zero, typical and saturating gains) for the ferry and the bare hull (the
    seed-literal ferry the fixture was made with: no physics beyond eq. 15): to 1e-9 of
    each metric's scale on the random-phase seas, 1e-5 on the shaping-filter sea
    (``SCALED_TOL``), except the pairs whose values rounding decides
    (``_rounding_sensitive``: at most a quarter, never the zero gains, none for the
    bare hull, whose loop is linear)."""
    d = np.load(FIXTURE)
    g = d["gains"]
    # the stored gains are the script's: regenerated, they agree to an ulp, not to the
    # bit, since numpy's vectorised power rounds differently with AVX-512 and with AVX2
    np.testing.assert_allclose(fixture_gains(), g, rtol=4 * np.finfo(float).eps, atol=0)
    for name, vessel in (("ferry", seed_vessel()), ("alone", seed_vessel().without_actuators())):
        sim = BatchSimulator(vessel, CONDITIONS)
        res = sim.run(g, n_jobs=-1)
        np.testing.assert_array_equal(res.diverged, d[f"{name}/diverged"])
        stored = {k.split("/", 1)[1] for k in d.files if k.startswith(f"{name}/")}
        stored = {k for k in stored if "/" not in k} - {"diverged"}    # not the histories
        # the registry has grown since (time stalled and ventilating, which the seed's
        # model gives as 0 and as the time out of the water; the largest lift, the added
        # resistance and the sizes); every stored metric is held
        assert set(res.metrics) - stored == {f"{p}_{m}" for p in ("tf", "fl")
                                             for m in ("frac_stalled", "frac_ventilated",
                                                       "lift_maxabs_kn", "drag_mean_kn",
                                                       "drag_power_mean_kw", "area_m2",
                                                       "rate_max_rad_s")}
        held = {k: res.metrics[k] for k in sorted(stored)}
        with numba_threads(-1):
            sensitive = _rounding_sensitive(sim.loops, g, held)
        assert sensitive.mean() <= 0.25 and not sensitive[0].any(), sensitive.sum(axis=0)
        if name == "alone":
            assert not sensitive.any()
        n_record = sim.loops[0].n_record
        for k, got in held.items():
            want = d[f"{name}/{k}"]
            scale = np.abs(want).max(axis=0)
            if k.split("_", 1)[1] in CROSSING_FRACTIONS:
                # stored as a count of steps, now measured at the crossings: a step's
                # part differs from its count only where the margin changes sign, at most
                # twice per run of positive (or of other) steps
                tol = 2.0 * np.minimum(want, 1.0 - want) + 2.0 / n_record + 1e-12
            else:
                tol = np.array(SCALED_TOL) * scale + 1e-15
            bad = (np.abs(got - want) > tol) & ~sensitive
            assert not bad.any(), (k, np.argwhere(bad)[:5].tolist(),
                                   got[bad][:5].tolist(), want[bad][:5].tolist())
        for p in ("tf", "fl"):
            np.testing.assert_array_equal(res.metrics[f"{p}_frac_stalled"], 0.0)
            np.testing.assert_array_equal(res.metrics[f"{p}_frac_ventilated"],
                                          res.metrics[f"{p}_frac_emerged"])


@pytest.mark.slow
def test_a_third_actuator_is_a_vessel_change():
    """(a) The ferry with a second T-foil 20 m ahead of the c.o.g. (an extra actuator in
    the vessel): three PIDs, ten gains, per-actuator metrics for it, kernel = reference."""
    ferry = default_vessel()
    second = dataclasses.replace(ferry.actuator("tfoil"), name="tfoil2", prefix="t2", area=3.0, x=20.0,
                                 depth=2.5)
    vessel = dataclasses.replace(ferry, actuators=ferry.actuators + (second,))
    sim = BatchSimulator(vessel, SEA)
    assert sim.gain_names[7:] == ("t2_kp_rad_per_ms2", "t2_ki_rad_per_ms", "t2_kd_rad_per_ms3")
    assert "t2_frac_cavitating" in sim.layout.metric_names
    rng = np.random.default_rng(5)
    g = np.zeros((4, 10))
    g[1:, :] = 10 ** rng.uniform(-3, -0.5, (3, 10))
    g[:, 6] = np.radians(5.0)
    assert_equal_to_reference(sim.loops[0], g)
    # the foil does something: its lift moves the WVA against the two-actuator ship
    two = BatchSimulator(ferry, SEA).run(g[:, :7]).metrics["wva_rms_ms2"]
    three = sim.run(g).metrics["wva_rms_ms2"]
    assert np.all(np.abs(three[1:] - two[1:]) > 1e-3 * two[1:])
    # the bare hull keeps the slot, inactive: the same gains, its metrics zero
    alone = BatchSimulator(vessel.without_actuators(), SEA).run(g)
    assert np.all(alone.metrics["t2_lift_rms_kn"] == 0.0)


def _sway_roll_layout():
    """(b) A sway-roll plant (seed 001's 50 m hull, roughly: 512 t, GM 0.9 m, roll
    radius 0.3 B, SEAKEEPING_REFERENCE s1) with one roll fin 2.5 m below the roll axis,
    its angle a PID of the roll angle. Numbers are plausible, not a validated model:
    the test is about the description and the two implementations agreeing."""
    g = 9.81
    m22, a22, i44, a44 = 512.0, 256.0, 512.0 * (0.3 * 6.7) ** 2, 400.0
    a24 = 150.0
    c44 = 512.0 * g * 0.9                   # Delta g GM [kN m/rad]
    b44 = 2 * 0.06 * np.sqrt(c44 * (i44 + a44))
    plant = Plant(("sway", "roll"), ("m", "rad"),
                  mass=((m22 + a22, a24), (a24, i44 + a44)),
                  damping=((200.0, 30.0), (30.0, b44)),
                  stiffness=((0.0, 0.0), (0.0, c44)))
    # y starboard, z down, roll starboard-down +: a lateral lift L at z below the roll
    # axis gives F2 = L and the roll moment -z L; so a positive fin angle (positive lift)
    # opposes a positive roll, sign +1
    z = 2.5                                 # fin depth below the roll axis [m]
    fin = Actuator("fin", "fn", "fin", area=1.2, cl_alpha=3.0, force=(1.0, -z), depth=2.5,
                   immersion=(0.0, 0.0, 0.0, 0.0), eta_x=0.0, incidence=(0.0, 0.0, 0.0, 0.0),
                   flow_velocity=(0.0, 1.0, 0.0, -z), angle_min=-np.radians(25),
                   angle_max=np.radians(25), rate_max=np.radians(20), servo_time=0.1,
                   sign=1.0, cpmin=(0.41, 0.16, 0.035))
    roll = Output("roll", "rad", (0.0, 0.0, 1.0, 0.0), (0.0, 0.0),
                  ("rad_per_rad", "rad_per_rad_s", "rad_s_per_rad"), history="roll_rad",
                  diverge_above=10.0)
    metrics = signal_metrics("roll", "rad", "rad") + actuator_metrics(fin)
    return Layout(plant, (fin,), (roll,), (Controller("fin", (ControllerInput("roll"),)),),
                  metrics, name="sway-roll with a fin")


def test_a_sway_roll_plant_with_a_roll_fin():
    """(b) A different DOF set and actuator kind from data alone; kernel = reference, and
    the fin's feedback reduces the roll of the free hull."""
    layout = _sway_roll_layout()
    assert layout.gain_names == ("fn_kp_rad_per_rad", "fn_ki_rad_per_rad_s", "fn_kd_rad_s_per_rad")
    dt, n = 0.025, 3200
    t = np.arange(n) * dt
    rng = np.random.default_rng(3)
    w = rng.uniform(0.4, 1.2, 12)
    ph = rng.uniform(0, 2 * np.pi, (2, 12))
    amp = np.array([[30.0], [400.0]])                       # kN, kN m

    def series(tt):
        return np.stack([(amp[i] * np.cos(np.outer(tt, w) + ph[i])).sum(axis=1) / 12
                         for i in range(2)], axis=1)
    loop = prepare_loop(layout, dt=dt, speed=5.45, n_transient=800, force_out=series(t),
                        force_mid=series(t + dt / 2), eta=np.zeros((n, 1)))
    g = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [4.0, 0.5, 0.3], [20.0, 2.0, 1.0]])
    assert_equal_to_reference(loop, g)
    roll = evaluate_chunk([loop], g)[0]["roll_rms_rad"][:, 0]
    assert roll[2] < 0.9 * roll[0], roll


@pytest.mark.slow
def test_a_mimo_pid_on_the_ferry():
    """(c) Both foils fed back from the WVA and the pitch rate (a MIMO PID): the structure
    is a controller description; kernel = reference; the pitch-rate gains act."""
    ferry = default_vessel()
    sim = BatchSimulator(ferry, SEA, controllers="wva-pitch-pid")
    assert sim.gain_names == (
        "tf_kp_rad_per_ms2", "tf_ki_rad_per_ms", "tf_kd_rad_per_ms3",
        "tf_kp_pitch_rate_s", "tf_ki_pitch_rate_rad_per_rad", "tf_kd_pitch_rate_s2",
        "fl_kp_rad_per_ms2", "fl_ki_rad_per_ms", "fl_kd_rad_per_ms3",
        "fl_kp_pitch_rate_s", "fl_ki_pitch_rate_rad_per_rad", "fl_kd_pitch_rate_s2", "fl_mean_rad")
    g = np.zeros((4, 13))
    g[:, 12] = np.radians(6.0)
    g[1, [0, 6]] = 0.05
    g[2, [3, 9]] = 0.5                       # pitch rate only
    g[3] = [0.05, 0.01, 0.005, 0.4, 0.1, 0.02, 0.04, 0.01, 0.004, 0.3, 0.1, 0.02, 0.1]
    assert_equal_to_reference(sim.loops[0], g)
    m = sim.run(g).metrics["wva_rms_ms2"][:, 0]
    assert abs(m[2] - m[0]) > 1e-3 * m[0]
    # with the pitch-rate gains zero the MIMO loop is the SISO loop, bit for bit
    siso = BatchSimulator(ferry, SEA).run(g[:2][:, [0, 1, 2, 6, 7, 8, 12]]).metrics
    mimo = sim.run(g[:2]).metrics
    for k, v in siso.items():
        np.testing.assert_array_equal(mimo[k], v, err_msg=k)


def test_layout_errors_name_the_field():
    layout = _sway_roll_layout()
    with pytest.raises(ValueError, match="unknown output 'yaw'"):
        dataclasses.replace(layout, controllers=(Controller("fin", (ControllerInput("yaw"),)),))
    with pytest.raises(ValueError, match="actuator fin.force must have 2 entries"):
        dataclasses.replace(layout, actuators=(dataclasses.replace(layout.actuators[0], force=(1.0,)),))
    with pytest.raises(ValueError, match="one controller per actuator"):
        dataclasses.replace(layout, controllers=())
    with pytest.raises(ValueError, match="x.kind must be one of foil, flap, fin"):
        Foil("x", 1, 1, 0, 1, -0.1, 0.1, 0.2, False, 1.0, kind="wing")


@pytest.mark.subprocess
def test_imports_have_no_side_effects():
    """Importing the package or its model modules loads neither numba nor matplotlib:
    numba's CPU setting is made at the first kernel compile, matplotlib's backend at the
    first plot (a fresh interpreter, so that nothing imported by other tests counts)."""
    import subprocess

    code = ("import sys, optiride, optiride.constants, optiride.simulate, optiride.layout, "
            "optiride.problems, optiride.freqdomain, optiride.plots; "
            "print(sorted(m for m in ('numba', 'matplotlib') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_the_committed_reference_run_still_rebuilds():
    """results/paper-reference/run.json describes its problem and the vessel's
    fingerprint; the layout rewrite must leave both readable (inspect, export and
    report rebuild the problem from it)."""
    import json

    from optiride.problems import problem_from_config

    record = json.loads((Path(__file__).parents[1] / "results" / "paper-reference" / "run.json").read_text())
    problem = problem_from_config(record["config"])
    assert problem.config == record["config"]
    assert problem.n_var == 7 and problem.n_obj == 3
