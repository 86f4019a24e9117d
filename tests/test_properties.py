"""Properties of the batch simulator's contract, tried on generated inputs (hypothesis):

* bad gains (wrong shape, wrong dtype, NaN or +-inf anywhere) raise ValueError naming
  the shape or the offending column;
* any finite gains, however large (|g| <= 1e3), give finite metrics inside their
  physical ranges; diverged runs carry exactly the documented penalties;
* calm water (Hs = 0) with the flaps at 0 deg gives exactly zero WVA metrics for any
  gains;
* results do not depend on how the population is cut into pieces;
* bad SeaCondition fields raise ValueError naming the field.

Records are short (30 s scored after 10 s of transient): the properties are exact or
structural, so length buys nothing.
"""

import math
import re

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from optiride.conditions import SeaCondition
from optiride.simulate import DIVERGED_PENALTY, GAIN_COLUMNS, METRICS, BatchSimulator

N_GAINS = len(GAIN_COLUMNS)

SHORT = dict(duration_s=30.0, transient_s=10.0)
FAST = settings(max_examples=25, deadline=None)
#: Metrics of the motion at the WVA point (simulate.METRIC_UNITS).
WVA_METRICS = ("wva_mean_abs_ms2", "wva_rms_ms2", "wva_freq_rad_s", "msi_pct", "msdv_ms15")


@pytest.fixture(scope="module")
def sim(ferry):
    return BatchSimulator(ferry, SeaCondition(40.0, 5, seed=21, **SHORT))


@pytest.fixture(scope="module")
def sims(ferry):
    """The ferry, and the ferry with its damping reversed to -30 % of nominal (unstable
    alone; gains decide whether the foils hold it), each in two seas."""
    h = ferry.hull
    seas = [SeaCondition(40.0, 5, seed=21, **SHORT),
            SeaCondition(20.0, 6, seed=3, heading_deg=150.0, **SHORT)]
    return {"nominal": BatchSimulator(ferry, seas),
            "unstable": BatchSimulator(ferry.with_hull(b33=-0.3 * h.b33, b55=-0.3 * h.b55),
                                       seas)}


@pytest.fixture(scope="module")
def calm_sim(ferry):
    return BatchSimulator(ferry, SeaCondition(40.0, None, hs=0.0, tp=10.0, seed=4, **SHORT))


wide = st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False)


def populations(max_rows=70, elements=wide):
    return st.integers(1, max_rows).flatmap(
        lambda n: hnp.arrays(np.float64, (n, N_GAINS), elements=elements))


# ---------------------------------------------------------------------------------------
# Input validation


def _is_valid_shape(shape):
    return shape == (N_GAINS,) or (len(shape) == 2 and shape[1] == N_GAINS and shape[0] >= 1)


@FAST
@given(shape=hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=9))
def test_wrong_shape_names_the_shape(sim, shape):
    assume(not _is_valid_shape(shape) and shape != (0, N_GAINS))  # (0, 7): "empty population"
    with pytest.raises(ValueError, match="shape") as err:
        sim.run(np.zeros(shape))
    assert str(tuple(shape)) in str(err.value) or str(shape) in str(err.value)


@pytest.mark.parametrize("kind", ["complex", "text", "object", "datetime"])
@FAST
@given(n=st.integers(1, 5), data=st.data())
def test_wrong_dtype_raises_value_error(sim, kind, n, data):
    """Arrays of the right shape but not real numbers: complex with a non-zero
    imaginary part (silently dropping it would change the controller), non-numeric
    text, objects (None), datetimes."""
    shape = (n, N_GAINS)
    if kind == "complex":
        g = data.draw(hnp.arrays(np.complex128, shape, elements=st.complex_numbers(
            max_magnitude=10.0, allow_nan=False, allow_infinity=False)))
        assume(np.any(g.imag != 0))
    elif kind == "text":
        g = np.full(shape, data.draw(st.sampled_from(["a", "kp", "", "1.0.0", "x2"])))
    elif kind == "object":
        g = np.zeros(shape, dtype=object)
        g[data.draw(st.integers(0, n - 1)), data.draw(st.integers(0, N_GAINS - 1))] = None
    else:
        g = np.full(shape, np.datetime64("2024-01-01T00:00:00"))
    with pytest.raises(ValueError, match="gains"):
        sim.run(g)


@FAST
@given(data=st.data(), n=st.integers(1, 9),
       bad=st.lists(st.sampled_from([math.nan, math.inf, -math.inf]), min_size=1, max_size=5))
def test_non_finite_gain_names_its_column(sim, data, n, bad):
    g = data.draw(hnp.arrays(np.float64, (n, N_GAINS), elements=wide))
    cells = data.draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, N_GAINS - 1)),
                               min_size=len(bad), max_size=len(bad)))
    for (r, c), v in zip(cells, bad):
        g[r, c] = v
    bad_columns = {GAIN_COLUMNS[c] for c in np.flatnonzero((~np.isfinite(g)).any(axis=0))}
    with pytest.raises(ValueError) as err:
        sim.run(g)
    named = set(re.findall(r"\b(?:tf|fl)_[a-z0-9_]+", str(err.value))) & set(GAIN_COLUMNS)
    assert named and named <= bad_columns, (str(err.value), bad_columns)
    assert "finite" in str(err.value)


# ---------------------------------------------------------------------------------------
# Finite gains -> finite metrics in their ranges


