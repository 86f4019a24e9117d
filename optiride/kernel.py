"""The compiled closed-loop kernel: the loop of ``optiride.reference``, stepped over a
chunk of candidates at once.

Array layout (the contract of ``optiride.simulate``): ``gains[n_candidates, 7]``
(n_candidates a multiple of ``CHUNK``: the caller pads);
open-loop inputs over time ``[n_steps]`` (shared by all candidates: common random
numbers); outputs ``acc[n_candidates, N_ACC]`` (running sums over the scored record,
finalised into metrics by ``optiride.simulate``) and ``diverged[n_candidates]``.
Candidates are split into chunks of ``CHUNK``; chunks run in parallel (numba prange),
and inside a chunk the innermost loop runs over candidates, structure-of-arrays, so
that it vectorises. The arithmetic is that of ``optiride.actuators`` inlined; the
T-foil's arctan is ``optiride.actuators.atan`` (Cephes' double-precision rational
approximation), which vectorises where libm's does not. Every operation that feeds back
into the dynamics is written in the same order as in the reference, so that the two
agree to rounding even where saturation makes the closed loop sensitive.
"""

from __future__ import annotations

import math
import os

import numba
import numpy as np

from .constants import G, P_ATM_KPA, P_VAPOUR_KPA, RHO_SEA
from .actuators import ATAN_P, ATAN_Q, CAVITATION_SMOOTH_WIDTH, atan
from .controllers import pid_coefficients as pid_coefficients_py
from .reference import DIVERGENCE_WVA

CHUNK = 64


def _prefer_512_bit_vectors():
    """On CPUs with AVX-512, LLVM's tuning prefers 256-bit vectors; the candidate loop
    runs about 25 % faster with 512-bit ones (bench/bench_simulator.py). So, unless the
    user set NUMBA_CPU_FEATURES or OPTIRIDE_NUMBA_512=0, numba's target features gain
    '-prefer-256-bit' before anything is compiled. Vector width does not change any
    lane's arithmetic, so results are bit-identical either way; the setting is numba's,
    process-wide, and only takes effect if numba has not compiled anything yet."""
    if os.environ.get("OPTIRIDE_NUMBA_512", "1") == "0" or os.environ.get("NUMBA_CPU_FEATURES"):
        return
    import llvmlite.binding as llvm

    features = llvm.get_host_cpu_features().flatten()
    if "+avx512f" in features and not numba.config.CPU_FEATURES:
        numba.config.CPU_FEATURES = features + ",-prefer-256-bit"


_prefer_512_bit_vectors()

# Accumulator columns.
A_ABS, A_SQ, A_VEL2, A_AW2 = 0, 1, 2, 3
A_TF = 4     # tf: ang, ang2, rate2, amp, rate, lift2, emerged, cav, cav_smooth, aoa, aoa2, maxabs
A_FL = 16    # fl: ang, ang2, rate2, amp, rate, lift2, emerged, cav, cav_smooth
N_ACC = 25
FOIL_FIELDS = ("present", "lift_gain", "x", "depth", "angle_min", "angle_max", "rate_max",
               "flow_terms", "sign", "cp0", "cp1", "cp2", "servo_factor")
HIST_SIGNALS = ("wva_ms2", "weighted_wva_ms2", "heave_m", "pitch_rad", "tf_angle_rad",
                "tf_aoa_rad", "tf_lift_kn", "tf_submergence_m", "fl_angle_rad", "fl_lift_kn",
                "fl_submergence_m")

_atan = numba.njit(inline="always", cache=True, error_model="numpy")(atan)
_AP0, _AP1, _AP2, _AP3, _AP4 = ATAN_P
_AQ0, _AQ1, _AQ2, _AQ3, _AQ4 = ATAN_Q
pid_coefficients = numba.njit(inline="always", cache=True)(pid_coefficients_py)


