"""The linear closed loop as a control variate for the statistics it predicts.

For each candidate (gains) and each condition, the layout's linear closed loop
(``optiride.freqdomain.layout_closed_loop``, sampled at the kernel's step) is driven by
the condition's own wave force series (``PreparedCondition.force_out``/``force_mid``,
same transient, same record), which gives its time-domain value ``L_td`` of each
statistic, and is evaluated in the frequency domain on the same sea's frequency grid,
which gives ``L_fd``. The kernel's estimate ``Y`` is corrected,

    Y_cv = Y - beta (L_td - L_fd),

beta = 1 by default: unbiased as far as E[L_td] = L_fd. For a mean square that holds
exactly (the sea's amplitudes are deterministic, sqrt(2 S dw), on its grid, and the
record's mean square of a random-phase sum is their sum over the grid whatever the
phases) up to the transient's remainder; for mean |WVA| too, L_fd being the
expectation of |sum of cosines| over the uniform phases (exact, not the Gaussian
sqrt(2/pi) rms, which is 0.14 % low on the default record's grid); the mean frequency
and MSI are non-linear functions of those, biased only at second order in their
scatter. The amplitudes are read off each sea's force series per frequency bin: in
following seas, where up to three wave components share a bin, a bin's amplitude is
that sea's own, L_fd the expectation given it (still unbiased, correcting less; not
measured). ``optimal_beta`` estimates the variance-minimising beta from the sample:
that estimate is biased O(1/n).

Statistics (names as the simulator's metrics): ``wva_rms_ms2``, ``wva_mean_abs_ms2``,
``wva_freq_rad_s``, ``msi_pct`` and, per fitted actuator ``tag``, ``tag_angle_rms_rad``,
``tag_rate_rms_rad_s``, ``tag_lift_rms_kn``, ``tag_aoa_rms_rad``. The linear loop has
no mean deflection (it drops out), no saturation, emergence, cavitation or stall: where
the kernel's value carries a mean (an actuator's rms with a mean deflection) or a
limit, L_td is a weaker correlate and the correction pays less, but stays unbiased.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from .comfort import msi_percent
from .conditions import prepare_condition
from .freqdomain import layout_closed_loop


@dataclasses.dataclass(frozen=True)
class LinearStatistics:
    """A statistic per (candidate, condition) of the linear loop: ``values`` name ->
    array (n_candidates, n_conditions), units in the names."""

    values: dict

    def __getitem__(self, name):
        return self.values[name]


def _loops(layout, speeds, gains, dt):
    """[n_speeds][n_candidates] sampled linear loops (each checked stable)."""
    out = {}
    for s in sorted(set(speeds)):
        row = []
        for g in np.atleast_2d(gains):
            lp = layout_closed_loop(layout, s, g, dt)
            if not lp.is_stable():
                raise ValueError(f"control_variate: the linear closed loop is unstable for "
                                 f"gains {list(g)!r}")
            row.append(lp)
        out[s] = row
    return out


def _rows(layout, loop):
    """Output rows over the loop's state and force: (C, D, names) with the rows of
    ``loop.outputs``, then the velocity each mean frequency uses (``wva_velocity``)."""
    n_plant = layout.plant.n_states
    vel = [o for o in layout.outputs if o.name == "wva_velocity"]
    c, d = loop.c, loop.d
    names = list(loop.outputs)
    if vel:
        if any(abs(v) > 0 for v in vel[0].d):
            raise ValueError("control_variate: the WVA velocity output depends on the force")
        row = np.zeros(loop.a.shape[0])
        row[:n_plant] = vel[0].c
        c = np.vstack([c, row])
        d = np.vstack([d, np.zeros(d.shape[1])])
        names.append("wva_velocity")
    return c, d, names


def _angle_tags(names):
    return [n[:-len("_angle_rad")] for n in names if n.endswith("_angle_rad")]


def _statistics(ms, mean_abs, names, rate_ms, dt):
    """The statistics from per-output mean squares ms [name] and mean |wva|."""
    out = {}
    if "wva_ms2" in names:
        out["wva_rms_ms2"] = np.sqrt(ms["wva_ms2"])
        out["wva_mean_abs_ms2"] = mean_abs
        if "wva_velocity" in names:
            freq = np.sqrt(ms["wva_ms2"] / ms["wva_velocity"])
            out["wva_freq_rad_s"] = freq
            out["msi_pct"] = msi_percent(mean_abs, np.maximum(freq, 1e-6))
    for n in names:
        if n in ("wva_ms2", "wva_velocity"):
            continue
        base, unit = n.rsplit("_", 1)
        out[f"{base}_rms_{unit}"] = np.sqrt(ms[n])
    for tag, v in rate_ms.items():
        out[f"{tag}_rate_rms_rad_s"] = np.sqrt(v) / dt
    return out


def time_domain(layout, prepared, gains):
    """L_td: the linear loop's statistics over each prepared condition's record.

    Parameters
    ----------
    layout : optiride.layout.Layout
        The layout the kernel steps (``problem._cached_layout()``).
    prepared : sequence of optiride.conditions.PreparedCondition
        The conditions as the simulator prepared them (one dt).
    gains : array_like (n_candidates, n_gains)
        The layout's gains [natural units].

    Returns
    -------
    LinearStatistics
        (n_candidates, n_conditions) per statistic.
    """
    gains = np.atleast_2d(np.asarray(gains, dtype=float))
    dt = prepared[0].dt
    n_steps = {p.n_steps for p in prepared}
    if len(n_steps) != 1 or any(p.dt != dt for p in prepared):
        raise ValueError("control_variate: the conditions must share dt and length")
    n_steps = n_steps.pop()
    n_tr = prepared[0].n_transient
    loops = _loops(layout, [p.speed for p in prepared], gains, dt)
    nc, nk = len(gains), len(prepared)
    # batch b = candidate * n_conditions + condition
    lps = [loops[p.speed][i] for i in range(nc) for p in prepared]
    # candidates' loops differ in their states (an integrator only with an integral
    # gain ...): each padded to the largest with states that stay 0 and show nowhere
    n_max = max(lp.a.shape[0] for lp in lps)

    def pad(x, rows, cols):
        out = np.zeros((x.shape[0] if rows is None else rows, x.shape[1] if cols is None else cols))
        out[:x.shape[0], :x.shape[1]] = x
        return out
    A = np.stack([pad(lp.a, n_max, n_max) for lp in lps])
    Bo = np.stack([pad(lp.b_out, n_max, None) for lp in lps])
    Bm = np.stack([pad(lp.b_mid, n_max, None) for lp in lps])
    rows = [_rows(layout, lp) for lp in lps]
    names = rows[0][2]
    C = np.stack([pad(r[0], None, n_max) for r in rows])
    D = np.stack([r[1] for r in rows])
    # per step: y = C x + D F_out ; x' = A x + Bo F_out + Bm F_mid, all in one
    # (n_out + n, n + 2m) map per batch member, applied as one matmul per step
    n, m = A.shape[1], Bo.shape[2]
    M = np.concatenate([np.concatenate([C, D, np.zeros_like(D)], axis=2),
                        np.concatenate([A, Bo, Bm], axis=2)], axis=1)
    Mt = np.ascontiguousarray(np.transpose(M, (0, 2, 1)))
    fo = np.stack([p.force_out for p in prepared])        # (nk, n_steps, m)
    fm = np.stack([p.force_mid for p in prepared])
    fo = np.tile(fo, (nc, 1, 1))
    fm = np.tile(fm, (nc, 1, 1))
    n_out = C.shape[1]
    j_ang = [names.index(f"{t}_angle_rad") for t in _angle_tags(names)]
    j_wva = names.index("wva_ms2") if "wva_ms2" in names else None
    z = np.zeros((len(lps), 1, n + 2 * m))
    sq = np.zeros((len(lps), n_out))
    sabs = np.zeros(len(lps))
    srate = np.zeros((len(lps), len(j_ang)))
    prev_ang = None
    for k in range(n_steps):
        z[:, 0, n:n + m] = fo[:, k]
        z[:, 0, n + m:] = fm[:, k]
        w = np.matmul(z, Mt)[:, 0]
        y = w[:, :n_out]
        if k >= n_tr:
            sq += y * y
            if j_wva is not None:
                sabs += np.abs(y[:, j_wva])
            if k > n_tr:
                step = y[:, j_ang] - prev_ang
                srate += step * step
        prev_ang = y[:, j_ang]
        z[:, 0, :n] = w[:, n_out:]
    # the rate: each record step's change of the applied angle, k -> k+1 (the last
    # step's change uses the state after it)
    last = np.matmul(z[:, :, :n], np.transpose(C, (0, 2, 1)))[:, 0, j_ang]
    step = last - prev_ang
    srate += step * step
    n_rec = n_steps - n_tr
    ms = {nm: (sq[:, j] / n_rec).reshape(nc, nk) for j, nm in enumerate(names)}
    mean_abs = (sabs / n_rec).reshape(nc, nk)
    rate = {t: (srate[:, i] / n_rec).reshape(nc, nk) for i, t in enumerate(_angle_tags(names))}
    return LinearStatistics(_statistics(ms, mean_abs, names, rate, dt))


def _grid_amplitudes(vessel, prepared):
    """(bins [n_f] of the rfft, omega_e [n_f] [rad/s], complex force amplitudes [n_f, m],
    period n [steps]) of a condition's sea on its own frequency grid: f(t) = Re sum_k
    F_k exp(j omega_k t), t from the period's start, read off one period of the
    un-faded force series by a DFT (the scored record when the sea is periodic on it;
    else the whole simulated time, prepared again without the fade-in)."""
    c, dt = prepared.condition, prepared.dt
    if c.period == "record":
        f = prepared.force_out[prepared.n_transient:]
    else:   # the same grid and phases: one period of n_steps, no transient, no fade-in
        full = dataclasses.replace(c, period="record", transient_s=0.0,
                                   duration_s=prepared.n_steps * dt)
        f = prepare_condition(vessel, full, dt).force_out
    n = len(f)
    amp = np.fft.rfft(f, axis=0) * (2.0 / n)
    w = 2 * math.pi * np.fft.rfftfreq(n, dt)
    size = np.abs(amp).max(axis=1)
    keep = size > 1e-9 * size.max()       # the components (the rest is round-off)
    keep[0] = False
    if n % 2 == 0:
        keep[-1] = False
    bins = np.flatnonzero(keep)
    return bins, w[bins], amp[bins], n


def _responses(layout, lp, w, dt):
    """(h [n_f, n_rows, m] complex response of each output row to a unit force
    amplitude, lam = exp(j w dt), row names) of the sampled loop ``lp`` at ``w``
    [rad/s] (the force at t_k + dt/2 the same wave half a step on)."""
    c, d, names = _rows(layout, lp)
    lam = np.exp(1j * w * dt)
    half = np.exp(1j * w * dt / 2)[:, None, None]
    b = lp.b_out + lp.b_mid * half
    nn = lp.a.shape[0]
    x = np.linalg.solve(lam[:, None, None] * np.eye(nn) - lp.a, b)   # [f, n, m]
    return np.einsum("on,fnm->fom", c, x) + d, lam, names


def _each_response(layout, prepared, gains, vessel):
    """(gains, dt, an iterator over every candidate ic and sea ik of (ic, ik, the
    prepared sea, its grid's key, the grid's bins and period n [steps], the step's
    lambda, the output names, the loop's complex response y [n_freq, n_outputs] to the
    sea's amplitudes)) (the responses computed once per candidate and grid)."""
    gains, dt, loops, grids = _setup(layout, prepared, gains, vessel)

    def each():
        cache = {}
        for ic in range(len(gains)):
            for ik, p in enumerate(prepared):
                bins, w, amp, n = grids[ik]
                key = (ic, p.speed, n, bins.tobytes())
                if key not in cache:
                    cache[key] = _responses(layout, loops[p.speed][ic], w, dt)
                h, lam, names = cache[key]
                yield ic, ik, p, key, bins, n, lam, names, np.einsum("fom,fm->fo", h, amp)
    return gains, dt, each()


def _setup(layout, prepared, gains, vessel):
    gains = np.atleast_2d(np.asarray(gains, dtype=float))
    dt = prepared[0].dt
    loops = _loops(layout, [p.speed for p in prepared], gains, dt)
    grids = [_grid_amplitudes(vessel, p) for p in prepared]
    return gains, dt, loops, grids


def mean_abs_of_random_phase_sum(r, n_u=1001):
    """E|X| [unit of r] of X = sum_k r_k cos(phi_k), the phases independent and uniform
    (the sea's synthesis with deterministic amplitudes): (2/pi) int_0^inf (1 - prod_k
    J0(r_k u)) / u^2 du, the characteristic function of X being prod_k J0(r_k u). For
    many comparable components it tends to the Gaussian sqrt(2/pi) sigma,
    sigma^2 = sum r_k^2 / 2; for few it is larger (the sum is platykurtic: excess
    kurtosis -1.5 sum r^4 / (sum r^2)^2).

    Parameters
    ----------
    r : array_like (n_components,)
        The components' amplitudes (>= 0).
    n_u : int
        Points of the integral over u in [0, 12 / sigma] (1001: within 1e-8 of 16 001
        on 560 and on 8 components; the product is below 1e-31
        of its start there for a Gaussian; the tail adds 1 / u_max).

    Returns
    -------
    float
    """
    from scipy.special import j0

    r = np.abs(np.asarray(r, dtype=float))
    sigma = math.sqrt(0.5 * np.sum(r * r))
    if sigma == 0.0:
        return 0.0
    u_max = 12.0 / sigma
    u = np.linspace(0.0, u_max, int(n_u))[1:]
    logp = np.zeros_like(u)
    sign = np.ones_like(u)
    r = r[r > 1e-6 * sigma]
    for i in range(0, len(r), 256):        # [components, u] in blocks
        v = j0(np.outer(r[i:i + 256], u))
        sign *= np.prod(np.sign(v), axis=0)
        logp += np.sum(np.log(np.maximum(np.abs(v), 1e-300)), axis=0)
    f = (1.0 - sign * np.exp(logp)) / (u * u)
    f0 = 0.5 * sigma * sigma      # (1 - phi(u)) / u^2 -> sum r^2 / 4 as u -> 0
    integral = np.trapezoid(np.concatenate([[f0], f]), np.concatenate([[0.0], u]))
    return float(2.0 / math.pi * (integral + 1.0 / u_max))


def frequency_domain(layout, prepared, gains, vessel, mean_abs="exact"):
    """L_fd: the linear loop's statistics from its frequency response on each condition's
    own frequency grid (mean squares the sum of |response x amplitude|^2 / 2; mean
    |WVA| the expectation over the sea's phases, :func:`mean_abs_of_random_phase_sum`,
    or with ``mean_abs="gaussian"`` sqrt(2/pi) rms, biased by O(1 / the components)).
    Parameters as :func:`time_domain`, and ``vessel`` (to prepare a legacy sea's whole
    period without its fade-in). The loop's response is computed once per candidate
    and grid and reused over the seas on that grid.

    Returns
    -------
    LinearStatistics
        (n_candidates, n_conditions) per statistic.
    """
    if mean_abs not in ("exact", "gaussian"):
        raise ValueError(f"frequency_domain: mean_abs {mean_abs!r}: choose exact or gaussian")
    gains, dt, responses = _each_response(layout, prepared, gains, vessel)
    nc, nk = len(gains), len(prepared)
    ms, rate, names = {}, {}, None
    mabs = np.zeros((nc, nk))
    exact = {}
    for ic, ik, p, key, _, _, lam, names, y in responses:
        p2 = 0.5 * np.abs(y) ** 2
        for j, nm in enumerate(names):
            ms.setdefault(nm, np.zeros((nc, nk)))[ic, ik] = p2[:, j].sum()
        for t in _angle_tags(names):
            ya = y[:, names.index(f"{t}_angle_rad")] * (lam - 1.0)
            rate.setdefault(t, np.zeros((nc, nk)))[ic, ik] = 0.5 * np.sum(np.abs(ya) ** 2)
        if "wva_ms2" in names:
            r = np.abs(y[:, names.index("wva_ms2")])
            if mean_abs == "gaussian":
                mabs[ic, ik] = math.sqrt(2.0 / math.pi) * math.sqrt(0.5 * np.sum(r * r))
                continue
            # the amplitudes are the same on every sea of one grid (only the phases
            # differ): the expectation is computed once per candidate and grid
            seen = exact.get(key)
            if seen is None or np.max(np.abs(r - seen[0])) > 1e-9 * r.max():
                seen = exact[key] = (r, mean_abs_of_random_phase_sum(r))
            mabs[ic, ik] = seen[1]
    return LinearStatistics(_statistics(ms, mabs, names, rate, dt))


def steady_state_time_domain(layout, prepared, gains, vessel):
    """L_td without stepping: the linear loop's steady-state record, synthesised from its
    response on the sea's grid by an inverse FFT (the sea is periodic on that grid, so
    the steady state is exact), with the record's statistics taken from it. It leaves
    out only the transient's remainder in the record (the start from rest and the
    fade-in, decayed by the end of the transient: its statistics differ from
    :func:`time_domain`'s by at most 3e-5 relative after the default settings' 25 s of
    transient, 1e-12 after the legacy 100 s, bench/bench_control_variate.py), at the
    cost of a few FFTs per candidate and sea instead of a step-by-step run. Parameters and returns as
    :func:`frequency_domain`."""
    gains, dt, responses = _each_response(layout, prepared, gains, vessel)
    nc, nk = len(gains), len(prepared)
    ms, rate, mean_abs, names = {}, {}, np.zeros((nc, nk)), None
    for ic, ik, p, _, bins, n, _, names, y in responses:
        spec = np.zeros((n // 2 + 1, y.shape[1]), dtype=complex)
        spec[bins] = y * (n / 2.0)
        series = np.fft.irfft(spec, n=n, axis=0)        # one period, from its start
        start = 0 if n == p.n_record else p.n_transient  # the record within it
        rec = series[start:start + p.n_record]
        for j, nm in enumerate(names):
            ms.setdefault(nm, np.zeros((nc, nk)))[ic, ik] = np.mean(rec[:, j] ** 2)
        if "wva_ms2" in names:
            mean_abs[ic, ik] = np.mean(np.abs(rec[:, names.index("wva_ms2")]))
        for t in _angle_tags(names):
            a = series[:, names.index(f"{t}_angle_rad")]
            step = (np.roll(a, -1) - a)[start:start + p.n_record]   # k -> k+1
            rate.setdefault(t, np.zeros((nc, nk)))[ic, ik] = np.mean(step ** 2)
    return LinearStatistics(_statistics(ms, mean_abs, names, rate, dt))


def corrected(y, l_td, l_fd, beta=1.0):
    """The control-variate estimate.

    Parameters
    ----------
    y, l_td, l_fd : array_like
        The kernel's statistic, the linear loop's in the time domain and its
        expectation (any matching shapes, one unit).
    beta : float or array_like
        The correction's weight (1: unbiased).

    Returns
    -------
    numpy.ndarray
        Y_cv = Y - beta (L_td - L_fd), elementwise.
    """
    return np.asarray(y, dtype=float) - beta * (np.asarray(l_td) - np.asarray(l_fd))


def optimal_beta(y, l_td, axis=-1):
    """The variance-minimising weight estimated from the sample.

    Parameters
    ----------
    y, l_td : array_like
        The kernel's statistic and the linear loop's time-domain one, realisations
        along ``axis``.
    axis : int
        The realisations' axis.

    Returns
    -------
    numpy.ndarray
        beta = cov(Y, L_td) / var(L_td); used in place of 1 it makes Y_cv biased by
        O(1/n) (n the realisations).
    """
    y = np.asarray(y, dtype=float)
    x = np.asarray(l_td, dtype=float)
    yc = y - y.mean(axis=axis, keepdims=True)
    xc = x - x.mean(axis=axis, keepdims=True)
    return (yc * xc).sum(axis=axis) / np.maximum((xc * xc).sum(axis=axis), 1e-300)


@dataclasses.dataclass(frozen=True)
class ControlVariate:
    """For each statistic ``name``: ``y[name]`` (the kernel's), ``l_td[name]``,
    ``l_fd[name]`` and ``y_cv[name]`` (beta = 1), each (n_candidates, n_conditions)."""

    y: dict
    l_td: dict
    l_fd: dict
    y_cv: dict

    @property
    def names(self):
        """The statistics corrected, sorted."""
        return tuple(sorted(self.y_cv))


def control_variate(simulator, gains, result=None, method="step"):
    """The control variate of a batch simulator's candidates on its own conditions.

    Parameters
    ----------
    simulator : optiride.simulate.BatchSimulator
        Its layout, vessel and prepared seas (a problem's is ``problem.simulator``).
    gains : array_like (n_candidates, n_gains)
        Natural units (the layout's gains).
    result : optiride.simulate.BatchResult, optional
        The kernel's full-metric result for ``gains`` on ``simulator`` (default:
        simulated here).
    method : {"step", "fft"}
        L_td by stepping the loop's difference equations over the transient and the
        record (:func:`time_domain`) or from its steady state on the sea's grid
        (:func:`steady_state_time_domain`, without the transient's remainder).

    Returns
    -------
    ControlVariate
        The statistics both the kernel's result and the linear loop give.
    """
    gains = np.atleast_2d(np.asarray(gains, dtype=float))
    if result is None:
        result = simulator.run(gains)
    layout, prepared = simulator.layout, simulator.prepared
    if method == "step":
        td = time_domain(layout, prepared, gains)
    elif method == "fft":
        td = steady_state_time_domain(layout, prepared, gains, simulator.vessel)
    else:
        raise ValueError(f"control_variate: method {method!r}: choose step or fft")
    fd = frequency_domain(layout, prepared, gains, simulator.vessel)
    y, lt, lf, cv = {}, {}, {}, {}
    for nm in td.values:
        if nm in result.metrics and nm in fd.values:
            y[nm] = np.asarray(result.metrics[nm], dtype=float)
            lt[nm], lf[nm] = td[nm], fd[nm]
            cv[nm] = corrected(y[nm], lt[nm], lf[nm])
    return ControlVariate(y, lt, lf, cv)