def _check_ranges(sim, res):
    m, div = res.metrics, res.diverged
    for k in METRICS:
        assert np.all(np.isfinite(m[k])), k
        assert np.all(m[k][div] == DIVERGED_PENALTY[k]), k
    ok = ~div
    for k in METRICS:
        if "frac" in k or "cavitation" in k:
            assert np.all((m[k][ok] >= 0.0) & (m[k][ok] <= 1.0)), k
        elif not k.endswith("mean_rad"):
            assert np.all(m[k][ok] >= 0.0), k
    assert np.all(m["msi_pct"][ok] <= 100.0)
    v = sim.vessel
    for pre, foil in (("tf", v.actuator("tfoil")), ("fl", v.actuator("flaps"))):
        limit = max(abs(foil.angle_min), abs(foil.angle_max)) * (1.0 + 1e-12)
        assert np.all(np.abs(m[f"{pre}_angle_mean_rad"][ok]) <= limit), pre
        assert np.all(m[f"{pre}_angle_rms_rad"][ok] <= limit), pre


@FAST
@given(g=populations(), which=st.sampled_from(["nominal", "unstable"]))
def test_finite_gains_give_finite_metrics(sims, g, which):
    sim = sims[which]
    res = sim.run(g)
    assert res.diverged.shape == (g.shape[0], 2) and res.diverged.dtype == np.bool_
    _check_ranges(sim, res)


@FAST
@given(g=populations(max_rows=8, elements=st.sampled_from([-1e3, -1.0, 0.0, 1e-3, 1.0, 1e3])))
def test_extreme_gain_corners_give_finite_metrics(sims, g):
    """The corners of the box, where saturation and chatter are worst."""
    for sim in sims.values():
        _check_ranges(sim, sim.run(g))


# ---------------------------------------------------------------------------------------
# Calm water


@FAST
@given(g=populations(max_rows=70))
def test_calm_water_with_flaps_at_zero_gives_zero_wva_metrics(calm_sim, g):
    """Hs = 0: no wave force and no wave elevation; flaps commanded about 0 deg and the
    T-foil about 0 deg give no lift in still water, the ship starts at rest, every PID
    term is a gain times WVA = 0: the WVA is exactly 0 at every step, for any gains."""
    g = g.copy()
    g[:, GAIN_COLUMNS.index("fl_mean_rad")] = 0.0
    res = calm_sim.run(g)
    assert not res.diverged.any()
    for k in WVA_METRICS:
        assert np.all(res.metrics[k] == 0.0), (k, res.metrics[k].max())


# ---------------------------------------------------------------------------------------
# Chunking


@pytest.mark.slow
@FAST
@given(data=st.data(), n=st.integers(1, 200))
def test_results_do_not_depend_on_how_the_population_is_cut(sims, data, n):
    sim = sims["unstable"]
    g = data.draw(hnp.arrays(np.float64, (n, N_GAINS), elements=st.floats(-5.0, 5.0)))
    cuts = sorted(set(data.draw(st.lists(st.integers(1, max(1, n - 1)), max_size=4)))) if n > 1 else []
    whole = sim.run(g)
    edges = [0, *cuts, n]
    parts = [sim.run(g[a:b]) for a, b in zip(edges[:-1], edges[1:])]
    assert np.array_equal(np.concatenate([p.diverged for p in parts]), whole.diverged)
    for k in METRICS:
        assert np.array_equal(np.concatenate([p.metrics[k] for p in parts]), whole.metrics[k]), k


# ---------------------------------------------------------------------------------------
# SeaCondition fields


def _raises_naming(field, **kw):
    with pytest.raises(ValueError, match=re.escape(field)):
        SeaCondition(**kw)


@settings(max_examples=30, deadline=None)
@given(v=st.one_of(st.floats(max_value=0.0), st.just(math.nan), st.just(math.inf),
                   st.just(-math.inf)))
def test_bad_duration(v):
    _raises_naming("duration_s", duration_s=v)


@settings(max_examples=30, deadline=None)
@given(v=st.one_of(st.floats(max_value=-1e-300), st.just(math.nan),
                   st.just(math.inf)))
def test_bad_transient(v):
    _raises_naming("transient_s", transient_s=v)


@settings(max_examples=30, deadline=None)
@given(v=st.one_of(st.floats(max_value=0.0, exclude_max=True),
                   st.floats(min_value=360.0, exclude_min=True), st.just(math.nan)))
def test_heading_outside_0_360(v):
    """Headings 0-360 deg (0 following seas, 180 head seas); outside, or not a number,
    the field is named."""
    _raises_naming("heading_deg", heading_deg=v)


@settings(max_examples=30, deadline=None)
@given(v=st.one_of(st.integers().filter(lambda s: s not in (4, 5, 6)),
                   st.floats().filter(lambda s: not float(s).is_integer()),
                   st.just(math.inf), st.just(-math.inf), st.just(math.nan),
                   st.booleans(), st.text(max_size=3)))
def test_unknown_ssn(v):
    """Only the tabulated sea states 4, 5, 6 (as integers); 5.5 is not SSN 5."""
    _raises_naming("ssn", ssn=v)


@settings(max_examples=30, deadline=None)
@given(duration=st.floats(0.1, 3600.0), transient=st.floats(0.0, 600.0),
       heading=st.floats(90.0, 180.0), ssn=st.sampled_from([4, 5, 6, np.int64(5)]))
def test_valid_conditions_are_accepted(duration, transient, heading, ssn):
    """The other side of the boundaries above: every value inside them is accepted."""
    c = SeaCondition(ssn=ssn, duration_s=duration, transient_s=transient, heading_deg=heading)
    assert c.duration_s == duration and c.heading_deg == heading
