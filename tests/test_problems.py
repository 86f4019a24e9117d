"""problems/: shapes, bounds, the gain mapping, one simulator call per generation,
common random numbers, config round trip."""

import math
import pickle

import numpy as np
import pytest

from optiride.problems import GridProblem, PaperProblem, make_problem, problem_from_config
from optiride.problems.base import DEFAULT_BOUNDS, GAIN_NAMES, GainSpace, check_bounds

FAST = dict(duration_s=60.0, transient_s=20.0)


def objectives_of(problem, X):
    return problem.evaluate(X, return_values_of=["F"])


@pytest.fixture(scope="module")
def paper():
    return PaperProblem(**FAST)


def test_paper_shapes_and_bounds(paper):
    assert (paper.n_var, paper.n_obj, paper.n_ieq_constr) == (7, 3, 3)
    assert not paper.elementwise
    xl, xu = paper.xl, paper.xu
    lo, hi = DEFAULT_BOUNDS["tf_kp_rad_per_ms2"]
    assert xl[0] == pytest.approx(math.log10(lo) - 1) and xu[0] == pytest.approx(math.log10(hi))
    assert (xl[6], xu[6]) == (0.0, pytest.approx(math.radians(15)))
    X = np.random.default_rng(0).uniform(xl, xu, (5, 7))
    out = paper.evaluate(X, return_as_dictionary=True)
    assert out["F"].shape == (5, 3) and out["G"].shape == (5, 3)
    assert out["M"].shape == (5, len(paper.metric_names))
    assert np.all(np.isfinite(out["F"])) and np.all(np.isfinite(out["G"]))
    assert [c.speed_kn for c in paper.conditions] == [40.0]
    assert [c.ssn for c in paper.conditions] == [5]
    assert paper.conditions[0].heading_deg == 180.0


def test_gain_space_off_decade_maps_to_exact_zero():
    space = GainSpace.from_dict(DEFAULT_BOUNDS)
    xl, xu = space.limits()
    X = np.vstack([xl, xu, (xl + xu) / 2])
    g = space.to_gains(X)
    assert np.all(g[0, :6] == 0.0)                       # bottom of the off decade
    assert g[1, 0] == pytest.approx(DEFAULT_BOUNDS["tf_kp_rad_per_ms2"][1])
    assert np.all(g >= 0)
    nonzero = g[1:2]
    assert np.allclose(space.to_gains(space.to_x(nonzero)), nonzero, rtol=1e-12)


def test_fixed_and_switched_off_gains():
    """A gain with lo = hi (fixed at 0.05, or off with 0, 0) is no design variable: x
    has the five free gains, and every x maps it to exactly that value."""
    b = check_bounds({"fl_kp_rad_per_ms2": (0.0, 0.0), "tf_kp_rad_per_ms2": (0.05, 0.05)})
    space = GainSpace.from_dict(b)
    assert space.free == (1, 2, 4, 5, 6) and (space.n_var, space.n_gains) == (5, 7)
    xl, xu = space.limits()
    assert len(xl) == len(xu) == 5
    g = space.to_gains(np.vstack([xl, xu, (xl + xu) / 2]))
    assert np.all(g[:, 3] == 0.0) and np.all(g[:, 0] == 0.05)
    assert g[1, 1] == pytest.approx(DEFAULT_BOUNDS["tf_ki_rad_per_ms"][1])
    np.testing.assert_array_equal(space.to_x(g[1:]), np.vstack([xu, (xl + xu) / 2]))


@pytest.mark.parametrize("bounds", [{"tf_kp_rad_per_ms2": (1.0, 0.1)},
                                    {"tf_kp_rad_per_ms2": (-1.0, 1.0)},
                                    {"tf_kp_rad_per_ms2": (0.0, 1.0)},
                                    {"fl_mean_rad": (0.0, 1.0)},
                                    {"tf_kp_rad_per_ms2": (float("nan"), 1.0)},
                                    {"nonsense": (0.1, 1.0)}])
def test_impossible_bounds_are_refused(bounds):
    with pytest.raises(ValueError):
        check_bounds(bounds)


def test_user_bounds_change_the_search_box():
    p = make_problem("paper", bounds={"tf_kd_rad_per_ms3": (1e-3, 1e-2)}, **FAST)
    assert p.xl[2] == pytest.approx(-4.0) and p.xu[2] == pytest.approx(-2.0)
    assert p.config["bounds"]["tf_kd_rad_per_ms3"] == [1e-3, 1e-2]


