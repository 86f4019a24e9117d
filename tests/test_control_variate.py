"""The linear closed loop as a control variate (optiride.control_variate): unbiased on a
linear case, its time domain the kernel's own values there, exact on the sea's grid
for a mean square, and unbiased on a non-linear member of the paper front under both
sea periods. The variance reductions themselves are measured by
bench/bench_control_variate.py (noisy numbers, not asserted here)."""

import csv
import dataclasses
from pathlib import Path

import numpy as np
import pytest

from optiride import BatchSimulator, SeaCondition, default_vessel
from optiride import control_variate as cvm
from optiride.objectives import standard_error

ROOT = Path(__file__).resolve().parents[1]
#: small PID gains on both actuators (tests/test_freqdomain.py's "moderate PID")
MODERATE_PID = np.array([[0.05, 0.05, 0.005, 0.05, 0.05, 0.005, 0.0]])


def _linear_vessel():
    """The ferry with its limits made inactive: huge amplitude and rate limits, foils
    10 km deep (no emergence, no orbital flow; cavitation only enters metrics), no
    stall (at SSN5 the T-foil's incidence passes its stall angle 0.1 % of the time)."""
    def lin(f):
        return dataclasses.replace(f, angle_min=-1e3, angle_max=1e3, rate_max=1e6, depth=1e4,
                                   physics=dataclasses.replace(f.physics, stall=False))
    v = default_vessel()
    return dataclasses.replace(v, actuators=tuple(lin(a) for a in v.actuators))


def _se(values):
    """Standard error of the mean over realisations (one group)."""
    values = np.atleast_2d(values)
    return float(standard_error(values, np.zeros(values.shape[1], int), "mean")[0])


@pytest.fixture(scope="module")
def linear_case():
    """32 seas of 25 s + 300 s at dt 0.05 s, periodic on the record (the default
    settings' sea), the moderate PID on the limit-free ferry."""
    conds = [SeaCondition(40.0, 5, seed=s, transient_s=25.0, duration_s=300.0, period="record")
             for s in range(32)]
    sim = BatchSimulator(_linear_vessel(), conds, dt=0.05)
    res = sim.run(MODERATE_PID)
    return res, cvm.control_variate(sim, MODERATE_PID, res)


@pytest.mark.slow   # the fixture: a kernel run of 32 seas
def test_the_linear_case_reaches_no_limit(linear_case):
    res, _ = linear_case
    fracs = [k for k in res.metrics if "_frac_" in k]
    assert len(fracs) >= 10
    for k in fracs:
        assert np.all(res.metrics[k] == 0.0), k


@pytest.mark.slow   # the fixture: a kernel run of 32 seas
@pytest.mark.parametrize("name", ["msi_pct", "wva_mean_abs_ms2", "wva_rms_ms2",
                                  "tf_angle_rms_rad", "tf_rate_rms_rad_s", "fl_lift_rms_kn"])
def test_the_corrected_mean_equals_the_plain_mean_within_their_errors(linear_case, name):
    """(a) Unbiased: over n = 32 seeds the mean of Y_cv equals the plain estimator's
    within 3 standard errors of their difference (whose SE is that of L_td - L_fd)
    and 1e-5 relative (the transient's remainder in a mean square).
    Measured: MSI 32.32 +- 0.11 (plain) and 32.2692 +- 0.00005 (Y_cv), 0.45 SE apart;
    mean |WVA| 1.1472 +- 0.0033 and 1.14567 +- 0.0000015 m/s^2, 0.47 SE: the offset
    is the plain estimator's own scatter. (With the Gaussian sqrt(2/pi) rms for L_fd's
    mean |WVA|, 0.14 % lower, the offsets were 0.95 SE on these seeds, and of the same
    sign on every member of the paper front in bench/bench_control_variate.py.) A mean
    square's correction is under 2e-6 relative (the next tests), so there Y_cv = Y."""
    _, c = linear_case
    y, ycv = c.y[name][0], c.y_cv[name][0]
    diff = y - ycv                      # = L_td - L_fd
    se_d = _se(diff)
    # + 1e-5 relative: the transient's remainder in a mean square (the next test)
    assert abs(y.mean() - ycv.mean()) <= 3 * se_d + 1e-5 * abs(y.mean())


@pytest.mark.slow   # the fixture: a kernel run of 32 seas
def test_the_linear_time_domain_is_the_kernels_own_value(linear_case):
    """(b) With no limit reached the kernel is the linear loop (which linearises
    eq. 17's incidence): L_td equals Y within 0.05 % on every statistic of every
    sea, 0.1 % for the T-foil's incidence and lift (measured at most 2.6e-4 and
    4.9e-4), so Y_cv's spread is far below Y's where Y has one: the standard
    deviation over the seeds of MSI and of mean |WVA| falls 2100-fold (measured)."""
    _, c = linear_case
    for name in c.names:
        tol = 1e-3 if "aoa" in name or "tf_lift" in name else 5e-4
        np.testing.assert_allclose(c.l_td[name], c.y[name], rtol=tol, err_msg=name)
    for name in ("msi_pct", "wva_mean_abs_ms2"):
        assert c.y_cv[name].std() < 0.01 * c.y[name].std(), name


