"""Two-dimensional hydrodynamics of ship sections: Lewis forms and the Ursell-Tasai
multipole method.

A Lewis section is the image of the unit circle under the conformal map
``z = M (zeta + a1 / zeta + a3 / zeta^3)`` (Lewis 1929), with z = x + i y, x across the
section, y positive *downwards* from the waterline; it has the section's beam B,
draught T and area coefficient sigma = A / (B T). The radiation potential for a section
oscillating with unit velocity (heave, sway or roll about the waterline point on the
centreline) is the Ursell (1949) / Tasai (1959) expansion: a pulsating wave source (heave)
or a wave dipole (sway, roll) at the origin plus multipoles that satisfy the linear free
surface condition ``phi_y + K phi = 0`` (K = omega^2 / g) exactly on the mapped free
surface; their coefficients are fitted by least squares to the body condition
``d phi / dn = n_j`` at Gauss points of the contour. The same method, in the stream-function
form, is described in Journee & Adegeest (TU Delft report 1370, 2003), s. 4.

Time convention: complex amplitudes multiply exp(i omega t). Normal n points out of the
body into the fluid. Generalised normals: n_2 = n_x (sway, to port), n_3 = -n_y (heave,
up), n_4 = x n_3 - y_up n_2 with y_up = -y (roll about the waterline point, starboard
down positive). Added mass and damping per unit length:
``a_jk = -rho Re int phi_k n_j ds``, ``b_jk = rho omega Im int phi_k n_j ds``
(from the force ``i omega rho int phi_k n_j ds = -(i omega a_jk + b_jk)``).
Units: a in kg/m (kg for roll-sway, kg m for roll), b in kg/(m s) likewise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.special import exp1

#: Number of multipoles of each symmetry in the expansion: 16 keeps the damping of Lewis
#: forms of B/T 1-8 within 1e-3 of the radiated wave energy (10 is 5 % off at B/T 8).
N_MULTIPOLES = 16
#: Gauss points on each half of the contour.
N_POINTS = 32
#: Gauss points on each half of a mapped (N-term) section and multipoles of each
#: symmetry for it: its contour carries finer detail (a bilge corner, a bulb's neck) than
#: a Lewis form's. With 64 and 24 the high-frequency heave added mass of a 10-term fit to
#: the rectangle B/T = 2 is within 0.4 % of the square's (DNV-RP-H103 Table A-1), with
#: 32 and 16 within 1.2 % (tests/test_hydro_conformal.py).
N_POINTS_MAPPED = 64
N_MULTIPOLES_MAPPED = 24


def lewis_coefficients(beam, draught, sigma):
    """Lewis map coefficients (M [m], a1, a3, sigma_used) of sections of beam B [m],
    draught T [m] and area coefficient sigma = A/(B T) [-] (arrays broadcast).

    Standard closed form (Journee & Adegeest 2003, s. 3.1): H0 = B / (2T),
    c1 = 3 + 4 sigma/pi + (1 - 4 sigma/pi) ((H0-1)/(H0+1))^2,
    a3 = (-c1 + 3 + sqrt(9 - 2 c1)) / c1, a1 = (1 + a3)(H0 - 1)/(H0 + 1),
    M = B / (2 (1 + a1 + a3)). Where (B/T, sigma) has no valid Lewis form (the map folds
    over), sigma is moved towards pi/4 (an ellipse, always valid) by bisection until it
    is; ``sigma_used`` says where that happened.
    """
    beam, draught, sigma = np.broadcast_arrays(np.asarray(beam, float),
                                               np.asarray(draught, float),
                                               np.asarray(sigma, float))
    h0 = beam / (2.0 * draught)
    s_used = sigma.copy()
    a1, a3 = _lewis_a(h0, s_used)
    bad = ~_lewis_valid(a1, a3)
    if np.any(bad):
        lo = np.full(bad.sum(), np.pi / 4)       # valid end
        hi = sigma[bad].copy()                   # invalid end
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            ok = _lewis_valid(*_lewis_a(h0[bad], mid))
            lo = np.where(ok, mid, lo)
            hi = np.where(ok, hi, mid)
        s_used[bad] = lo
        a1, a3 = _lewis_a(h0, s_used)
    scale = beam / (2.0 * (1.0 + a1 + a3))
    return scale, a1, a3, s_used


def _lewis_a(h0, sigma):
    r = (h0 - 1.0) / (h0 + 1.0)
    c1 = 3.0 + 4.0 * sigma / np.pi + (1.0 - 4.0 * sigma / np.pi) * r**2
    a3 = (-c1 + 3.0 + np.sqrt(np.maximum(9.0 - 2.0 * c1, 0.0))) / c1
    a1 = (1.0 + a3) * r
    return a1, a3


def _lewis_valid(a1, a3):
    """True where the map is one-to-one in the fluid: its derivative
    1 - a1 zeta^-2 - 3 a3 zeta^-4 has no zero with |zeta| >= 1 (zeta^2 = (a1 +- sqrt(a1^2
    + 12 a3)) / 2 inside the unit circle)."""
    disc = np.sqrt(np.asarray(a1 * a1 + 12.0 * a3, complex))
    r = np.maximum(np.abs((a1 + disc) / 2.0), np.abs((a1 - disc) / 2.0))
    return r < 0.98


@dataclass(frozen=True)
class SectionSolution:
    """Radiation solution of sections at frequencies (arrays [n_sections, n_freq, ...]).

    ``added_mass[..., j, k]`` and ``damping[..., j, k]`` for j, k in (sway, heave, roll)
    = indices 0, 1, 2 (2-D, per unit length, roll about the waterline point on the
    centreline; units kg/m, kg, kg m and kg/(m s), kg/s, kg m/s). ``x``, ``y_up``
    [n_sections, n_pts] the full contour (starboard then port), ``weight`` [m] the
    quadrature weights ds, ``normal`` [n_sections, n_pts, 3] the generalised normals
    (n_2, n_3, n_4), ``potential`` [n_sections, n_freq, n_pts, 3] the radiation
    potentials per unit velocity [m^2/s per m/s, m^3/s per rad/s] on the contour,
    ``wave_amplitude_ratio`` [n_sections, n_freq, 3] the far-field wave amplitude per
    motion amplitude (heave, sway: [-]; roll: [m/rad]) on each side.
    """

    added_mass: np.ndarray
    damping: np.ndarray
    x: np.ndarray
    y_up: np.ndarray
    weight: np.ndarray
    normal: np.ndarray
    potential: np.ndarray
    wave_amplitude_ratio: np.ndarray


def _pv_source(w, k):
    """PV int_0^inf exp(-kappa w)/(kappa - K) dkappa for Re w > 0 (w = y - i x, K = k):
    exp(-K w) (E1(-K w) + i pi sgn) with the sign that takes the principal value across
    E1's branch cut (checked against quadrature in the tests)."""
    z = -k * w
    sgn = np.where(z.imag >= 0.0, 1.0, -1.0)
    return _exp_e1(z) + 1j * np.pi * sgn * np.exp(z)