def test_one_simulator_call_per_generation_and_common_random_numbers(paper, monkeypatch):
    from optiride.simulate import BatchSimulator

    calls = []
    run = BatchSimulator.run

    def counting(self, gains, **kw):
        calls.append(len(gains))
        return run(self, gains, **kw)

    monkeypatch.setattr(BatchSimulator, "run", counting)
    X = np.random.default_rng(1).uniform(paper.xl, paper.xu, (9, 7))
    F1 = objectives_of(paper, X)
    F2 = objectives_of(paper, X[::-1])
    assert calls == [9, 9]                     # the whole population in one call
    assert np.array_equal(F1, F2[::-1])        # same seas every evaluation


def test_zero_gains_are_the_fixed_actuator_ship(paper):
    X = paper.space.to_x(np.zeros((1, 7)))
    F = objectives_of(paper, X)
    res = paper.simulate(np.zeros((1, 7)))
    assert F[0, 0] == res.metrics["msi_pct"][0, 0]
    assert F[0, 2] == 0.0                     # actuators held: no effort
    # A flap held on its lower stop (0 rad) with a command at the stop is not limited:
    # the limit fractions count steps a limit cut (optiride.simulate), so the
    # fixed-actuator ship is feasible, as it must be (it is the paper's baseline).
    G = paper.evaluate(X, return_values_of=["G"])
    assert res.metrics["fl_frac_amp_limit"][0, 0] == 0.0
    assert res.metrics["tf_frac_rate_limit"][0, 0] == 0.0
    assert np.all(G[0] <= 0.0)


def test_default_sea_settings_are_the_named_default():
    """A problem's dt, transient, record and sea period left out are
    ``SETTINGS["default"]``'s, recorded in its config; the legacy setting's step is the
    simulator's DEFAULT_DT, and a legacy run's config has no sea_period (as before)."""
    from optiride.sea_settings import SETTINGS
    from optiride.simulate import DEFAULT_DT

    d = SETTINGS["default"]
    p = PaperProblem()
    assert (p.dt_s, p.config["dt_s"], p.simulator.dt) == (d.dt_s,) * 3
    assert (p.config["transient_s"], p.config["duration_s"]) == (d.transient_s, d.duration_s)
    assert p.config.get("sea_period", "simulation") == d.sea_period
    assert {c.period for c in p.conditions} == {d.sea_period}
    legacy = SETTINGS["legacy"]
    assert legacy.dt_s == DEFAULT_DT
    q = PaperProblem(**FAST, dt_s=legacy.dt_s, sea_period=legacy.sea_period)
    assert "sea_period" not in q.config and {c.period for c in q.conditions} == {"simulation"}


@pytest.mark.slow
def test_grid_has_nine_groups_and_realisations():
    p = GridProblem(n_seeds=2, duration_s=30.0, transient_s=10.0)
    assert len(p.groups) == 9 and len(p.conditions) == 18
    assert sorted({(c.ssn, c.speed_kn) for c in p.conditions}) == \
        sorted((n, v) for n in (4, 5, 6) for v in (20.0, 30.0, 40.0))
    assert np.bincount(p.group_index).tolist() == [2] * 9
    F = objectives_of(p, np.random.default_rng(2).uniform(p.xl, p.xu, (3, 7)))
    assert F.shape == (3, 3)
    worst = GridProblem(duration_s=30.0, transient_s=10.0, objectives={"aggregation": "worst"})
    mean = GridProblem(duration_s=30.0, transient_s=10.0)
    X = np.random.default_rng(3).uniform(mean.xl, mean.xu, (4, 7))
    assert np.all(objectives_of(worst, X)[:, 0] >= objectives_of(mean, X)[:, 0])


def test_config_round_trip_and_pickle_without_simulator(paper):
    again = problem_from_config(paper.config)
    assert again.config == paper.config
    blob = pickle.dumps(paper)
    back = pickle.loads(blob)
    assert back.simulator is None and len(blob) < 200_000
    X = np.random.default_rng(4).uniform(paper.xl, paper.xu, (3, 7))
    assert np.array_equal(objectives_of(back, X), objectives_of(paper, X))
    bad = dict(paper.config, vessel_sha256="0" * 64)
    with pytest.raises(ValueError):
        problem_from_config(bad)


def test_unknown_problem_and_bad_settings():
    with pytest.raises(ValueError):
        make_problem("nope")
    with pytest.raises(ValueError):
        make_problem("paper", duration_s=60.0, transient_s=-1.0)
    with pytest.raises(ValueError, match="coarse"):
        make_problem("paper", duration_s=1.0, transient_s=20.0, dt_s=0.2)
    # the scored record follows the transient: a transient longer than it is fine
    assert make_problem("paper", duration_s=10.0, transient_s=20.0).conditions[0].transient_s == 20.0
    with pytest.raises(ValueError):
        make_problem("paper", n_seeds=0, **FAST)
    assert GAIN_NAMES[-1] == "fl_mean_rad"
