"""N-parameter conformal maps of ship sections (close-fit conformal mapping).

A section is the image of the quarter circle zeta = exp(i theta), theta in [0, pi/2]
(theta = 0 the waterline, pi/2 the keel) under

    z = M (zeta + sum_{n=1..N} a_{2n-1} zeta^-(2n-1)),

z = x + i y, x across the section, y positive *downwards* from the waterline (the
convention of :mod:`optiride.hydro.sections`), the rest of the section by symmetry about
the centreline. On the contour x = M (cos theta + sum a_m cos(m theta)) and
y = M (sin theta - sum a_m sin(m theta)), m = 2n - 1. Lewis forms are N = 2 (a1, a3).
This is the generalisation of Lewis forms used by Journee's SEAWAY (Journee & Adegeest,
TU Delft report 1370, 2003, s. 3.2) after von Kerczek & Tuck (1969, "The representation
of ship hulls by conformal mapping functions", J. Ship Res. 13); the coefficients are
fitted here by least squares to a section's offsets. Lengths in m, coefficients [-].

The map is one-to-one in the fluid (|zeta| >= 1) when dz/dzeta = 1 - sum m a_m
zeta^-(m+1) has no zero there: with w = zeta^2 that is the polynomial
w^N - sum_n (2n-1) a_{2n-1} w^(N-n), whose roots must lie inside |w| < ``UNIVALENT_R``
(the margin the Lewis forms use, :func:`optiride.hydro.sections._lewis_valid`).
"""

from __future__ import annotations

import numpy as np

from optiride.hydro.sections import lewis_coefficients

#: Largest |zeta|^2 of a zero of dz/dzeta accepted (as for the Lewis forms: 0.98).
UNIVALENT_R = 0.98
#: Terms of the map fitted to an offsets section by default (a1 .. a23). Fewer are used
#: where the fit with this many folds over (see :func:`fit_section_map`).
DEFAULT_TERMS = 12
#: Points the section contour is resampled to for the fit, and fitting iterations.
N_FIT_POINTS = 64
N_ITERATIONS = 20
#: Weights of the ridge sum (m M a_m)^2 against the sum of squared misfits [-] tried:
#: they damp the high-order coefficients the points do not determine.
RIDGES = (1e-4,)


def odd_powers(n_terms):
    """The powers m = 1, 3, ..., 2 N - 1 of the map's coefficients."""
    return 2 * np.arange(1, n_terms + 1) - 1


def map_contour(scale, coeffs, theta):
    """Contour points x [m] (across, >= 0) and y [m] (down) of the map at theta [rad]."""
    a = np.asarray(coeffs, float)
    m = odd_powers(a.size)
    th = np.asarray(theta, float)[..., None]
    x = scale * (np.cos(th[..., 0]) + np.sum(a * np.cos(m * th), axis=-1))
    y = scale * (np.sin(th[..., 0]) - np.sum(a * np.sin(m * th), axis=-1))
    return x, y


def map_area(scale, coeffs):
    """Area [m^2] of the whole section (both sides) enclosed by the map's contour and the
    waterline: (pi/2) M^2 (1 - sum m a_m^2) (Green's theorem on the quarter circle; for a
    Lewis form the familiar (pi/2) M^2 (1 - a1^2 - 3 a3^2))."""
    a = np.asarray(coeffs, float)
    return 0.5 * np.pi * scale**2 * (1.0 - np.sum(odd_powers(a.size) * a**2))


def is_univalent(coeffs, r_max=UNIVALENT_R):
    """True where the map with these coefficients is one-to-one for |zeta| >= 1."""
    a = np.asarray(coeffs, float)
    n = a.size
    poly = np.zeros(n + 1)
    poly[0] = 1.0
    poly[1:] = -odd_powers(n) * a              # w^N - sum (2n-1) a_{2n-1} w^(N-n)
    if not np.any(poly[1:]):
        return True
    roots = np.roots(poly)
    return bool(np.max(np.abs(roots)) < r_max)


def section_contour(waterlines, half_breadths, draught):
    """The wetted contour of one offsets station as a polyline from the waterline to the
    keel: x [m] half-breadth, y [m] depth below the waterline ``draught`` [m above the
    keel]. ``waterlines`` [m above the keel, increasing], ``half_breadths`` [m] at them.
    Between waterlines the contour is straight (so it reaches the centreline at the
    last dry waterline below the lowest wetted one); a section wet down to the lowest
    waterline closes there with a flat bottom to the centreline. Returns (x, y), or None
    for a station with nothing below the waterline."""
    wl = np.asarray(waterlines, float)
    hb = np.asarray(half_breadths, float)
    keep = wl <= draught + 1e-9
    wl, hb = wl[keep], hb[keep]
    if wl[-1] < draught - 1e-9:                # close at the waterline itself
        wl = np.append(wl, draught)
        hb = np.append(hb, hb[-1])
    wet = np.nonzero(hb > 1e-9)[0]
    if wet.size == 0:
        return None
    lo = max(wet[0] - 1, 0)     # from the last dry waterline: linear between waterlines
    x = hb[lo:][::-1]
    y = (draught - wl[lo:])[::-1]
    if x[-1] > 1e-9:                           # flat bottom to the centreline
        x = np.append(x, 0.0)
        y = np.append(y, y[-1])
    return x, y