def _exp_e1(z):
    """exp(z) E1(z) for complex z, without overflow: scipy's E1 where |z| < 25, the
    asymptotic series sum (-1)^n n! / z^(n+1) (16 terms, relative error < 1e-9) beyond."""
    z = np.asarray(z, complex)
    out = np.empty_like(z)
    small = np.abs(z) < 25.0
    zs = z[small]
    out[small] = np.exp(zs) * exp1(zs)
    zl = z[~small]
    term = 1.0 / zl
    acc = term.copy()
    for n in range(1, 16):
        term = -term * n / zl
        acc += term
    out[~small] = acc
    return out


def _multipole_solution(scale, zeta, wq, z, dz, q_terms, omega, rho, g, n_multipoles):
    """The Ursell-Tasai solution on a mapped contour (the common part of
    :func:`solve_lewis_sections` and :func:`solve_mapped_sections`): ``zeta`` [1, P] the
    Gauss points on the unit circle's quarter, ``wq`` [P] their weights, ``z``, ``dz``
    [S, P] the map and its derivative there (units of M), ``q_terms(p, q)`` the map's
    multipole correction (Q_p, dQ_p/dzeta) [S, P] for order p (q = p - 1)."""
    ns, nf, n_points = scale.size, omega.size, zeta.shape[-1]
    nvec = dz * zeta
    nvec = nvec / np.abs(nvec)                               # n_x + i n_y (y down)
    ds = np.abs(dz) * wq[None, :]
    nx, ny = nvec.real, nvec.imag
    n2, n3 = nx, -ny
    xs, ys = z.real, z.imag
    n4 = xs * n3 - (-ys) * n2
    K = (omega[None, :] * omega[None, :] / g) * scale[:, None]   # [S, F] nondimensional
    Kb = K[:, :, None]
    zb = z[:, None, :]
    w = -1j * zb
    F = _pv_source(w, Kb)
    Fp = -1.0 / w - Kb * F
    Fpp = 1.0 / w**2 - Kb * Fp
    ewave = np.exp(1j * Kb * zb)
    nb = nvec[:, None, :]

    def dn(dW):  # normal derivative of Re W from dW/dz
        return (dW * nb).real

    # --- symmetric (heave): source + multipoles
    src_phi = F.real - 1j * np.pi * ewave.real
    src_dn = dn(-1j * Fp) - 1j * np.pi * dn(1j * Kb * ewave)
    dip_phi = (-1j * Fp).real - 1j * np.pi * (1j * Kb * ewave).real
    dip_dn = dn(-Fpp) - 1j * np.pi * dn(-Kb**2 * ewave)
    # Multipoles W = P(zeta) + i K Q(zeta): P, Q depend on the section only, so the
    # frequency enters the basis linearly (phi = Re P + K Re(iQ), likewise d/dn).
    fam = {}
    for kind, first in (("sym", 2), ("anti", 3)):
        cols = []
        for m in range(n_multipoles):
            p = first + 2 * m
            q = p - 1
            P = zeta**-p
            Pz = -p * zeta**-(p + 1)
            Q, Qz = q_terms(p, q)
            cols.append((P.real + 0 * Q.real, (1j * Q).real, ((Pz / dz) * nvec).real,
                         ((1j * Qz / dz) * nvec).real))
        fam[kind] = [np.stack([c[i] for c in cols], axis=-1) for i in range(4)]  # [S, P, J]

    sq = np.sqrt(ds)                                          # [S, P]
    out_pot = np.zeros((ns, nf, n_points, 3), complex)
    coef0 = np.zeros((ns, nf, 3), complex)
    Kq = K[:, :, None, None]
    for kind, c_phi, c_dn, modes in (("sym", src_phi, src_dn, (1,)),
                                     ("anti", dip_phi, dip_dn, (0, 2))):
        Pp, Qp, Pd, Qd = fam[kind]
        D = Pd * sq[..., None]                                # [S, P, J] real
        E = Qd * sq[..., None]
        c = c_dn * sq[:, None, :]                             # [S, F, P] complex
        r = np.stack([(n2, n3, n4)[j] for j in modes], axis=-1) * sq[..., None]  # [S, P, M]
        # normal equations of the weighted least squares, the multipole block
        # (D + K E)^T (D + K E) assembled from three frequency-independent Gram matrices
        G0 = np.einsum("spi,spj->sij", D, D)
        G1 = np.einsum("spi,spj->sij", D, E)
        G1 = G1 + np.swapaxes(G1, -1, -2)
        G2 = np.einsum("spi,spj->sij", E, E)
        J = D.shape[-1] + 1
        N = np.empty((ns, nf, J, J), complex)
        N[:, :, 1:, 1:] = G0[:, None] + Kq * G1[:, None] + Kq**2 * G2[:, None]
        cc = np.conj(c)
        cD = np.matmul(cc, D) + K[..., None] * np.matmul(cc, E)   # batched over sections
        N[:, :, 0, 1:] = cD
        N[:, :, 1:, 0] = np.conj(cD)
        N[:, :, 0, 0] = np.sum(np.abs(c) ** 2, axis=-1)
        R = np.empty((ns, nf, J, len(modes)), complex)
        R[:, :, 0] = np.matmul(cc, r)
        R[:, :, 1:] = (np.einsum("spj,spm->sjm", D, r)[:, None]
                       + Kq * np.einsum("spj,spm->sjm", E, r)[:, None])
        coef = np.linalg.solve(N, R)                          # [S, F, J, M]
        cm = coef[:, :, 1:]
        pot = (c_phi[..., None] * coef[:, :, None, 0, :]
               + np.matmul(Pp[:, None].astype(complex), cm)
               + K[:, :, None, None] * np.matmul(Qp[:, None].astype(complex), cm))
        for i, j in enumerate(modes):
            out_pot[..., j] = pot[..., i]
            coef0[..., j] = coef[..., 0, i]
    # dimensional: lengths x M; potential per unit velocity ~ M (translation), M^2 (roll)
    Mb = scale[:, None, None]
    dim = np.array([1.0, 1.0, 2.0])
    potential = out_pot * (Mb[..., None] ** dim)
    nrm = np.stack([n2, n3, n4 * 1.0], axis=-1)
    ndim = np.array([0.0, 0.0, 1.0])
    normal = nrm * scale[:, None, None] ** ndim
    dsd = ds * scale[:, None]
    integ = 2.0 * np.einsum("sfpk,spj,sp->sfjk", potential, normal, dsd)
    same = np.array([[1, 0, 1], [0, 1, 0], [1, 0, 1]], bool)  # symmetry classes
    integ = np.where(same, integ, 0.0)
    added = -rho * integ.real
    damp = rho * omega[None, :, None, None] * integ.imag
    # far field: the source's waves have potential amplitude pi |c0| (nondimensional),
    # the dipole's pi K |d0|; dimensional x M (translation) or M^2 (roll). Wave amplitude
    # per unit motion amplitude = omega^2 |phi| / g.
    Ms = scale[:, None]
    amp_phi = np.pi * np.abs(coef0) * Ms[..., None] ** dim
    amp_phi[..., 0] *= K
    amp_phi[..., 2] *= K
    ratio = amp_phi * (omega**2 / g)[None, :, None]
    # full contour: starboard (x<0) mirror then port; potentials mirrored by symmetry
    sign = np.array([-1.0, 1.0, -1.0])   # sway, roll antisymmetric; heave symmetric
    xfull = np.concatenate([-xs[:, ::-1], xs], axis=1) * scale[:, None]
    yfull = np.concatenate([-ys[:, ::-1], -ys], axis=1) * scale[:, None]
    wfull = np.concatenate([dsd[:, ::-1], dsd], axis=1)
    nfull = np.concatenate([normal[:, ::-1] * sign, normal], axis=1)
    pfull = np.concatenate([potential[:, :, ::-1] * sign, potential], axis=2)
    return SectionSolution(added, damp, xfull, yfull, wfull, nfull, pfull, ratio)


