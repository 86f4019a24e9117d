"""The compiled closed-loop kernel: the loop of ``optiride.reference``, stepped over a
chunk of candidates at once.

Array layout (the contract of ``optiride.simulate``): ``gains[n_candidates, 7]``;
open-loop inputs over time ``[n_steps]`` (shared by all candidates: common random
numbers); outputs ``acc[n_candidates, N_ACC]`` (running sums over the scored record,
finalised into metrics by ``optiride.simulate``) and ``diverged[n_candidates]``.
Candidates are split into chunks of ``CHUNK``; chunks run in parallel (numba prange),
and inside a chunk the innermost loop runs over candidates, structure-of-arrays, so
that it vectorises. The arithmetic is that of ``optiride.actuators`` inlined; the
T-foil's arctan is Cephes' double-precision rational approximation (``_atan``), which
vectorises where libm's does not.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from .constants import G, P_ATM_KPA, P_VAPOUR_KPA, RHO_SEA
from .actuators import CAVITATION_SMOOTH_WIDTH
from .reference import DIVERGENCE_WVA

CHUNK = 64

# Accumulator columns.
A_ABS, A_SQ, A_JERK2, A_AW2 = 0, 1, 2, 3
A_TF = 4     # tf: ang, ang2, rate2, amp, rate, lift2, emerged, cav, cav_smooth, aoa, aoa2, maxabs
A_FL = 16    # fl: ang, ang2, rate2, amp, rate, lift2, emerged, cav, cav_smooth
N_ACC = 25
FOIL_FIELDS = ("present", "lift_gain", "x", "depth", "angle_min", "angle_max", "rate_max",
               "flow_terms", "sign", "cp0", "cp1", "cp2")
HIST_SIGNALS = ("wva_ms2", "weighted_wva_ms2", "heave_m", "pitch_rad", "tf_angle_rad",
                "tf_aoa_rad", "tf_lift_kn", "tf_submergence_m", "fl_angle_rad", "fl_lift_kn",
                "fl_submergence_m")

_P0, _P1, _P2, _P3, _P4 = (-8.750608600031904122785e-01, -1.615753718733365076637e01,
                           -7.500855792314704667340e01, -1.228866684490136173410e02,
                           -6.485021904942025371773e01)
_Q0, _Q1, _Q2, _Q3, _Q4 = (2.485846490142306297962e01, 1.650270098316988542046e02,
                           4.328810604912902668951e02, 4.853903996359136964868e02,
                           1.945506571482613964425e02)
_T3P8 = 2.41421356237309504880
_MOREBITS = 6.123233995736765886130e-17


@numba.njit(inline="always", cache=True)
def _atan(x):
    """arctan(x) [rad], Cephes atan.c (double precision, relative error ~1e-16)."""
    ax = abs(x)
    big = ax > _T3P8
    mid = (ax > 0.66) and not big
    y = 0.5 * math.pi if big else (0.25 * math.pi if mid else 0.0)
    more = _MOREBITS if big else (0.5 * _MOREBITS if mid else 0.0)
    t = -1.0 / (ax if big else 1.0) if big else ((ax - 1.0) / (ax + 1.0) if mid else ax)
    z = t * t
    p = (((_P0 * z + _P1) * z + _P2) * z + _P3) * z + _P4
    q = ((((z + _Q0) * z + _Q1) * z + _Q2) * z + _Q3) * z + _Q4
    r = y + (t * (z * p / q) + t + more)
    return r if x >= 0.0 else -r


@numba.njit(cache=True)
def atan_array(x):
    """Vector form of ``_atan`` (for tests)."""
    out = np.empty_like(x)
    for i in range(x.shape[0]):
        out[i] = _atan(x[i])
    return out


@numba.njit(parallel=True, cache=True)
def run_batch(gains, ad, bd, c_wva, d_wva, force_out, force_mid, eta_tf, eta_fl, foils,
              sick_ad, sick_bd, sick_c, sick_d, dt, speed, n_transient, tf_filter, tracking,
              acc_out, diverged_out, record, hist):
    """Simulate every candidate (see the module doc); ``foils[2, 12]`` rows T-foil,
    flaps with columns ``FOIL_FIELDS``. With ``record`` true, ``hist[n_signals, n_steps,
    n_candidates]`` receives the signals ``HIST_SIGNALS``."""
    n = gains.shape[0]
    n_steps = force_out.shape[0]
    ns = sick_ad.shape[0]
    n_chunks = (n + CHUNK - 1) // CHUNK
    sigma_num = P_ATM_KPA - P_VAPOUR_KPA
    rho_g = RHO_SEA * G
    q_dyn = 0.5 * RHO_SEA * speed * speed
    inv_w = 1.0 / CAVITATION_SMOOTH_WIDTH
    deg = 180.0 / math.pi
    inv_dt = 1.0 / dt
    inv_u = 1.0 / speed
    d_den = 1.0 / (tf_filter + dt)
    inv_tt = 1.0 / tracking
    tf_on = foils[0, 0] > 0.5
    fl_on = foils[1, 0] > 0.5
    tf_g, tf_x, tf_h0, tf_lo, tf_hi, tf_r = foils[0, 1], foils[0, 2], foils[0, 3], foils[0, 4], foils[0, 5], foils[0, 6] * dt
    tf_flow, tf_s, tf_c0, tf_c1, tf_c2 = foils[0, 7] > 0.5, foils[0, 8], foils[0, 9], foils[0, 10], foils[0, 11]
    fl_g, fl_x, fl_h0, fl_lo, fl_hi, fl_r = foils[1, 1], foils[1, 2], foils[1, 3], foils[1, 4], foils[1, 5], foils[1, 6] * dt
    fl_flow, fl_s, fl_c0, fl_c1, fl_c2 = foils[1, 7] > 0.5, foils[1, 8], foils[1, 9], foils[1, 10], foils[1, 11]
    tf_rtol = tf_r * (1.0 - 1e-9)
    fl_rtol = fl_r * (1.0 - 1e-9)
    eps = 1e-12
    for c in numba.prange(n_chunks):
        lo = c * CHUNK
        m = min(CHUNK, n - lo)
        x0 = np.zeros(m)
        x1 = np.zeros(m)
        x2 = np.zeros(m)
        x3 = np.zeros(m)
        z = np.zeros((ns, m))
        znew = np.zeros(ns)
        a_tf = np.zeros(m)
        a_fl = np.zeros(m)
        i_tf = np.zeros(m)
        i_fl = np.zeros(m)
        d_tf = np.zeros(m)
        d_fl = np.zeros(m)
        e_prev = np.zeros(m)
        dead = np.zeros(m, dtype=np.bool_)
        acc = np.zeros((N_ACC, m))
        g = gains[lo:lo + m]
        for j in range(m):
            a_tf[j] = min(max(0.0, tf_lo), tf_hi)
            a_fl[j] = min(max(g[j, 6], fl_lo), fl_hi)
        for k in range(n_steps):
            fo0 = force_out[k, 0]
            fo1 = force_out[k, 1]
            fm0 = force_mid[k, 0]
            fm1 = force_mid[k, 1]
            etf = eta_tf[k]
            efl = eta_fl[k]
            scored = k >= n_transient
            jerk_ok = k > n_transient
            for j in range(m):
                if dead[j]:
                    continue
                h3 = x0[j]
                v3 = x1[j]
                h5 = x2[j]
                v5 = x3[j]
                # --- T-foil: submergence, eq. 17 incidence, eq. 15 lift
                htf = tf_h0 + etf - (h3 - tf_x * h5)
                aoa_tf = a_tf[j]
                if tf_flow:
                    aoa_tf = aoa_tf - h5 - _atan((v3 - tf_x * v5) * inv_u)
                l_tf = tf_g * aoa_tf if (tf_on and htf > 0.0) else 0.0
                # --- flaps
                hfl = fl_h0 + efl - (h3 - fl_x * h5)
                aoa_fl = a_fl[j]
                if fl_flow:
                    aoa_fl = aoa_fl - h5 - _atan((v3 - fl_x * v5) * inv_u)
                l_fl = fl_g * aoa_fl if (fl_on and hfl > 0.0) else 0.0
                fa3 = l_tf + l_fl
                fa5 = -tf_x * l_tf - fl_x * l_fl
                wva = (c_wva[0] * h3 + c_wva[1] * v3 + c_wva[2] * h5 + c_wva[3] * v5
                       + d_wva[0] * (fo0 + fa3) + d_wva[1] * (fo1 + fa5))
                if not abs(wva) < DIVERGENCE_WVA:
                    dead[j] = True
                    continue
                # --- eq. 12 sickness filter
                aw = sick_d * wva
                for r in range(ns):
                    aw += sick_c[r] * z[r, j]
                for r in range(ns):
                    s = sick_bd[r] * wva
                    for q in range(ns):
                        s += sick_ad[r, q] * z[q, j]
                    znew[r] = s
                for r in range(ns):
                    z[r, j] = znew[r]
                # --- PIDs and actuators
                gj0 = g[j, 0]
                de = wva - e_prev[j]
                d_tf[j] = (tf_filter * d_tf[j] + g[j, 2] * de) * d_den
                cmd = tf_s * (g[j, 0] * wva + i_tf[j] + d_tf[j])
                old_tf = a_tf[j]
                stp = min(max(cmd - old_tf, -tf_r), tf_r)
                new_tf = min(max(old_tf + stp, tf_lo), tf_hi)
                i_tf[j] += dt * (g[j, 1] * wva + tf_s * (new_tf - cmd) * inv_tt)
                d_fl[j] = (tf_filter * d_fl[j] + g[j, 5] * de) * d_den
                cmd_fl = g[j, 6] + fl_s * (g[j, 3] * wva + i_fl[j] + d_fl[j])
                old_fl = a_fl[j]
                stp = min(max(cmd_fl - old_fl, -fl_r), fl_r)
                new_fl = min(max(old_fl + stp, fl_lo), fl_hi)
                i_fl[j] += dt * (g[j, 4] * wva + fl_s * (new_fl - cmd_fl) * inv_tt)
                # --- metrics over the scored record
                if scored:
                    acc[A_ABS, j] += abs(wva)
                    acc[A_SQ, j] += wva * wva
                    acc[A_AW2, j] += aw * aw
                    if jerk_ok:
                        jk = de * inv_dt
                        acc[A_JERK2, j] += jk * jk
                    if tf_on:
                        rt = (new_tf - old_tf) * inv_dt
                        acc[A_TF + 0, j] += old_tf
                        acc[A_TF + 1, j] += old_tf * old_tf
                        acc[A_TF + 2, j] += rt * rt
                        if new_tf >= tf_hi - eps or new_tf <= tf_lo + eps:
                            acc[A_TF + 3, j] += 1.0
                        if abs(new_tf - old_tf) >= tf_rtol:
                            acc[A_TF + 4, j] += 1.0
                        acc[A_TF + 5, j] += l_tf * l_tf
                        if htf > 0.0:
                            sig = (sigma_num + rho_g * htf) / q_dyn
                            ad_ = abs(aoa_tf) * deg
                            mg = tf_c0 + tf_c1 * ad_ + tf_c2 * ad_ * ad_ - sig
                            if mg > 0.0:
                                acc[A_TF + 7, j] += 1.0
                            zz = mg * inv_w
                            acc[A_TF + 8, j] += 0.5 * (1.0 + zz / math.sqrt(1.0 + zz * zz))
                        else:
                            acc[A_TF + 6, j] += 1.0
                        acc[A_TF + 9, j] += aoa_tf
                        acc[A_TF + 10, j] += aoa_tf * aoa_tf
                        if abs(aoa_tf) > acc[A_TF + 11, j]:
                            acc[A_TF + 11, j] = abs(aoa_tf)
                    if fl_on:
                        rt = (new_fl - old_fl) * inv_dt
                        acc[A_FL + 0, j] += old_fl
                        acc[A_FL + 1, j] += old_fl * old_fl
                        acc[A_FL + 2, j] += rt * rt
                        if new_fl >= fl_hi - eps or new_fl <= fl_lo + eps:
                            acc[A_FL + 3, j] += 1.0
                        if abs(new_fl - old_fl) >= fl_rtol:
                            acc[A_FL + 4, j] += 1.0
                        acc[A_FL + 5, j] += l_fl * l_fl
                        if hfl > 0.0:
                            sig = (sigma_num + rho_g * hfl) / q_dyn
                            ad_ = abs(aoa_fl) * deg
                            mg = fl_c0 + fl_c1 * ad_ + fl_c2 * ad_ * ad_ - sig
                            if mg > 0.0:
                                acc[A_FL + 7, j] += 1.0
                            zz = mg * inv_w
                            acc[A_FL + 8, j] += 0.5 * (1.0 + zz / math.sqrt(1.0 + zz * zz))
                        else:
                            acc[A_FL + 6, j] += 1.0
                if record:
                    col = lo + j
                    hist[0, k, col] = wva
                    hist[1, k, col] = aw
                    hist[2, k, col] = h3
                    hist[3, k, col] = h5
                    hist[4, k, col] = old_tf
                    hist[5, k, col] = aoa_tf
                    hist[6, k, col] = l_tf
                    hist[7, k, col] = htf
                    hist[8, k, col] = old_fl
                    hist[9, k, col] = l_fl
                    hist[10, k, col] = hfl
                a_tf[j] = new_tf
                a_fl[j] = new_fl
                e_prev[j] = wva
                # --- plant: one ZOH step
                u0 = fm0 + fa3
                u1 = fm1 + fa5
                n0 = ad[0, 0] * h3 + ad[0, 1] * v3 + ad[0, 2] * h5 + ad[0, 3] * v5 + bd[0, 0] * u0 + bd[0, 1] * u1
                n1 = ad[1, 0] * h3 + ad[1, 1] * v3 + ad[1, 2] * h5 + ad[1, 3] * v5 + bd[1, 0] * u0 + bd[1, 1] * u1
                n2 = ad[2, 0] * h3 + ad[2, 1] * v3 + ad[2, 2] * h5 + ad[2, 3] * v5 + bd[2, 0] * u0 + bd[2, 1] * u1
                n3 = ad[3, 0] * h3 + ad[3, 1] * v3 + ad[3, 2] * h5 + ad[3, 3] * v5 + bd[3, 0] * u0 + bd[3, 1] * u1
                x0[j] = n0
                x1[j] = n1
                x2[j] = n2
                x3[j] = n3
        for j in range(m):
            diverged_out[lo + j] = dead[j]
            for a in range(N_ACC):
                acc_out[lo + j, a] = acc[a, j]
