"""The objectives' accuracy at a setting (``bench/bench_accuracy.py``'s machinery) on the
paper reference front's two ends.

The time step's bias is measured as the bench measures it: the same sea at two steps
(the wave components sit on the record's frequency grid, so a finer step sees the same
sea), paired, against dt = 0.00625 s. The truths these tests hold it to are not the
code's: the order of the step's error (the sampled controller's forward-Euler
integrator and the servo and limits stepped once a step are first order, so the bias
falls as dt), and the tolerances of the accuracy target (0.05 MSI points, 0.005 in a
time fraction, 2 % of a member's effort: ``bench_accuracy.TOLERANCES``).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from optiride.sea_settings import SETTINGS

ROOT = Path(__file__).resolve().parent.parent
DT_FINE = 0.00625
#: A short record (50 s of transient, 300 s scored) on two seas: the step's paired bias
#: is resolved to about 1 % of itself there (its spread over seas is small).
TRANSIENT_S, RECORD_S, N_SEAS = 50.0, 300.0, 2

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def bench(load_script):
    return load_script(ROOT / "bench" / "bench_accuracy.py")


@pytest.fixture(scope="module")
def front(bench):
    """(config, gains (2, n_gains)): the paper reference front's lowest-MSI and
    highest-MSI members (the latter rate-limited, with the largest step error)."""
    config, _, gains = bench.load_front(ROOT / "results" / "paper-reference", 2)
    return config, gains


_CACHE = {}


def singles(bench, front, dt, transient=TRANSIENT_S, record=RECORD_S, n=N_SEAS, seed=None):
    """(n, 2, Q): each sea's objectives and limit fractions of the two members."""
    key = (dt, transient, record, n, seed)
    if key not in _CACHE:
        config, gains = front
        rec = bench.Records(config, gains, dt, transient, record,
                            bench.SEED_BASE + 777 if seed is None else seed, n)
        _CACHE[key] = (rec.singles(), rec)
    return _CACHE[key][0]


def dt_bias(bench, front, dt):
    """(2, Q): the paired bias of step dt against dt 0.00625 s."""
    return (singles(bench, front, dt) - singles(bench, front, DT_FINE)).mean(axis=0)


def names(bench, front):
    config, _ = front
    return bench.quantity_names(bench.build_problem(config, n_seeds=1, dt_s=0.025,
                                                    transient_s=10.0, duration_s=50.0))


def bias_over_tolerance(bench, front, dt):
    """{objective: largest |bias| / tolerance over the two members} at step dt."""
    b = dt_bias(bench, front, dt)
    truth = singles(bench, front, DT_FINE).mean(axis=0)
    out = {}
    for q, name in enumerate(names(bench, front)):
        if bench.is_constraint(name):
            continue
        out[name] = float(np.max(np.abs(b[:, q]) / bench.tolerance(name, truth[:, q])))
    return out


def test_objective_is_the_mean_over_realisations(bench, front):
    """The bench's standard error of k realisations (single-record spread / sqrt(k))
    rests on the problems' objectives being means over a condition's realisations."""
    s = singles(bench, front, 0.025)
    rec = _CACHE[(0.025, TRANSIENT_S, RECORD_S, N_SEAS, None)][1]
    both = rec.score([0, 1])
    np.testing.assert_allclose(both, s[:2].mean(axis=0), rtol=1e-12, atol=1e-15)


def test_step_bias_is_first_order(bench, front):
    """The step's bias of the highest-MSI member falls as dt, not dt^2: from the
    successive differences of the biases at 0.025, 0.05 and 0.1 s the observed order
    p = log2((b(0.1) - b(0.05)) / (b(0.05) - b(0.025))) is 1 within 0.5 for MSI,
    cavitation and effort (a second-order step gives 2; the bench measured 1.0-1.2 on
    long records)."""
    b = {dt: dt_bias(bench, front, dt)[1] for dt in (0.025, 0.05, 0.1)}
    qs = names(bench, front)
    for name in ("msi_pct", "cavitation_frac", "effort_frac"):
        q = qs.index(name)
        d1, d2 = b[0.1][q] - b[0.05][q], b[0.05][q] - b[0.025][q]
        assert d1 * d2 > 0, f"{name}: the bias does not grow monotonically with dt ({d1}, {d2})"
        p = math.log2(d1 / d2)
        assert 0.5 <= p <= 1.5, f"{name}: observed order {p:.2f}, expected 1"