def solve_lewis_sections(beam, draught, sigma, omega, rho=1025.0, g=9.81,
                         n_multipoles=N_MULTIPOLES, n_points=N_POINTS):
    """Added mass, damping and potentials of Lewis sections [n_sections] at radian
    frequencies ``omega`` [n_freq] (rad/s, > 0). Beam and draught in m (> 0), sigma the
    area coefficient; rho [kg/m^3], g [m/s^2]. Returns a :class:`SectionSolution`."""
    beam = np.atleast_1d(np.asarray(beam, float))
    draught = np.atleast_1d(np.asarray(draught, float))
    sigma = np.atleast_1d(np.asarray(sigma, float))
    omega = np.atleast_1d(np.asarray(omega, float))
    if np.any(~np.isfinite(omega)) or np.any(omega <= 0):
        raise ValueError("omega: section frequencies must be finite and > 0 rad/s")
    if np.any(beam <= 0) or np.any(draught <= 0):
        raise ValueError("beam, draught: sections need positive beam and draught")
    scale, a1, a3, _ = lewis_coefficients(beam, draught, sigma)
    # Gauss points on the half contour phi in (0, pi/2): phi = 0 waterline, pi/2 keel.
    t, wq = np.polynomial.legendre.leggauss(n_points)
    phi = (t + 1.0) * np.pi / 4.0
    wq = wq * np.pi / 4.0
    zeta = np.exp(1j * phi)[None, :]                         # [1, P]
    A1, A3 = a1[:, None], a3[:, None]
    z = zeta + A1 / zeta + A3 / zeta**3                      # [S, P], in units of M
    dz = 1.0 - A1 / zeta**2 - 3.0 * A3 / zeta**4

    def q_terms(p, q):        # Tasai 1959: a1 and 3 a3
        Q = -zeta**-q / q + A1 * zeta**-(q + 2) / (q + 2) + 3 * A3 * zeta**-(q + 4) / (q + 4)
        Qz = zeta**-(q + 1) - A1 * zeta**-(q + 3) - 3 * A3 * zeta**-(q + 5)
        return Q, Qz

    return _multipole_solution(scale, zeta, wq, z, dz, q_terms, omega, rho, g, n_multipoles)


