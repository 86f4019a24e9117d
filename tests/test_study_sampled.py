"""The controller as a PLC runs it (optiride.study.sampled): at the simulation's rate it
is the simulator's loop; slower, its command is held between samples; a sensor delay
shifts what it reads; sensor noise is reproducible; the CLI reports the objectives'
change."""

import json
import math

import numpy as np
import pytest

from optiride.cli import main
from optiride.conditions import SeaCondition
from optiride.reference import simulate_one
from optiride.simulate import DEFAULT_DT, BatchSimulator
from optiride.study import plc, plc_reference
from optiride.study.sampled import Sampling, sample_steps, simulate_sampled
from optiride.vessel import default_vessel

STRONG = {"tf_kp_rad_per_ms2": 0.3, "tf_ki_rad_per_ms": 0.2, "tf_kd_rad_per_ms3": 0.02,
          "fl_kp_rad_per_ms2": 0.2, "fl_ki_rad_per_ms": 0.1, "fl_kd_rad_per_ms3": 0.01,
          "fl_mean_rad": math.radians(7.5)}


def _sim(controllers="wva-pid"):
    cond = SeaCondition(speed_kn=40.0, ssn=5, seed=3, duration_s=40.0, transient_s=10.0)
    return BatchSimulator(default_vessel(), [cond], dt=DEFAULT_DT, controllers=controllers)


def _row(layout):
    gains = dict(STRONG)
    for name in layout.gain_names:               # the MIMO PID's pitch-rate terms
        gains.setdefault(name, 0.5 if "_kp_" in name else 0.05)
    return [gains[n] for n in layout.gain_names]


@pytest.mark.parametrize("controllers", ["wva-pid", "wva-pitch-pid"])
def test_at_the_simulation_rate_it_is_the_reference_loop_and_the_kernel(controllers):
    """Rate 1/dt, no noise, no delay: every history equals the plain reference loop's
    bit for bit, and every metric the compiled kernel's to rounding (1e-9)."""
    sim = _sim(controllers)
    loop = sim.loops[0]
    row = _row(sim.layout)
    m_ref, div_ref, h_ref = simulate_one(loop, row)
    m, div, h = simulate_sampled(loop, row, Sampling(1.0 / DEFAULT_DT))
    assert not div and not div_ref
    for key in h_ref:
        assert np.array_equal(h[key], h_ref[key]), key
    assert m == m_ref
    kernel = sim.run(np.array([row]))
    for name, v in m.items():
        assert kernel.metrics[name][0, 0] == pytest.approx(v, rel=1e-9, abs=1e-12), name
    assert h["tf_rate_active"].any() and h["fl_amp_active"].any()   # the limits are hit


def test_the_samples_fall_every_m_steps():
    assert sample_steps(9, 0.025, 10.0).tolist() == [True, False, False, False] * 2 + [True]
    assert sample_steps(5, 0.025, 40.0).all()
    assert Sampling(10.0).sample_time(0.025) == 4 * 0.025


def test_a_slower_plc_holds_its_command_between_samples():
    """At 10 Hz (every 4th step) the command the physical actuator follows, recovered
    from its servo-lag step c = angle + (new - angle) / lag where no limit cut the step,
    is constant over each sample interval (zero-order hold) and changes between them."""
    sim = _sim()
    loop = sim.loops[0]
    row = [0.05, 0.02, 0.0, 0.03, 0.01, 0.0, math.radians(7.5)]
    _, div, h = simulate_sampled(loop, row, Sampling(10.0))
    assert not div
    lag = 1.0 - math.exp(-DEFAULT_DT / default_vessel().actuator("tfoil").servo_time)
    free = ~(h["tf_rate_active"].astype(bool) | h["tf_amp_active"].astype(bool))
    command = h["tf_angle"] + (h["tf_new_angle"] - h["tf_angle"]) / lag
    spreads, jumps = [], []
    for j in range(0, loop.n_steps - 8, 4):
        block = slice(j, j + 4)
        if free[block].all():
            spreads.append(np.ptp(command[block]))
            if free[j + 4]:
                jumps.append(abs(command[j + 4] - command[j]))
    assert len(spreads) > 100
    scale = np.max(np.abs(command))
    assert max(spreads) <= 1e-9 * scale
    assert np.median(jumps) > 1e-4 * scale


def test_a_sensor_delay_shifts_what_the_controller_reads():
    """Delay 3 dt at the simulation's rate: the actuator angles are the PLC reference's
    fed the recorded WVA three steps late (0 before the start), bit for bit."""
    sim = _sim()
    loop = sim.loops[0]
    row = _row(sim.layout)
    _, div, h = simulate_sampled(loop, row, Sampling(1.0 / DEFAULT_DT, delay_s=3 * DEFAULT_DT))
    assert not div
    params = plc.actuator_params(sim.layout, dict(zip(sim.layout.gain_names, row)),
                                 1.0 / DEFAULT_DT, sample_time_s=DEFAULT_DT)
    late = np.concatenate([np.zeros(3), h["wva"][:-3]])
    for name, prefix in (("tfoil", "tf"), ("flaps", "fl")):
        out = plc_reference.run(params[name], late)
        assert np.array_equal([o[1] for o in out], h[f"{prefix}_new_angle"]), name


