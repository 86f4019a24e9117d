"""optiride.objectives: metrics -> objectives and constraints (synthetic metrics whose
answers are known by hand)."""

import math

import numpy as np
import pytest

from optiride import objectives as obj
from optiride.heave_pitch import vessel_layout
from optiride.simulate import METRICS
from optiride.vessel import default_vessel, seed_vessel

# the seed-literal ferry, whose flaps count in the cavitation objective as its T-foil does
VESSEL = vessel_layout(seed_vessel())
BARE = vessel_layout(seed_vessel().without_actuators())


def metrics(n=2, nc=3, **values):
    """Every metric 0 except the given ones (arrays broadcast to (n, nc))."""
    m = {k: np.zeros((n, nc)) for k in METRICS}
    for k, v in values.items():
        m[k] = np.broadcast_to(np.asarray(v, float), (n, nc)).copy()
    return m


def test_aggregate_averages_realisations_then_groups():
    v = np.array([[1.0, 3.0, 10.0]])
    groups = np.array([0, 0, 1])          # two realisations of group 0, one of group 1
    assert obj.aggregate(v, groups, "mean")[0] == pytest.approx((2.0 + 10.0) / 2)
    assert obj.aggregate(v, groups, "worst")[0] == 10.0


def test_sickness_objective_is_msi_or_msdv():
    m = metrics(msi_pct=[[10, 20, 30]], msdv_ms15=[[1, 2, 3]])
    groups = np.arange(3)
    F, _ = obj.evaluate(m, np.zeros((2, 3), bool), VESSEL, obj.ObjectiveSettings(), groups)
    assert F[0, 0] == pytest.approx(20.0)
    F, _ = obj.evaluate(m, np.zeros((2, 3), bool), VESSEL,
                        obj.ObjectiveSettings(sickness="msdv", aggregation="worst"), groups)
    assert F[0, 0] == pytest.approx(3.0)


def test_cavitation_combines_foils_by_max_or_mean_and_smooth_variant():
    m = metrics(tf_frac_cavitating=0.4, fl_frac_cavitating=0.1, tf_cavitation_smooth=0.5,
                fl_cavitation_smooth=0.3)
    g = np.zeros(3, int)
    nodiv = np.zeros((2, 3), bool)
    assert obj.evaluate(m, nodiv, VESSEL, obj.ObjectiveSettings(), g)[0][0, 1] == pytest.approx(0.4)
    s = obj.ObjectiveSettings(cavitation_combine="mean")
    assert obj.evaluate(m, nodiv, VESSEL, s, g)[0][0, 1] == pytest.approx(0.25)
    s = obj.ObjectiveSettings(cavitation="smooth")
    assert obj.evaluate(m, nodiv, VESSEL, s, g)[0][0, 1] == pytest.approx(0.5)
    # the default ferry's transom flaps do not cavitate: the objective is the T-foil's
    ferry = vessel_layout(default_vessel())
    for s in (obj.ObjectiveSettings(), obj.ObjectiveSettings(cavitation_combine="mean")):
        assert obj.evaluate(m, nodiv, ferry, s, g)[0][0, 1] == pytest.approx(0.4)


def test_effort_is_mean_rms_rate_over_rate_limit():
    rmax = VESSEL.actuator("tfoil").rate_max
    assert VESSEL.actuator("flaps").rate_max == rmax
    m = metrics(tf_rate_rms_rad_s=0.5 * rmax, fl_rate_rms_rad_s=0.1 * rmax)
    F, _ = obj.evaluate(m, np.zeros((2, 3), bool), VESSEL, obj.ObjectiveSettings(), np.zeros(3, int))
    assert F[0, 2] == pytest.approx(0.3)


def test_constraints_divergence_and_limit_fractions():
    m = metrics(tf_frac_amp_limit=0.3, fl_frac_amp_limit=0.05, fl_frac_rate_limit=0.1)
    div = np.zeros((2, 3), bool)
    div[1, 2] = True
    s = obj.ObjectiveSettings(max_amp_limit_frac=0.25, max_rate_limit_frac=0.15)
    _, G = obj.evaluate(m, div, VESSEL, s, np.arange(3))
    assert G[0, 0] == 0.0 and G[1, 0] == pytest.approx(1 / 3)
    assert G[0, 1] == pytest.approx(0.3 - 0.25)   # worst actuator, infeasible
    assert G[0, 2] == pytest.approx(0.1 - 0.15)   # feasible