def solve_mapped_sections(scale, coeffs, omega, rho=1025.0, g=9.81,
                          n_multipoles=N_MULTIPOLES_MAPPED, n_points=N_POINTS_MAPPED):
    """Added mass, damping and potentials of sections given by N-parameter conformal
    maps z = M (zeta + sum_n a_{2n-1} zeta^-(2n-1)) (:mod:`optiride.hydro.conformal`):
    ``scale`` M [n_sections] (m, > 0), ``coeffs`` [n_sections, N] (a_1, a_3, ...), at
    radian frequencies ``omega`` [n_freq] (rad/s, > 0); rho [kg/m^3], g [m/s^2]. Returns
    a :class:`SectionSolution` (as :func:`solve_lewis_sections`, which is N = 2).

    The Ursell-Tasai multipoles on the general map (derivation). In units of M, with
    z'(zeta) = 1 - sum m a_m zeta^-(m+1) (m = 2n - 1), a multipole of order p (even p for
    the symmetric heave problem, odd p >= 3 for sway and roll) is the complex potential
    W_p = zeta^-p + i K Q_p(zeta) with dQ_p/dzeta = zeta^-p z'(zeta), i.e.
    Q_p = -zeta^-(p-1)/(p-1) + sum_m m a_m zeta^-(p+m)/(p+m) (decaying at infinity).
    On the free surface zeta is real (|zeta| > 1), z is real, and with y downward
    d(Re W)/dy = -Im(dW/dz) = -Im(W'(zeta)/z'(zeta)): the first term gives zero
    (zeta^-(p+1)/z' is real) and the second -K zeta^-p (i K Q'/z' = i K zeta^-p),
    while Re W = zeta^-p (Q real). So phi_y + K phi = 0 holds exactly for every p and
    every map: the Lewis multipoles (Tasai 1959, Q with a1 and 3 a3 only) are the case
    N = 2. The wave source, dipole and the least-squares body condition are those of
    the Lewis solver; the frequency again enters the basis linearly."""
    scale = np.atleast_1d(np.asarray(scale, float))
    coeffs = np.atleast_2d(np.asarray(coeffs, float))
    omega = np.atleast_1d(np.asarray(omega, float))
    if np.any(~np.isfinite(omega)) or np.any(omega <= 0):
        raise ValueError("omega: section frequencies must be finite and > 0 rad/s")
    if np.any(~np.isfinite(scale)) or np.any(scale <= 0):
        raise ValueError("scale: sections need a map scale M > 0")
    if coeffs.shape[0] != scale.size or not np.all(np.isfinite(coeffs)):
        raise ValueError(f"coeffs: need finite [{scale.size} sections, N] coefficients, "
                         f"got shape {coeffs.shape}")
    mpow = 2 * np.arange(1, coeffs.shape[1] + 1) - 1           # 1, 3, 5, ...
    # Gauss points on the half contour phi in (0, pi/2): phi = 0 waterline, pi/2 keel.
    t, wq = np.polynomial.legendre.leggauss(n_points)
    phi = (t + 1.0) * np.pi / 4.0
    wq = wq * np.pi / 4.0
    zeta = np.exp(1j * phi)[None, :]                         # [1, P]
    Am = coeffs[:, None, :]                                  # [S, 1, N]
    zp = zeta[..., None] ** -mpow                            # [1, P, N]
    z = zeta + np.sum(Am * zp, axis=-1)                      # [S, P], in units of M
    dz = 1.0 - np.sum(mpow * Am * zp / zeta[..., None], axis=-1)

    def q_terms(p, q):        # dQ/dzeta = zeta^-p z'(zeta) (see above)
        Q = -zeta**-q / q + np.sum(mpow * Am * zeta[..., None] ** -(p + mpow)
                                   / (p + mpow), axis=-1)
        return Q, zeta**-p * dz

    return _multipole_solution(scale, zeta, wq, z, dz, q_terms, omega, rho, g, n_multipoles)