@pytest.mark.slow
def test_sensor_noise_is_reproducible_and_moves_the_result():
    sim = _sim()
    loop = sim.loops[0]
    row = _row(sim.layout)
    clean = simulate_sampled(loop, row, Sampling(20.0))[0]
    zero = simulate_sampled(loop, row, Sampling(20.0, noise_std={"wva": 0.0}))[0]
    a = simulate_sampled(loop, row, Sampling(20.0, noise_std={"wva": 0.3}, noise_seed=1))[0]
    b = simulate_sampled(loop, row, Sampling(20.0, noise_std={"wva": 0.3}, noise_seed=1))[0]
    c = simulate_sampled(loop, row, Sampling(20.0, noise_std={"wva": 0.3}, noise_seed=2))[0]
    assert zero == clean and a == b
    assert a["tf_rate_rms_rad_s"] != clean["tf_rate_rms_rad_s"]
    assert a["tf_rate_rms_rad_s"] != c["tf_rate_rms_rad_s"]


def test_bad_sampling_is_refused_naming_the_choices():
    layout = _sim().layout
    with pytest.raises(ValueError, match="at most 40 Hz"):
        Sampling(50.0).check(layout, DEFAULT_DT)
    with pytest.raises(ValueError, match="outputs are wva, wva_velocity"):
        Sampling(10.0, noise_std={"heave": 0.1}).check(layout, DEFAULT_DT)
    with pytest.raises(ValueError, match="sensor delay"):
        Sampling(10.0, delay_s=-1.0)


FAST = ["--duration", "60", "--transient", "20", "--seeds", "1", "--n-jobs", "1"]


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    base = tmp_path_factory.mktemp("sampled")
    # at dt 0.025 s (40 Hz), the rate the cases below sample at and above
    assert main(["run", "--out", str(base / "run"), "--gens", "2", "--pop", "8", "--seed", "3",
                 "--quiet", "--dt", "0.025", *FAST]) == 0
    gains = base / "gains.json"
    gains.write_text(json.dumps({"gains": STRONG}))
    return base / "run", gains


def test_evaluate_at_the_simulation_rate_moves_nothing(run_dir, capsys):
    run, gains = run_dir
    assert main(["evaluate", str(run), "--gains", str(gains), "--sample-rate-hz", "40",
                 "--json"]) == 0
    check = json.loads(capsys.readouterr().out)["sampled_check"]
    assert check["sample_time_s"] == DEFAULT_DT and check["sensor_delay_s"] == 0.0
    for v in check["objectives"].values():
        assert abs(v["change"]) <= 1e-9 * max(1.0, abs(v["continuous"]))


def test_export_reports_how_far_a_10_hz_plc_moves_the_objectives(run_dir, capsys, tmp_path):
    run, _ = run_dir
    out = tmp_path / "knee.json"
    assert main(["export", str(run), "--pick", "knee", "-o", str(out), "--sample-rate-hz",
                 "10", "--sensor-noise", "wva=0.05", "--sensor-delay-s", "0.05"]) == 0
    text = capsys.readouterr().out
    assert "sampled controller: 10 Hz (Ts 0.1 s" in text and "wva 0.05 m/s^2 RMS" in text
    assert "obj_msi_pct" in text and "relative" in text
    rec = json.loads(out.read_text())
    check = rec["sampled_check"]
    assert rec["controller"]["sample_rate_hz"] == 10.0
    assert check["sensor_delay_s"] == pytest.approx(0.05)
    assert set(check["objectives"]) == set(rec["objectives"])
    for c, v in check["objectives"].items():
        assert v["continuous"] == pytest.approx(rec["objectives"][c], rel=1e-9)
        assert v["change"] == pytest.approx(v["sampled"] - v["continuous"])


@pytest.mark.parametrize("args, message", [
    (["--sample-rate-hz", "80"], "at most 40 Hz"),
    (["--sensor-noise", "heave=0.1"], "outputs are wva, wva_velocity"),
    (["--sensor-noise", "wva"], "use OUTPUT=STD"),
])
def test_bad_sampling_options_are_one_line_errors(run_dir, capsys, args, message):
    run, gains = run_dir
    assert main(["evaluate", str(run), "--gains", str(gains), *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("optiride: error:") and message in err and err.count("\n") == 1


def test_export_faster_than_the_simulation_is_discretised_but_not_resimulated(run_dir, capsys,
                                                                               tmp_path):
    run, _ = run_dir
    out = tmp_path / "fast.json"
    assert main(["export", str(run), "--pick", "knee", "-o", str(out), "--sample-rate-hz",
                 "100"]) == 0
    err = capsys.readouterr().err
    assert "samples faster than the simulation's 40 Hz, so it is not re-simulated" in err
    rec = json.loads(out.read_text())
    assert rec["controller"]["sample_rate_hz"] == 100.0 and "sampled_check" not in rec
    assert main(["export", str(run), "--pick", "knee", "--sample-rate-hz", "100",
                 "--sensor-delay-s", "0.1"]) == 2
    assert "choose at most 40 Hz" in capsys.readouterr().err