@pytest.mark.slow   # the fixture: a kernel run of 32 seas
def test_a_mean_square_on_the_records_grid_is_exact(linear_case):
    """With the sea periodic on the record its amplitudes are deterministic on the
    record's grid, so a linear output's mean square over the record is the sum over
    the grid whatever the phases: L_td = L_fd to the transient's remainder (measured
    at most 2.1e-6 relative); mean |WVA| is not quadratic and scatters (1.6 % rms)."""
    _, c = linear_case
    for name in c.names:
        if name.endswith(("rms_ms2", "rms_rad", "rms_kn", "rms_rad_s", "freq_rad_s")):
            np.testing.assert_allclose(c.l_td[name], c.l_fd[name], rtol=1e-5, err_msg=name)
    assert c.l_td["wva_mean_abs_ms2"].std() > 1e-3 * c.l_fd["wva_mean_abs_ms2"].mean()


def _front_member(i=10):
    import problems

    rows = list(csv.DictReader(open(ROOT / "results" / "paper-reference" / "front.csv")))
    return problems, rows[i]


@pytest.mark.slow
@pytest.mark.parametrize("settings", ["default", "legacy"])
def test_a_nonlinear_front_member_is_corrected_without_bias(settings):
    """(c) A member of the paper front (limits and a mean flap deflection: the kernel
    is not the linear loop) under the default sea (periodic on the record) and the
    legacy one (periodic on the whole simulated time), 12 seeds: the correction
    L_td - L_fd has mean zero within 3 standard errors on every statistic, which holds
    whatever the kernel does (E[L_td] = L_fd). The variance ratios are in the bench."""
    from optiride.sea_settings import SETTINGS

    problems, row = _front_member()
    s = SETTINGS[settings]
    p = problems.make_problem("paper", n_seeds=12, dt_s=s.dt_s, transient_s=s.transient_s,
                              duration_s=s.duration_s, sea_period=s.sea_period)
    g = np.array([[float(row[k]) for k in p.gain_names]])
    c = cvm.control_variate(p.simulator, g)
    assert "msi_pct" in c.names and "tf_rate_rms_rad_s" in c.names
    for name in c.names:
        d = (c.l_td[name] - c.l_fd[name])[0]
        assert abs(d.mean()) <= 3 * _se(d) + 1e-9 * abs(c.l_fd[name][0, 0]), name


def _monte_carlo_mean_abs(r, n_draws, chunk, seed=1):
    """Mean and standard error of |sum_k r_k cos(phi_k)| over uniform random phases."""
    rng = np.random.default_rng(seed)
    d = np.concatenate([np.abs(np.cos(rng.uniform(0, 2 * np.pi, (chunk, len(r)))) @ r)
                        for _ in range(n_draws // chunk)])
    return d.mean(), d.std(ddof=1) / np.sqrt(len(d))


def test_the_mean_abs_expectation_is_that_of_a_random_phase_sum():
    """L_fd's mean |WVA| is E|sum_k r_k cos(phi_k)| over uniform phases: a single
    cosine gives 2/pi (analytic; the integral's truncation costs 2e-4 there, the worst
    case: J0 decays slowly; the Gaussian value is 11 % lower); eight unequal
    components against a Monte Carlo mean over 400 000 phase draws, within 4 of its
    standard errors (the Gaussian value lies 1.5 %, ~15 of them, below)."""
    assert cvm.mean_abs_of_random_phase_sum([1.0]) == pytest.approx(2 / np.pi, rel=3e-4)
    r8 = np.array([1.0, 0.8, 0.7, 0.5, 0.5, 0.4, 0.3, 0.2])
    mc, se = _monte_carlo_mean_abs(r8, 400000, 20000)
    exact = cvm.mean_abs_of_random_phase_sum(r8)
    gauss = np.sqrt(2 / np.pi) * np.sqrt(0.5 * np.sum(r8 * r8))
    assert abs(exact - mc) < 4 * se and exact - gauss > 4 * se


@pytest.mark.slow
def test_the_mean_abs_expectation_on_the_default_sea():
    """The default sea's WVA amplitudes under the moderate PID (563 components): the
    expectation within 4 standard errors of a Monte Carlo mean over 20 000 draws."""
    conds = [SeaCondition(40.0, 5, seed=0, transient_s=25.0, duration_s=300.0)]
    sim = BatchSimulator(_linear_vessel(), conds, dt=0.05)
    layout, p = sim.layout, sim.prepared[0]
    bins, w, amp, n = cvm._grid_amplitudes(sim.vessel, p)
    lp = cvm._loops(layout, [p.speed], MODERATE_PID, p.dt)[p.speed][0]
    h, _, names = cvm._responses(layout, lp, w, p.dt)
    r = np.abs(np.einsum("fom,fm->fo", h, amp)[:, names.index("wva_ms2")])
    mc, se = _monte_carlo_mean_abs(r, 20000, 2000)
    assert abs(cvm.mean_abs_of_random_phase_sum(r) - mc) < 4 * se
