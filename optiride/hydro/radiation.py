"""A state-space radiation model: strip theory's frequency-dependent added mass and
damping in the time domain, fitted over the band of encounter frequencies a sea excites.

Cummins' equation with forward speed, for the DOFs q of a model (SI units):

    (M + A_inf) q'' + B_inf q' + mu + C q = F,   mu = K(s) q',

so that at every frequency w the impedance -w^2 (M + A_inf) + i w B_inf + i w K(i w) + C
is strip theory's -w^2 (M + A(w)) + i w B(w) + C. Each element's radiation impedance
Z(i w) = B(w) + i w A(w) [N s/m, N s, N m s] is fitted over the band by a rational
function of relative degree -1, N(s)/D(s) with deg N = deg D + 1, which polynomial
division splits into A_inf s + B_inf + K(s), K strictly proper: A_inf and B_inf come
out of the fit (with STF's speed terms B_inf holds e.g. U A33 in B35, A_inf has no
1/w^2 term) and need no coefficients computed at infinite frequency. The fit is Levy's
linear least squares iterated with Sanathanan and Koerner's weights 1 / |D_prev|
(frequencies scaled by the band's top), unstable poles reflected into the left
half-plane and the numerator refitted to them; the lowest order from 2 up whose
largest error over the band is below ``tol`` of the element's largest |Z| is kept. Each
K is realised in controllable canonical form, z' = A_r z + B_r q', mu = C_r z (the
frequency-domain identification of Perez & Fossen 2009, "A Matlab toolbox for
parametric identification of radiation-force models of ships and offshore
structures", Modeling, Identification and Control 30(1); here with STF's speed terms,
which grow as 1/w^2 at low frequency and are only asked of the fit within the band).

Outside the band, where a sea has no energy, the model's response is the rational
function's. The realised model is checked to be stable (:func:`state_space`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Default largest relative error of a fitted element over the band.
DEFAULT_TOL = 0.01
#: Orders tried for each element's rational fit.
ORDERS = (2, 3, 4, 5, 6)
#: Sanathanan-Koerner iterations.
SK_ITERATIONS = 12


@dataclass(frozen=True)
class RadiationFit:
    """The memory term of a model's DOFs: ``a``, ``b``, ``c`` (z' = a z + b q', mu = c z;
    [n_z, n_z], [n_z, n], [n, n_z]) fitted over ``omega`` [n_w] rad/s (the band), with
    ``orders`` [n, n] per element and ``errors`` [n, n] (largest error over the band
    relative to the element's largest |Z|, Z = B + i w A)."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    omega: np.ndarray
    orders: np.ndarray
    errors: np.ndarray

    def transfer(self, omega):
        """K(i w) [n_w, n, n] of the realised memory term at ``omega`` [rad/s]."""
        w = np.asarray(omega, float)
        n_z = self.a.shape[0]
        if n_z == 0:
            return np.zeros((w.size, self.c.shape[0], self.b.shape[1]), complex)
        eye = np.eye(n_z)
        out = [self.c @ np.linalg.solve(1j * x * eye - self.a, self.b) for x in w]
        return np.array(out)


def _levy(x, Z, order, den=None, weight=None):
    """Real coefficients (num [order + 2], den [order]; ascending powers, den monic with
    its leading 1 omitted) of N/D with deg N = order + 1, deg D = order, fitting Z at
    s = i x: Levy's linear least squares with rows weighted by ``weight`` (Sanathanan
    and Koerner: 1 / |D_prev(i x)|), or with the denominator ``den`` fixed."""
    s = 1j * x
    pw = s[:, None] ** np.arange(order + 2)[None, :]          # s^0 .. s^(order+1)
    wt = np.ones(x.size) if weight is None else weight
    if den is None:
        # N(s) - Z D(s) = 0, D = s^n + sum a_i s^i: unknowns b_0..b_{n+1}, a_0..a_{n-1}
        A = np.hstack([pw, -Z[:, None] * pw[:, :order]]) * wt[:, None]
        rhs = Z * pw[:, order] * wt
    else:
        D = pw[:, :order + 1] @ np.append(den, 1.0)
        A = pw / D[:, None] * wt[:, None]
        rhs = Z * wt
    M = np.vstack([A.real, A.imag])
    r = np.concatenate([rhs.real, rhs.imag])
    sol = np.linalg.lstsq(M, r, rcond=None)[0]
    if den is None:
        return sol[:order + 2], sol[order + 2:]
    return sol, den


def _rational(x, num, den):
    s = 1j * x
    return np.polyval(num[::-1], s) / np.polyval(np.append(den, 1.0)[::-1], s)


def fit_element(w, Z, tol=DEFAULT_TOL, orders=ORDERS):
    """Fit of one element's radiation impedance Z(i w) = B(w) + i w A(w) [n_w] complex
    over w [n_w] rad/s by A_inf s + B_inf + K(s), K = R/D strictly proper with stable
    poles: the lowest order from ``orders`` whose largest error over the band, relative
    to max |Z|, is at most ``tol`` (else the best). Returns (a_inf, b_inf, r, den,
    order, error): r [order] and den [order] in s / max(w), ascending, den monic (its
    leading 1 omitted); an element that is zero gets order 0."""
    scale = float(np.max(np.abs(Z)))
    if scale == 0.0 or not np.isfinite(scale):
        return 0.0, 0.0, np.zeros(0), np.zeros(0), 0, 0.0
    top = float(np.max(w))
    x = w / top
    z = Z / scale
    best = None
    for order in orders:
        weight = None
        for _ in range(SK_ITERATIONS):
            num, den = _levy(x, z, order, weight=weight)
            weight = 1.0 / np.maximum(np.abs(np.polyval(np.append(den, 1.0)[::-1], 1j * x)),
                                      1e-12)
        poles = np.roots(np.append(den, 1.0)[::-1])
        if np.any(poles.real >= 0):       # reflected, and the numerator fitted again
            poles = np.where(poles.real >= 0, -np.abs(poles.real) - 1e-9 + 1j * poles.imag,
                             poles)
            den = np.real(np.poly(poles))[::-1][:-1]
            num, den = _levy(x, z, order, den=den)
        err = float(np.max(np.abs(_rational(x, num, den) - z)))
        if best is None or err < best[1]:
            best = (order, err, num, den)
        if err <= tol:
            break
    order, err, num, den = best
    # N / D = q1 s + q0 + R / D (polynomial division, descending powers in numpy)
    q, r = np.polydiv(num[::-1], np.append(den, 1.0)[::-1])
    q = np.pad(q, (2 - q.size, 0)) if q.size < 2 else q
    r = np.pad(r, (order - r.size, 0)) if r.size < order else r[-order:]
    a_inf = q[0] * scale / top                # q1 s' = q1 s / top
    b_inf = q[1] * scale
    return a_inf, b_inf, r[::-1] * scale, den, order, err


def _canonical(num, den, top):
    """Controllable canonical realisation (a, b, c) in physical time of N/D given in
    s / top (ascending coefficients, den monic)."""
    n = den.size
    a = np.zeros((n, n))
    a[:-1, 1:] = np.eye(n - 1)
    a[-1, :] = -den
    b = np.zeros((n, 1))
    b[-1, 0] = 1.0
    c = num[None, :]
    return top * a, top * b, c


def fit_radiation(omega, added_mass, damping, tol=DEFAULT_TOL, orders=ORDERS):
    """The radiation model over the band ``omega`` [n_w] rad/s (encounter frequencies,
    increasing) from strip theory's ``added_mass``, ``damping`` [n_w, n, n]: each
    element's impedance B + i w A fitted by A_inf s + B_inf + K(s) (:func:`fit_element`).
    Returns (A_inf, B_inf [n, n], RadiationFit)."""
    w = np.asarray(omega, float)
    if w.ndim != 1 or w.size < 8 or np.any(np.diff(w) <= 0) or w[0] <= 0:
        raise ValueError("omega: at least 8 increasing positive encounter frequencies")
    A = np.asarray(added_mass, float)
    B = np.asarray(damping, float)
    Z = B + 1j * w[:, None, None] * A
    n = A.shape[1]
    top = float(w[-1])
    a_inf, b_inf = np.zeros((n, n)), np.zeros((n, n))
    blocks_a, cols_b, rows_c = [], [], []
    orders_ = np.zeros((n, n), int)
    errors = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            ai, bi, num, den, order, err = fit_element(w, Z[:, i, j], tol, orders)
            a_inf[i, j], b_inf[i, j] = ai, bi
            orders_[i, j], errors[i, j] = order, err
            if order == 0:
                continue
            a, b, c = _canonical(num, den, top)
            blocks_a.append(a)
            bj = np.zeros((order, n))
            bj[:, j] = b[:, 0]
            cols_b.append(bj)
            ci = np.zeros((n, order))
            ci[i, :] = c[0]
            rows_c.append(ci)
    n_z = sum(x.shape[0] for x in blocks_a)
    a_r = np.zeros((n_z, n_z))
    pos = 0
    for blk in blocks_a:
        m = blk.shape[0]
        a_r[pos:pos + m, pos:pos + m] = blk
        pos += m
    b_r = np.vstack(cols_b) if cols_b else np.zeros((0, n))
    c_r = np.hstack(rows_c) if rows_c else np.zeros((n, 0))
    return a_inf, b_inf, RadiationFit(a_r, b_r, c_r, w, orders_, errors)


def state_space(mass, a_inf, b_inf, stiffness, fit):
    """(A, B, C, D) of x = [q, q', z]: the Cummins model with the fitted memory term,
    input the exciting force F [n], output q; a ValueError if it is unstable (a pole
    at 0 of a DOF without restoring, sway, is allowed)."""
    n = mass.shape[0]
    n_z = fit.a.shape[0]
    Minv = np.linalg.inv(mass + a_inf)
    A = np.zeros((2 * n + n_z, 2 * n + n_z))
    A[:n, n:2 * n] = np.eye(n)
    A[n:2 * n, :n] = -Minv @ stiffness
    A[n:2 * n, n:2 * n] = -Minv @ b_inf
    A[n:2 * n, 2 * n:] = -Minv @ fit.c
    A[2 * n:, n:2 * n] = fit.b
    A[2 * n:, 2 * n:] = fit.a
    B = np.zeros((2 * n + n_z, n))
    B[n:2 * n] = Minv
    C = np.zeros((n, 2 * n + n_z))
    C[:, :n] = np.eye(n)
    eig = np.linalg.eigvals(A)
    # a DOF without restoring (sway) has a pole at 0: marginal, not unstable
    if np.any(eig.real > 1e-9 * max(1.0, float(np.abs(eig).max()))):
        raise ValueError(f"radiation fit: the fitted model is unstable (largest real part "
                         f"of its poles {eig.real.max():.3g} 1/s): use the frozen model "
                         f"(radiation='frozen') or another wave-frequency grid")
    return A, B, C, np.zeros((n, n))


def impedance(omega, mass, a_inf, b_inf, stiffness, fit):
    """The fitted model's impedance [n_w, n, n] at ``omega`` [rad/s]:
    -w^2 (M + A_inf) + i w B_inf + i w K(i w) + C."""
    w = np.asarray(omega, float)[:, None, None]
    return (-w**2 * (mass + a_inf) + 1j * w * b_inf + 1j * w * fit.transfer(w[:, 0, 0])
            + stiffness)