@numba.njit(cache=True)
def atan_array(x):
    """Vector form of ``_atan`` (for tests)."""
    out = np.empty_like(x)
    for i in range(x.shape[0]):
        out[i] = _atan(x[i])
    return out


# Rows of the per-chunk buffer: plant states 0-3, actuator and controller states, the
# eq. 12 filter states, the accumulators, the gains.
S_ATF, S_AFL, S_ITF, S_IFL, S_DTF, S_DFL, S_EPREV, S_DEAD, S_Z = 4, 5, 6, 7, 8, 9, 10, 11, 12
N_STATE = S_Z + 6
R_ACC = N_STATE
R_G = R_ACC + N_ACC
R_ATAN = R_G + 7          # the T-foil's flow angle atan(v/U) of the current step
N_BUF = R_ATAN + 1


def _make_kernel(record, tf_flow_terms, fl_flow_terms):
    """Build one variant of the kernel. The flags are compile-time constants: the
    history stores are compiled out of the fast variant, and a foil without eq. 17's
    flow terms costs no arctan."""
    RECORD, TF_FLOW, FL_FLOW = bool(record), bool(tf_flow_terms), bool(fl_flow_terms)

    @numba.njit(parallel=True, cache=True, error_model="numpy")
    def run_batch(gains, ad, bd, c_wva, d_wva, force_out, force_mid, eta_tf, eta_fl, foils,
                  sick_ad, sick_bd, sick_c, sick_d, dt, speed, wva_x, n_transient,
                  tf_filter, tracking, acc_out, diverged_out, hist):
        """Simulate every candidate (see the module doc). ``foils[2, 12]``: rows T-foil,
        flaps, columns ``FOIL_FIELDS``; ``sick_ad``: eq. 12 in real modal form, three
        2x2 diagonal blocks (made by ``optiride.simulate.modal_filter``). With
        recording, ``hist[n_signals, n_steps, n_candidates]`` receives ``HIST_SIGNALS``.
        The accumulators sum from the start and are zeroed when the scored record
        begins."""
        n = gains.shape[0]
        n_steps = force_out.shape[0]
        n_chunks = n // CHUNK
        q_dyn = 0.5 * RHO_SEA * speed * speed
        sig0 = (P_ATM_KPA - P_VAPOUR_KPA) / q_dyn          # sigma = sig0 + sig1 h
        sig1 = RHO_SEA * G / q_dyn
        inv_w = 1.0 / CAVITATION_SMOOTH_WIDTH
        deg = 180.0 / math.pi
        inv_u = 1.0 / speed
        d_a, d_b, k_t = pid_coefficients(tf_filter, tracking, dt)
        # Absent foils have zero lift gain; their metrics are zeroed by the caller.
        tf_g = foils[0, 1] if foils[0, 0] > 0.5 else 0.0
        fl_g = foils[1, 1] if foils[1, 0] > 0.5 else 0.0
        tf_x, tf_h0, tf_lo, tf_hi, tf_r = foils[0, 2], foils[0, 3], foils[0, 4], foils[0, 5], foils[0, 6] * dt
        fl_x, fl_h0, fl_lo, fl_hi, fl_r = foils[1, 2], foils[1, 3], foils[1, 4], foils[1, 5], foils[1, 6] * dt
        tf_s, fl_s = foils[0, 8], foils[1, 8]
        tf_lag, fl_lag = foils[0, 12], foils[1, 12]
        tf_ilag, fl_ilag = 1.0 / tf_lag, 1.0 / fl_lag
        # -Cp,min - sigma = cc + |alpha| (c1 + c2 |alpha|) - sig1 h, alpha in rad
        tf_cc, tf_c1, tf_c2 = foils[0, 9] - sig0, foils[0, 10] * deg, foils[0, 11] * deg * deg
        fl_cc, fl_c1, fl_c2 = foils[1, 9] - sig0, foils[1, 10] * deg, foils[1, 11] * deg * deg
        cw0, cw1, cw2, cw3, dw0, dw1 = c_wva[0], c_wva[1], c_wva[2], c_wva[3], d_wva[0], d_wva[1]
        a00, a01, a02, a03 = ad[0, 0], ad[0, 1], ad[0, 2], ad[0, 3]
        a10, a11, a12, a13 = ad[1, 0], ad[1, 1], ad[1, 2], ad[1, 3]
        a20, a21, a22, a23 = ad[2, 0], ad[2, 1], ad[2, 2], ad[2, 3]
        a30, a31, a32, a33 = ad[3, 0], ad[3, 1], ad[3, 2], ad[3, 3]
        b00, b01, b10, b11 = bd[0, 0], bd[0, 1], bd[1, 0], bd[1, 1]
        b20, b21, b30, b31 = bd[2, 0], bd[2, 1], bd[3, 0], bd[3, 1]
        s00, s01, s10, s11 = sick_ad[0, 0], sick_ad[0, 1], sick_ad[1, 0], sick_ad[1, 1]
        s22, s23, s32, s33 = sick_ad[2, 2], sick_ad[2, 3], sick_ad[3, 2], sick_ad[3, 3]
        s44, s45, s54, s55 = sick_ad[4, 4], sick_ad[4, 5], sick_ad[5, 4], sick_ad[5, 5]
        q0, q1, q2, q3, q4, q5 = sick_bd[0], sick_bd[1], sick_bd[2], sick_bd[3], sick_bd[4], sick_bd[5]
        o0, o1, o2, o3, o4, o5 = sick_c[0], sick_c[1], sick_c[2], sick_c[3], sick_c[4], sick_c[5]
        for c in numba.prange(n_chunks):
            lo = c * CHUNK
            # One flat buffer per chunk, rows of CHUNK candidates at compile-time offsets,
            # so that the compiler sees no aliasing and vectorises the candidate loop.
            b = np.zeros(N_BUF * CHUNK)
            for j in range(CHUNK):
                # Gains pre-multiplied by the foil's sign and the PID coefficients. The
                # sign is +-1, so s (kp e + I + D) = (s kp) e + (s I) + (s D) exactly:
                # the integrator and derivative states are kept signed, bit-identical
                # to the reference's order of operations.
                b[(R_G + 0) * CHUNK + j] = tf_s * gains[lo + j, 0]
                b[(R_G + 1) * CHUNK + j] = tf_s * (dt * gains[lo + j, 1])
                b[(R_G + 2) * CHUNK + j] = tf_s * (d_b * gains[lo + j, 2])
                b[(R_G + 3) * CHUNK + j] = fl_s * gains[lo + j, 3]
                b[(R_G + 4) * CHUNK + j] = fl_s * (dt * gains[lo + j, 4])
                b[(R_G + 5) * CHUNK + j] = fl_s * (d_b * gains[lo + j, 5])
                b[(R_G + 6) * CHUNK + j] = gains[lo + j, 6]
                b[S_ATF * CHUNK + j] = min(max(0.0, tf_lo), tf_hi)
                b[S_AFL * CHUNK + j] = min(max(b[(R_G + 6) * CHUNK + j], fl_lo), fl_hi)
            for k in range(n_steps):
                if k == n_transient:
                    for r in range(R_ACC * CHUNK, R_G * CHUNK):
                        b[r] = 0.0
                fo0 = force_out[k, 0]
                fo1 = force_out[k, 1]
                fm0 = force_mid[k, 0]
                fm1 = force_mid[k, 1]
                etf = eta_tf[k]
                efl = eta_fl[k]
                if TF_FLOW:
                    # The flow angle in a pass of its own: |v/U| <= 0.66 (in practice
                    # always) takes the first branch of actuators.atan, which is
                    # ax (q + a p) / q exactly; lanes beyond are redone with the full
                    # function. Same bits as the reference's atan, at a fraction of the
                    # cost of evaluating every branch in every lane.
                    beyond = 0
                    for j in range(CHUNK):
                        xr = (b[1 * CHUNK + j] - tf_x * b[3 * CHUNK + j]) * inv_u
                        ax = abs(xr)
                        a = ax * ax
                        p = (((_AP0 * a + _AP1) * a + _AP2) * a + _AP3) * a + _AP4
                        q = ((((a + _AQ0) * a + _AQ1) * a + _AQ2) * a + _AQ3) * a + _AQ4
                        r = ax * (q + a * p) / q
                        b[R_ATAN * CHUNK + j] = r if xr >= 0.0 else -r
                        beyond |= 1 if ax > 0.66 else 0
                    if beyond:
                        for j in range(CHUNK):
                            xr = (b[1 * CHUNK + j] - tf_x * b[3 * CHUNK + j]) * inv_u
                            if abs(xr) > 0.66:
                                b[R_ATAN * CHUNK + j] = _atan(xr)
                for j in range(CHUNK):
                    h3 = b[0 * CHUNK + j]
                    v3 = b[1 * CHUNK + j]
                    h5 = b[2 * CHUNK + j]
                    v5 = b[3 * CHUNK + j]
                    old_tf = b[S_ATF * CHUNK + j]
                    old_fl = b[S_AFL * CHUNK + j]
                    # --- foils: submergence, eq. 17 incidence, eq. 15 lift (0 out of water)
                    htf = tf_h0 + etf - (h3 - tf_x * h5)
                    aoa_tf = (old_tf - h5 - b[R_ATAN * CHUNK + j]) if TF_FLOW else old_tf
                    l_tf = tf_g * aoa_tf if htf > 0.0 else 0.0
                    hfl = fl_h0 + efl - (h3 - fl_x * h5)
                    aoa_fl = (old_fl - h5 - _atan((v3 - fl_x * v5) * inv_u)) if FL_FLOW else old_fl
                    l_fl = fl_g * aoa_fl if hfl > 0.0 else 0.0
                    # an upward force at x gives the pitch moment -x F (x5 bow down +)
                    fa3 = l_tf + l_fl
                    fa5 = -tf_x * l_tf - fl_x * l_fl
                    # --- WVA (eq. 14) from the state and the total force at t_k
                    wva = (cw0 * h3 + cw1 * v3 + cw2 * h5 + cw3 * v5
                           + dw0 * (fo0 + fa3) + dw1 * (fo1 + fa5))
                    # a diverged candidate is flagged; its lanes run on harmlessly
                    dead = b[S_DEAD * CHUNK + j] > 0.5 or not abs(wva) < DIVERGENCE_WVA
                    b[S_DEAD * CHUNK + j] = 1.0 if dead else 0.0
                    # --- eq. 12 sickness filter (modal form: three 2x2 blocks)
                    z0 = b[(S_Z + 0) * CHUNK + j]
                    z1 = b[(S_Z + 1) * CHUNK + j]
                    z2 = b[(S_Z + 2) * CHUNK + j]
                    z3 = b[(S_Z + 3) * CHUNK + j]
                    z4 = b[(S_Z + 4) * CHUNK + j]
                    z5 = b[(S_Z + 5) * CHUNK + j]
                    aw = sick_d * wva + o0 * z0 + o1 * z1 + o2 * z2 + o3 * z3 + o4 * z4 + o5 * z5
                    b[(S_Z + 0) * CHUNK + j] = s00 * z0 + s01 * z1 + q0 * wva
                    b[(S_Z + 1) * CHUNK + j] = s10 * z0 + s11 * z1 + q1 * wva
                    b[(S_Z + 2) * CHUNK + j] = s22 * z2 + s23 * z3 + q2 * wva
                    b[(S_Z + 3) * CHUNK + j] = s32 * z2 + s33 * z3 + q3 * wva
                    b[(S_Z + 4) * CHUNK + j] = s44 * z4 + s45 * z5 + q4 * wva
                    b[(S_Z + 5) * CHUNK + j] = s54 * z4 + s55 * z5 + q5 * wva
                    # --- PIDs (derivative filter, back-calculation) and actuators
                    de = wva - b[S_EPREV * CHUNK + j]
                    dtf = d_a * b[S_DTF * CHUNK + j] + b[(R_G + 2) * CHUNK + j] * de
                    cmd = b[(R_G + 0) * CHUNK + j] * wva + b[S_ITF * CHUNK + j] + dtf
                    stp = (cmd - old_tf) * tf_lag
                    rate_tf = stp > tf_r or stp < -tf_r
                    nw = old_tf + min(max(stp, -tf_r), tf_r)
                    amp_tf = nw > tf_hi or nw < tf_lo
                    new_tf = min(max(nw, tf_lo), tf_hi)
                    b[S_ITF * CHUNK + j] += b[(R_G + 1) * CHUNK + j] * wva + k_t * ((new_tf - old_tf) * tf_ilag - (cmd - old_tf))
                    b[S_DTF * CHUNK + j] = dtf
                    dfl = d_a * b[S_DFL * CHUNK + j] + b[(R_G + 5) * CHUNK + j] * de
                    cmd = b[(R_G + 6) * CHUNK + j] + (b[(R_G + 3) * CHUNK + j] * wva + b[S_IFL * CHUNK + j] + dfl)
                    stp = (cmd - old_fl) * fl_lag
                    rate_fl = stp > fl_r or stp < -fl_r
                    nw = old_fl + min(max(stp, -fl_r), fl_r)
                    amp_fl = nw > fl_hi or nw < fl_lo
                    new_fl = min(max(nw, fl_lo), fl_hi)
                    b[S_IFL * CHUNK + j] += b[(R_G + 4) * CHUNK + j] * wva + k_t * ((new_fl - old_fl) * fl_ilag - (cmd - old_fl))
                    b[S_DFL * CHUNK + j] = dfl
                    # --- running sums for the metrics (the T-foil and flap blocks below are
                    # the same sums; they stay written out so that the loop body is one
                    # straight-line block for the vectoriser)
                    b[(R_ACC + A_ABS) * CHUNK + j] += abs(wva)
                    b[(R_ACC + A_SQ) * CHUNK + j] += wva * wva
                    b[(R_ACC + A_AW2) * CHUNK + j] += aw * aw
                    vb = v3 - wva_x * v5          # vertical velocity at the WVA point
                    b[(R_ACC + A_VEL2) * CHUNK + j] += vb * vb
                    rt = new_tf - old_tf
                    b[(R_ACC + A_TF + 0) * CHUNK + j] += old_tf
                    b[(R_ACC + A_TF + 1) * CHUNK + j] += old_tf * old_tf
                    b[(R_ACC + A_TF + 2) * CHUNK + j] += rt * rt
                    b[(R_ACC + A_TF + 3) * CHUNK + j] += 1.0 if amp_tf else 0.0
                    b[(R_ACC + A_TF + 4) * CHUNK + j] += 1.0 if rate_tf else 0.0
                    b[(R_ACC + A_TF + 5) * CHUNK + j] += l_tf * l_tf
                    wet = htf > 0.0
                    b[(R_ACC + A_TF + 6) * CHUNK + j] += 0.0 if wet else 1.0
                    aa = abs(aoa_tf)
                    mg = tf_cc + aa * (tf_c1 + tf_c2 * aa) - sig1 * max(htf, 0.0)
                    b[(R_ACC + A_TF + 7) * CHUNK + j] += 1.0 if (wet and mg > 0.0) else 0.0
                    zz = min(max(mg * inv_w, -1.0), 1.0)
                    b[(R_ACC + A_TF + 8) * CHUNK + j] += (0.5 + zz * (0.75 - 0.25 * zz * zz)) if wet else 0.0
                    b[(R_ACC + A_TF + 9) * CHUNK + j] += aoa_tf
                    b[(R_ACC + A_TF + 10) * CHUNK + j] += aoa_tf * aoa_tf
                    b[(R_ACC + A_TF + 11) * CHUNK + j] = max(b[(R_ACC + A_TF + 11) * CHUNK + j], aa)
                    rt = new_fl - old_fl
                    b[(R_ACC + A_FL + 0) * CHUNK + j] += old_fl
                    b[(R_ACC + A_FL + 1) * CHUNK + j] += old_fl * old_fl
                    b[(R_ACC + A_FL + 2) * CHUNK + j] += rt * rt
                    b[(R_ACC + A_FL + 3) * CHUNK + j] += 1.0 if amp_fl else 0.0
                    b[(R_ACC + A_FL + 4) * CHUNK + j] += 1.0 if rate_fl else 0.0
                    b[(R_ACC + A_FL + 5) * CHUNK + j] += l_fl * l_fl
                    wet = hfl > 0.0
                    b[(R_ACC + A_FL + 6) * CHUNK + j] += 0.0 if wet else 1.0
                    aa = abs(aoa_fl)
                    mg = fl_cc + aa * (fl_c1 + fl_c2 * aa) - sig1 * max(hfl, 0.0)
                    b[(R_ACC + A_FL + 7) * CHUNK + j] += 1.0 if (wet and mg > 0.0) else 0.0
                    zz = min(max(mg * inv_w, -1.0), 1.0)
                    b[(R_ACC + A_FL + 8) * CHUNK + j] += (0.5 + zz * (0.75 - 0.25 * zz * zz)) if wet else 0.0
                    if RECORD and not dead:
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
                    b[S_ATF * CHUNK + j] = new_tf
                    b[S_AFL * CHUNK + j] = new_fl
                    b[S_EPREV * CHUNK + j] = wva
                    # --- plant: one ZOH step, wave force at mid-step, actuator force over
                    # the step with the angle's ramp averaged (trapezoid)
                    lm_tf = tf_g * (aoa_tf + 0.5 * (new_tf - old_tf)) if htf > 0.0 else 0.0
                    lm_fl = fl_g * (aoa_fl + 0.5 * (new_fl - old_fl)) if hfl > 0.0 else 0.0
                    u0 = fm0 + (lm_tf + lm_fl)
                    u1 = fm1 + (-tf_x * lm_tf - fl_x * lm_fl)
                    b[0 * CHUNK + j] = a00 * h3 + a01 * v3 + a02 * h5 + a03 * v5 + b00 * u0 + b01 * u1
                    b[1 * CHUNK + j] = a10 * h3 + a11 * v3 + a12 * h5 + a13 * v5 + b10 * u0 + b11 * u1
                    b[2 * CHUNK + j] = a20 * h3 + a21 * v3 + a22 * h5 + a23 * v5 + b20 * u0 + b21 * u1
                    b[3 * CHUNK + j] = a30 * h3 + a31 * v3 + a32 * h5 + a33 * v5 + b30 * u0 + b31 * u1
            for j in range(CHUNK):
                diverged_out[lo + j] = b[S_DEAD * CHUNK + j] > 0.5
                for a in range(N_ACC):
                    acc_out[lo + j, a] = b[(R_ACC + a) * CHUNK + j]

    return run_batch


_VARIANTS = {}


def get_kernel(record, tf_flow_terms, fl_flow_terms):
    """The compiled kernel variant for these flags (compiled, or loaded from numba's
    on-disk cache, on first use)."""
    key = (bool(record), bool(tf_flow_terms), bool(fl_flow_terms))
    if key not in _VARIANTS:
        _VARIANTS[key] = _make_kernel(*key)
    return _VARIANTS[key]