def _polyline_area(x, y):
    """Area [m^2] between a half-section polyline (waterline to keel) and the
    centreline/waterline (shoelace formula, closed along x = 0 and y = 0)."""
    xc = np.concatenate([[0.0], x, [0.0]])
    yc = np.concatenate([[0.0], y, [y[-1]]])
    return 0.5 * np.sum(xc[:-1] * yc[1:] - xc[1:] * yc[:-1])


def _resample(x, y, n):
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    t = np.linspace(0.0, s[-1], n)
    return np.interp(t, s, x), np.interp(t, s, y), t / s[-1]


def _curve(scale, a, cos_m, sin_m, m, cos1, sin1):
    """x, y and their first two theta-derivatives of maps (scale [...], a [..., N]) from
    cos(m theta), sin(m theta) [..., P, N] and cos, sin(theta) [..., P]."""
    sc = scale[..., None]
    am, am2 = a * m, a * m * m
    x = sc * (cos1 + np.einsum("...pn,...n->...p", cos_m, a))
    y = sc * (sin1 - np.einsum("...pn,...n->...p", sin_m, a))
    x1 = sc * (-sin1 - np.einsum("...pn,...n->...p", sin_m, am))
    y1 = sc * (cos1 - np.einsum("...pn,...n->...p", cos_m, am))
    x2 = sc * (-cos1 - np.einsum("...pn,...n->...p", cos_m, am2))
    y2 = sc * (-sin1 + np.einsum("...pn,...n->...p", sin_m, am2))
    return x, y, x1, y1, x2, y2


def _lsq(theta, xs, ys, m, weight, ridge):
    """Weighted least squares for (M, M a_m), batched over leading axes; ``ridge``
    [..., N] per coefficient."""
    th = theta[..., None] * m
    ax = np.concatenate([np.cos(theta)[..., None], np.cos(th)], axis=-1)
    ay = np.concatenate([np.sin(theta)[..., None], -np.sin(th)], axis=-1)
    wx = ax * weight[:, None]
    wy = ay * weight[:, None]
    G = np.swapaxes(wx, -1, -2) @ wx + np.swapaxes(wy, -1, -2) @ wy
    r = (np.swapaxes(wx, -1, -2) @ (xs * weight)[..., None]
         + np.swapaxes(wy, -1, -2) @ (ys * weight)[..., None])[..., 0]
    n = m.size
    idx = np.arange(1, n + 1)
    G[..., idx, idx] += ridge * (m.astype(float) ** 2)
    c = np.linalg.solve(G, r[..., None])[..., 0]
    return c[..., 0], c[..., 1:] / c[..., :1]


def _fit_batch(xs, ys, frac, m, ridge):
    """Fits of maps with the powers ``m`` to contours xs, ys [B, P] (batched; ridge
    [B, N]). Returns scale [B], a [B, N], rms [B] (m)."""
    weight = np.ones(xs.shape[-1])
    weight[[0, -1]] = 20.0                     # beam and draught held (nearly) exactly
    theta = 0.5 * np.pi * frac
    grid = np.linspace(0.0, 0.5 * np.pi, 121)
    gcm, gsm = np.cos(np.outer(grid, m)), np.sin(np.outer(grid, m))
    gc1, gs1 = np.cos(grid), np.sin(grid)
    for _ in range(N_ITERATIONS):
        scale, a = _lsq(theta, xs, ys, m, weight, ridge)
        gx = scale[..., None] * (gc1 + a @ gcm.T)
        gy = scale[..., None] * (gs1 - a @ gsm.T)
        # nearest grid point: |g|^2 - 2 P.g (|P|^2 is the same for every g)
        cross = np.stack([xs, ys], axis=-1) @ np.stack([gx, gy], axis=-2)
        theta = grid[np.argmin((gx * gx + gy * gy)[..., None, :] - 2.0 * cross, axis=-1)]
        for _ in range(2):   # Newton on d/dtheta |z - P|^2 = 0 from the nearest grid point
            tm = theta[..., None] * m
            x, y, x1, y1, x2, y2 = _curve(scale, a, np.cos(tm), np.sin(tm), m,
                                          np.cos(theta), np.sin(theta))
            g = (x - xs) * x1 + (y - ys) * y1
            h = x1 * x1 + y1 * y1 + (x - xs) * x2 + (y - ys) * y2
            step = np.where(h > 0, -g / np.where(h > 0, h, 1.0), 0.0)
            theta = np.clip(theta + np.clip(step, -0.015, 0.015), 0.0, 0.5 * np.pi)
        theta = np.maximum.accumulate(theta, axis=-1)
        theta[..., 0], theta[..., -1] = 0.0, 0.5 * np.pi
    scale, a = _lsq(theta, xs, ys, m, weight, ridge)
    gx, gy = _map_contour_batch(scale, a, theta, m)
    rms = np.sqrt(np.mean((gx - xs) ** 2 + (gy - ys) ** 2, axis=-1))
    return scale, a, rms