def test_fine_step_within_tolerance(bench, front):
    """At dt 0.0125 s every objective's step bias is within its tolerance on both ends
    of the front (bench: 0.030 MSI points, 0.0021 cavitating, 0.3 % effort at the worst)."""
    ratios = bias_over_tolerance(bench, front, 0.0125)
    assert max(ratios.values()) <= 1.0, ratios


def test_coarse_step_exceeds_tolerance(bench, front):
    """At dt 0.1 s the guard trips: the step's bias is beyond the tolerance (the bench:
    0.53 MSI points and 0.037 cavitating at the front's high-MSI end)."""
    ratios = bias_over_tolerance(bench, front, 0.1)
    assert ratios["msi_pct"] > 1.0 and ratios["cavitation_frac"] > 1.0, ratios


@pytest.mark.xfail(strict=True, reason="the default settings' dt 0.05 s biases the MSI of "
                   "the paper front's high-MSI, rate-limited end by 0.23 points and its "
                   "cavitating fraction by 0.019 (bench_accuracy), beyond 0.05 and 0.005: "
                   "the default is chosen for its total error (bias and sampling) at most "
                   "the legacy setting's, not for its step's bias alone; passes once the "
                   "step's bias is that small (then remove this mark)")
def test_default_step_within_tolerance(bench, front):
    """The default settings' step keeps every objective's bias within its tolerance
    on both ends of the reference front."""
    ratios = bias_over_tolerance(bench, front, SETTINGS["default"].dt_s)
    assert max(ratios.values()) <= 1.0, ratios


def test_short_record_exceeds_tolerance(bench, front):
    """A 60 s record (one realisation) scatters MSI over the seas by more than the
    tolerance: the standard deviation over 8 seas is above 0.05 points (a 60 s record
    holds about 15 encounter periods; the bench measured 2.7 points at 150 s)."""
    s = singles(bench, front, 0.025, transient=25.0, record=60.0, n=8,
                seed=bench.SEED_BASE + 888)
    q = names(bench, front).index("msi_pct")
    sd = s[:, :, q].std(axis=0, ddof=1)
    assert np.all(sd > 0.05), sd


def test_bench_quick_json(bench, capsys):
    """``bench_accuracy.py --quick --json`` (its ``main(argv)``, in-process) reports the
    speed-up at equal error, the candidates table over every setting, and today's
    setting in it."""
    bench.main(["--quick", "--json", "--no-check", "--fronts",
                str(ROOT / "results" / "paper-reference"), str(ROOT / "results" / "grid-reference")])
    out = json.loads(capsys.readouterr().out)
    assert set(out["problems"]) == {"paper", "grid"}
    assert len(out["candidates"]) == 2 * 5 * 3 * 3 * 3
    legacy = SETTINGS["legacy"]
    today = [r for r in out["candidates"] if (r["dt_s"], r["transient_s"], r["record_s"],
                                               r["realisations"], r["period"]) == (
        legacy.dt_s, legacy.transient_s, legacy.duration_s, legacy.n_seeds, legacy.sea_period)]
    assert today and today[0]["qualifies"]
    # the quick run resolves few margins: the chosen setting may be none
    assert out["cheapest_speedup"] >= 1.0
    assert out["speedup_at_equal_error"] is None or out["speedup_at_equal_error"] >= 1.0
    for p in out["problems"].values():
        for name in ("msi_pct", "cavitation_frac", "effort_frac"):
            assert p["today_error"][name]["error"] > 0
