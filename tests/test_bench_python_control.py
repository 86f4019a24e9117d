"""The benchmark's python-control build of the closed loop (bench/python_control_loop.py)
equals the plain reference loop (optiride.reference.simulate_one), and the benchmark
script runs. No timing is asserted: the numbers depend on the machine and its load.

Where the expected numbers come from: the reference implementation itself, on one
non-trivial gain set that drives both actuators into their rate and amplitude limits,
on a 20 s record (40 kn, SSN 5, seed 3: 5 s transient + 15 s scored, dt = 0.05 s).

Tolerance, relative 1e-9: the two loops do the same arithmetic in the same order
(left-to-right affine sums, the shared Cephes arctan), so they agree to rounding (in
practice exactly); a semantic difference (a step of delay, a sign, a saturation
applied in another order, the held wave force taken at t_k instead of t_k + dt/2)
moves the WVA by 1e-4 relative or more within a few steps.
"""

import json
import math
from pathlib import Path

import control
import numpy as np
import pytest

from optiride.conditions import SeaCondition, prepare_condition
from optiride.simulate import GAIN_COLUMNS
from optiride.heave_pitch import vessel_layout
from optiride.loop import loop_from_condition
from optiride.reference import simulate_one
from optiride.simulate import DEFAULT_DT

BENCH = Path(__file__).resolve().parent.parent / "bench"
RTOL = 1e-9

#: T-foil (Kp, Ki, Kd), flaps (Kp, Ki, Kd) [rad per m/s^2, m/s, m/s^3], flap mean 7.5 deg.
GAINS = np.array([0.3, 0.5, 0.03, 0.3, 0.5, 0.03, math.radians(7.5)])
SEA = SeaCondition(40.0, 5, seed=3, duration_s=15.0, transient_s=5.0)


@pytest.fixture(scope="module")
def pcl(load_script):
    return load_script(BENCH / "python_control_loop.py", "bench_python_control_loop")


@pytest.fixture(scope="module")
def prepared():
    """The seed-literal ferry: the python-control build has eq. 15's actuators only."""
    from optiride.vessel import seed_vessel

    ferry = seed_vessel()
    return loop_from_condition(vessel_layout(ferry), prepare_condition(ferry, SEA, DEFAULT_DT))


@pytest.fixture(scope="module")
def runs(pcl, prepared):
    metrics, diverged, hist = simulate_one(prepared, GAINS)
    return metrics, diverged, hist, pcl.simulate(prepared, GAINS), prepared.layout


def test_gain_set_is_non_trivial(runs):
    """The comparison means something only if the loop is closed and saturating."""
    metrics, diverged, _, _, _ = runs
    assert not diverged
    for name in ("tf_frac_rate_limit", "fl_frac_rate_limit", "fl_frac_amp_limit"):
        assert metrics[name] > 0.01, f"{name} = {metrics[name]}: limits not exercised"


def test_mean_abs_wva_equals_reference(pcl, prepared, runs):
    metrics, _, _, resp, _ = runs
    ref = metrics["wva_mean_abs_ms2"]
    got = pcl.mean_abs(prepared, resp, "wva")
    assert abs(got - ref) <= RTOL * abs(ref), (got, ref)


def test_time_series_equal_reference(pcl, runs):
    """Every output and both actuator angles, step by step, relative to each signal's
    peak."""
    _, _, hist, resp, layout = runs
    names = pcl.output_names(layout)
    assert resp.outputs.shape == (len(names), len(hist["wva"]))
    for key in ("wva", "wva_velocity", "tf_angle", "fl_angle"):
        ref, got = hist[key], resp.outputs[names.index(key)]
        gap = np.max(np.abs(got - ref))
        assert gap <= RTOL * np.max(np.abs(ref)), f"{key}: max gap {gap:g}"


def test_a_delay_would_be_seen(pcl, prepared, runs):
    """The tolerance can fail: the python-control loop fed the wave force one step late
    differs from the reference far beyond RTOL."""
    _, _, hist, _, _ = runs
    sys_ = pcl.closed_loop_system(prepared)
    t, u = pcl.input_signals(prepared)
    u_late = np.concatenate([u[:, :1], u[:, :-1]], axis=1)
    params = dict(zip(GAIN_COLUMNS, map(float, GAINS)))
    late = control.input_output_response(sys_, t, u_late, pcl.initial_state(prepared, GAINS),
                                         params=params)
    gap = np.max(np.abs(late.outputs[pcl.output_names(prepared.layout).index("wva")] - hist["wva"]))
    assert gap > 1e-4 * np.max(np.abs(hist["wva"]))


REQUIRED = ("batch", "reference", "python_control", "batch_over_reference",
            "batch_over_python_control", "batch_1thread", "batch_1thread_cpu")


def test_bench_script_quick_json(capsys, load_script):
    """``bench_simulator.py --quick --json``, through its ``main(argv)`` in-process."""
    load_script(BENCH / "bench_simulator.py", "bench_bench_simulator").main(["--quick", "--json"])
    out = json.loads(capsys.readouterr().out)
    for key in REQUIRED:
        assert isinstance(out[key], float) and math.isfinite(out[key]) and out[key] > 0, key
    assert out["python_control_equals_reference"]["equal"] is True
    assert out["sizes"]["quick"] is True
    for key in ("cpu_model", "cores", "numpy", "numba", "python", "date_utc"):
        assert key in out["machine"]
    assert set(out["targets"]) >= {"batch_met", "batch_over_reference_met"}