def _map_contour_batch(scale, a, theta, m):
    """:func:`map_contour` batched: scale [B], a [B, N], theta [B, P] -> x, y [B, P]."""
    tm = theta[..., None] * m
    x = scale[..., None] * (np.cos(theta) + np.einsum("...pn,...n->...p", np.cos(tm), a))
    y = scale[..., None] * (np.sin(theta) - np.einsum("...pn,...n->...p", np.sin(tm), a))
    return x, y


def _rms_of_map(scale, a, xs, ys):
    """rms distance [m] of points from a map's contour (dense nearest-point search)."""
    grid = np.linspace(0.0, 0.5 * np.pi, 4001)
    gx, gy = map_contour(scale, a, grid)
    d = (gx[None, :] - xs[:, None]) ** 2 + (gy[None, :] - ys[:, None]) ** 2
    return float(np.sqrt(np.mean(d.min(axis=1))))


def fit_section_maps(contours, n_terms=DEFAULT_TERMS, lewis_fallback=True):
    """Fit N-term maps to section contours (a list of (x [m] half-breadths, y [m]
    depths) polylines from the waterline point (B/2, 0) to the keel point (0, T), as from
    :func:`section_contour`).

    Method: each contour is resampled to ``N_FIT_POINTS`` points equally spaced in arc
    length; alternately (i) M and M a_m are the linear least-squares fit of x and y at
    the points' current theta (waterline and keel points weighted 20:1, a ridge
    r sum (m M a_m)^2 against wiggles) and (ii) each point's theta moves to the nearest
    point of the fitted contour (grid search, two Newton steps, kept increasing),
    ``N_ITERATIONS`` times. This is done for every number of terms 1..N and ridge r in
    ``RIDGES``; of the fits that are one-to-one in the fluid (:func:`is_univalent`) and
    the section's Lewis form (its beam, draught and area, :func:`lewis_coefficients`:
    always one-to-one) the one with the smallest rms distance of the points from its
    contour is kept (the Lewis form wins for sections no map fits better, such as a
    thin skeg under a wide counter; ``lewis_fallback=False`` leaves it out).

    Returns scale M [S] (m), coefficients [S, N] (a_1 .. a_{2N-1}, zero beyond the
    terms kept), rms [S] (m) and terms [S] (the number kept)."""
    ns = len(contours)
    pts = []
    for x, y in contours:
        x = np.asarray(x, float)
        y = np.asarray(y, float)
        if x.size < 2 or x[0] <= 0 or np.max(y) <= 0:
            raise ValueError("section contour: needs a waterline half-breadth > 0 and "
                             "a draught > 0")
        pts.append(_resample(x, y, N_FIT_POINTS))
    xs = np.stack([p[0] for p in pts])
    ys = np.stack([p[1] for p in pts])
    frac = np.stack([p[2] for p in pts])
    m = odd_powers(n_terms)
    # the Lewis form of the same beam, draught and area (sigma moved into the Lewis
    # range where needed, as for a hull of Lewis sections) is the fallback candidate
    best = (np.zeros(ns), np.zeros((ns, n_terms)), np.zeros(ns), np.full(ns, 2))
    for i, (x, y) in enumerate(contours):
        x = np.asarray(x, float)
        y = np.asarray(y, float)
        beam, draught = 2.0 * x[0], float(np.max(y))
        area = 2.0 * abs(_polyline_area(x, y))
        lm, l1, l3, _ = lewis_coefficients(beam, draught, area / (beam * draught))
        best[0][i] = float(lm)
        if lewis_fallback and n_terms >= 2:
            best[1][i, :2] = (float(l1), float(l3))
            best[2][i] = _rms_of_map(float(lm), [float(l1), float(l3)], xs[i], ys[i])
        else:
            best[2][i] = np.inf
    for r in RIDGES:
        for n in range(1, n_terms + 1):
            ridge = np.where(np.arange(n_terms) < n, r, 1e12)
            ridge = np.broadcast_to(ridge, (ns, n_terms))
            scale, a, rms = _fit_batch(xs, ys, frac, m, ridge)
            a = np.where(np.arange(n_terms) < n, a, 0.0)
            for i in range(ns):
                if scale[i] > 0 and rms[i] < best[2][i] and is_univalent(a[i, :n]):
                    best[0][i], best[1][i] = scale[i], a[i]
                    best[2][i], best[3][i] = rms[i], n
    if np.any(~np.isfinite(best[2])):
        raise ValueError("section contour: no one-to-one conformal map fits it")
    return best


def fit_section_map(x, y, n_terms=DEFAULT_TERMS):
    """:func:`fit_section_maps` for one contour: (M [m], a_1.. [-] of the terms kept,
    rms [m])."""
    scale, a, rms, n = fit_section_maps([(x, y)], n_terms)
    return float(scale[0]), a[0, :n[0]], float(rms[0])