def test_bare_hull_has_no_cavitation_effort_or_limits():
    m = metrics(msi_pct=40.0, tf_frac_cavitating=1.0, fl_frac_amp_limit=1.0)
    F, G = obj.evaluate(m, np.zeros((2, 3), bool), BARE,
                        obj.ObjectiveSettings(), np.zeros(3, int))
    assert F[0].tolist() == [40.0, 0.0, 0.0]
    assert np.all(G[0] <= 0)


@pytest.mark.parametrize("kwargs", [{"sickness": "vomit"}, {"aggregation": "median"},
                                    {"max_amp_limit_frac": 1.5}, {"max_rate_limit_frac": float("nan")}])
def test_settings_reject_bad_values(kwargs):
    with pytest.raises(ValueError):
        obj.ObjectiveSettings(**kwargs)


def test_a_subset_of_objectives_sets_n_obj():
    """Two objectives: F has two columns, in the canonical order, and names follow."""
    m = metrics(msi_pct=[[10, 20, 30]], tf_rate_rms_rad_s=0.1, fl_rate_rms_rad_s=0.1)
    s = obj.ObjectiveSettings(objectives=("effort", "sickness"))
    assert s.objectives == ("sickness", "effort") and s.n_obj == 2
    assert s.objective_columns() == ("obj_msi_pct", "obj_effort_frac")
    F, G = obj.evaluate(m, np.zeros((2, 3), bool), VESSEL, s, np.zeros(3, int))
    assert F.shape == (2, 2) and G.shape == (2, 3)
    assert F[0, 0] == pytest.approx(20.0)
    with pytest.raises(ValueError, match="subset of sickness, cavitation, effort"):
        obj.ObjectiveSettings(objectives=("comfort",))
    assert "objectives" not in obj.ObjectiveSettings().to_dict()


# -- standard errors (obj.standard_error) ----------------------------------
def test_standard_error_of_a_weighted_mean_matches_the_spread_of_repeated_estimates():
    """Draws of known spread: two groups (sigma 1 and 3), 4 realisations each, weights
    0.25 / 0.75. The truth is sqrt(0.25^2 * 1/4 + 0.75^2 * 9/4) = 1.1592; the estimate
    from each repeat's own 4 realisations averages (in variance) to it, and the spread
    of the repeated weighted means is it (20 000 repeats: 1 % sampling error)."""
    rng = np.random.default_rng(5)
    n_rep, groups = 20000, np.array([0, 0, 0, 0, 1, 1, 1, 1])
    v = rng.normal(0.0, 1.0, (n_rep, 8)) * np.array([1.0] * 4 + [3.0] * 4)
    w = [0.25, 0.75]
    se = obj.standard_error(v, groups, "mean", w)
    truth = math.sqrt(0.25 ** 2 * 1.0 / 4 + 0.75 ** 2 * 9.0 / 4)
    assert math.sqrt(np.mean(se ** 2)) == pytest.approx(truth, rel=0.01)
    assert obj.aggregate(v, groups, "mean", w).std() == pytest.approx(truth, rel=0.015)
    # the error of a score over 2 realisations of half the length: the same spread,
    # variance x 2 for the length and x 2 for the count
    se2 = obj.standard_error(v, groups, "mean", w, realisations=2, variance_scale=2.0)
    np.testing.assert_allclose(se2, 2.0 * se, rtol=1e-12)


def test_standard_error_of_the_worst_group_and_of_a_single_realisation():
    """'worst': the error of the group whose mean is largest (of the groups of nonzero
    weight); one realisation per group: no spread to estimate, NaN."""
    groups = np.array([0, 0, 1, 1])
    v = np.array([[1.0, 3.0, 10.0, 14.0],      # group 1 is worst: s = 2.828, / sqrt 2 = 2
                  [9.0, 11.0, 0.0, 6.0]])      # group 0 is worst: s = 1.414 -> 1
    np.testing.assert_allclose(obj.standard_error(v, groups, "worst"), [2.0, 1.0])
    # a zero weight drops its group from 'worst'
    np.testing.assert_allclose(obj.standard_error(v, groups, "worst", [1.0, 0.0]),
                               [1.0, 1.0])
    assert np.isnan(obj.standard_error(v[:, [0, 2]], np.array([0, 1]), "mean")).all()
