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
phases) up to the transient's remainder; for mean |a| (Gaussian, sqrt(2/pi) rms), the
mean frequency and MSI (non-linear functions of those) up to O(1 / number of
components). ``optimal_beta`` estimates the variance-minimising beta from the sample:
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
    """(omega_e [n_f], complex force amplitudes [n_f, m]) of a condition's sea on its own
    frequency grid: f(t) = Re sum_k F_k exp(j omega_k t), read off one period of the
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
    keep = np.abs(amp).max(axis=1) > 0
    keep[0] = False
    if n % 2 == 0:
        keep[-1] = False
    return w[keep], amp[keep]


def frequency_domain(layout, prepared, gains, vessel):
    """L_fd: the linear loop's statistics from its frequency response on each condition's
    own frequency grid (mean squares the sum of |response x amplitude|^2 / 2; mean |WVA|
    sqrt(2/pi) rms, Gaussian). Parameters as :func:`time_domain`, and ``vessel`` (to
    prepare a legacy sea's whole period without its fade-in).

    Returns
    -------
    LinearStatistics
        (n_candidates, n_conditions) per statistic.
    """
    gains = np.atleast_2d(np.asarray(gains, dtype=float))
    dt = prepared[0].dt
    loops = _loops(layout, [p.speed for p in prepared], gains, dt)
    grids = [_grid_amplitudes(vessel, p) for p in prepared]
    nc, nk = len(gains), len(prepared)
    ms, rate, names = {}, {}, None
    for ic in range(nc):
        for ik, p in enumerate(prepared):
            lp = loops[p.speed][ic]
            c, d, names = _rows(layout, lp)
            w, amp = grids[ik]
            lam = np.exp(1j * w * dt)
            half = np.exp(1j * w * dt / 2)[:, None, None]
            b = lp.b_out + lp.b_mid * half
            nn = lp.a.shape[0]
            x = np.linalg.solve(lam[:, None, None] * np.eye(nn) - lp.a, b)   # [f, n, m]
            xa = np.einsum("fnm,fm->fn", x, amp)
            y = xa @ c.T + amp @ d.T                                          # [f, out]
            p2 = 0.5 * np.abs(y) ** 2
            for j, nm in enumerate(names):
                ms.setdefault(nm, np.zeros((nc, nk)))[ic, ik] = p2[:, j].sum()
            for t in _angle_tags(names):
                ya = y[:, names.index(f"{t}_angle_rad")] * (lam - 1.0)
                rate.setdefault(t, np.zeros((nc, nk)))[ic, ik] = 0.5 * np.sum(np.abs(ya) ** 2)
    mean_abs = math.sqrt(2.0 / math.pi) * np.sqrt(ms["wva_ms2"]) if "wva_ms2" in ms else None
    return LinearStatistics(_statistics(ms, mean_abs, names, rate, dt))


def corrected(y, l_td, l_fd, beta=1.0):
    """Y_cv = Y - beta (L_td - L_fd), elementwise (any matching shapes)."""
    return np.asarray(y, dtype=float) - beta * (np.asarray(l_td) - np.asarray(l_fd))


def optimal_beta(y, l_td, axis=-1):
    """The variance-minimising beta = cov(Y, L_td) / var(L_td) estimated over ``axis``
    (the realisations). Used in place of 1 it makes Y_cv biased by O(1/n)."""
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


def control_variate(simulator, gains, result=None):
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

    Returns
    -------
    ControlVariate
        The statistics both the kernel's result and the linear loop give.
    """
    gains = np.atleast_2d(np.asarray(gains, dtype=float))
    if result is None:
        result = simulator.run(gains)
    layout, prepared = simulator.layout, simulator.prepared
    td = time_domain(layout, prepared, gains)
    fd = frequency_domain(layout, prepared, gains, simulator.vessel)
    y, lt, lf, cv = {}, {}, {}, {}
    for nm in td.values:
        if nm in result.metrics and nm in fd.values:
            y[nm] = np.asarray(result.metrics[nm], dtype=float)
            lt[nm], lf[nm] = td[nm], fd[nm]
            cv[nm] = corrected(y[nm], lt[nm], lf[nm])
    return ControlVariate(y, lt, lf, cv)
