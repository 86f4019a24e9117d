"""The compiled closed-loop kernel, generated for a layout: the loop of
``optiride.reference``, stepped over chunks of candidates at once.

``get_kernel(layout, record)`` writes the Python source of a kernel for the layout's
structure (sizes, which coefficients are structurally 0 or +-1, the controllers'
wiring, the accumulators the metrics need: compile-time constants; the source's hash is
its cache key) into a cache folder, imports it and compiles it with numba (its own on-disk cache then keeps
the machine code). The numbers (plant, actuators, filters, gains) are run-time
parameters, so one compiled kernel serves every speed, sea and time step of a layout.

The source is written by ``STAGES``, one function per part of the loop over a shared
context (``_Kernel``: the structure, the buffer's rows, the lines): the module and the
task loop, each candidate's gains and sizes, the step's inputs, the foils' flow angles,
then in the lane loop the numbered steps of ``optiride.reference`` (1 actuators,
2 outputs, 3 filters, 4 controllers), the metrics' accumulators (the quantities at
t_k) and 5 the plant, and the results. An actuator's optional physics (stall,
emergence, orbital velocity, Smith, cavity lift, its cavitation and section fit) are
the objects of ``optiride.foil_terms.PHYSICS``: each declares its ``FoilModel``
switch, its run-time parameters with their values (``parameter_names`` lists, per
actuator, ``ACTUATOR_PARAMETERS`` and then each object's, ``parameter_values`` takes
the same objects' values) and the lines it adds to the stages, and the reference
calls the same objects' scalar functions.

Array layout (the contract of ``optiride.simulate``): ``gains[n_candidates, n_gains]``
(``layout.gain_names``, any number of candidates; after the controller gains, the
design columns of ``layout.design``: an actuator's area [m^2] and rate limit [rad/s]
per candidate, read per lane, so one compiled kernel serves every size: the lift gain
p_a<i>_g x A / A_0, the emergence ramp depth and chord x sqrt(A / A_0), the rate step =
rate limit x dt). One call steps every sea record of a ``optiride.loopset.LoopStack``:
``params[n_records, n_params]`` (``parameter_names``, one row per record); open-loop
inputs over time, shared by all candidates (common random numbers):
``force_out[n_records, n_steps, n_dof]`` and ``force_mid`` (the wave's generalised forces
at t_k and t_k + dt/2), ``eta[n_records, n_steps, n_actuators]`` (the wave elevation over
each actuator), ``wvel`` and ``head`` (the same shape: the sea's vertical orbital velocity
[m/s] and dynamic pressure head [m] at each actuator, read only where its ``FoilModel``
asks); ``n_transient[n_records]`` (int64); outputs ``acc[n_records, n_candidates, n_acc]``
(running reductions over the scored record, columns
``optiride.metrics.accumulators(layout.metrics)``), ``diverged[n_records, n_candidates]``
and, when recording, ``hist[n_records, n_signals, n_steps, n_candidates]``
(``history_signals``); ``tasks[n_tasks, 3]`` (record, first row of ``gains``, end row:
``task_table``; the caller pads ``gains`` to the last end).

Candidates are split into chunks of at most ``CHUNK``, of run-time width, whole vectors
(``chunk_bounds``: at most one vector's lanes less one padded in all, ``vector_lanes``:
8 doubles or 16 floats with AVX-512, 4 or 8 with AVX2); the tasks (a chunk on a record)
run in parallel (numba prange, each thread a contiguous block of them, in one parallel
wrapper for every layout, ``optiride.kernel_threads``, calling the generated serial
``step_tasks`` through a function pointer: numba's parallel compilation of the whole
loop took 1.4-2.3 times as long, ``bench/bench_compile.py``),
and inside a chunk the innermost loop runs over candidates, structure-of-arrays, in one
flat buffer with rows at compile-time offsets, so that it vectorises. Every operation
that feeds back into the dynamics is written in the same order as in the reference, so
that the two agree to rounding even where saturation makes the closed loop sensitive.
A layout with fewer metrics gets a kernel without their accumulators, and without a
filter whose output no kept metric reduces (unless it records histories): the search
mode of ``optiride.simulate.BatchSimulator.run(metrics=...)``. ``precision="f32"``
generates the same loop in single precision (float32 inputs, buffer and constants),
vectors twice as wide, with the accumulators summed in float32 over blocks of
``F32_BLOCK`` steps and the blocks in a float64 buffer of their own.
A foil's arctan is ``optiride.actuators.atan`` (Cephes), which vectorises where libm's
does not, in a pass of its own that takes its first branch for |v/U| <= 0.66 (in
practice always) and redoes the rare lanes beyond with the full function.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import os
import re
import sys
import tempfile
from pathlib import Path

import numpy as np

from .actuators import CAVITATION_SMOOTH_WIDTH, servo_factor
from .constants import G, RHO_SEA
from .controllers import pid_coefficients
from .drag import drag_coefficients
from .foil_terms import (CAVITY_LIFT, EMERGENCE, ORBITAL, PHYSICS, SECTION_FIT, SMITH,
                         STALL, physics_names, physics_values, sigma_at_zero_head)
from .metrics import CROSSING_FLOOR, accumulators

#: The quantities of a condition (``optiride.metrics``): measured at their threshold
#: crossings (the part of each step their margin is > 0), not by counting steps.
CROSSING_QUANTITIES = ("amp", "rate", "dry", "cav", "stall", "vent")

CHUNK = 64
#: The kernel's arithmetic: "f64" (default), or "f32" (state and arithmetic in single
#: precision, accumulators' blocks summed in double; ``BatchSimulator(precision=...)``).
PRECISIONS = ("f64", "f32")
#: Part of the cache key with the generated source (bump to force a rebuild of every cached kernel).
GENERATOR_VERSION = 7


def _prefer_512_bit_vectors():
    """On CPUs with AVX-512, LLVM's tuning prefers 256-bit vectors; the candidate loop
    runs about 25 % faster with 512-bit ones (bench/bench_simulator.py). So, unless the
    user set NUMBA_CPU_FEATURES or OPTIRIDE_NUMBA_512=0, numba's target features gain
    '-prefer-256-bit' before the first kernel is compiled. Vector width does not change
    any lane's arithmetic, so results are bit-identical either way; the setting is
    numba's, process-wide, and only takes effect if numba has not compiled anything
    yet. Called by ``get_kernel``, not at import."""
    if os.environ.get("OPTIRIDE_NUMBA_512", "1") == "0" or os.environ.get("NUMBA_CPU_FEATURES"):
        return
    import llvmlite.binding as llvm
    import numba

    features = llvm.get_host_cpu_features().flatten()
    if "+avx512f" in features and not numba.config.CPU_FEATURES:
        numba.config.CPU_FEATURES = features + ",-prefer-256-bit"


#: Lanes of a 512-bit vector register (AVX-512): 8 doubles, 16 floats. Every chunk is a
#: whole number of the host's vectors (``vector_lanes``), the population padded to the
#: next multiple: a remainder narrower than a vector is stepped one lane at a time
#: (LLVM's scalar epilogue), at about the cost of as many whole vectors.
VECTOR = 8
VECTOR_F32 = 16
#: Steps of the f32 kernel's float32 block sums before they go into float64.
F32_BLOCK = 64


@functools.lru_cache(maxsize=1)
def register_bits():
    """Width [bits] of the vectors the kernels are compiled to on this host: 512 with
    AVX-512 (unless ``_prefer_512_bit_vectors`` is turned off, where LLVM keeps to 256),
    256 with AVX or AVX2, else 128 (SSE, NEON). A property of the CPU, read once."""
    import llvmlite.binding as llvm

    features = llvm.get_host_cpu_features().flatten()
    if "+avx512f" in features and os.environ.get("OPTIRIDE_NUMBA_512", "1") != "0" \
            and not os.environ.get("NUMBA_CPU_FEATURES"):
        return 512
    return 256 if "+avx" in features else 128


def vector_lanes(precision="f64"):
    """Lanes of one of the host's vectors in ``precision`` (``register_bits`` / 64 or /
    32): 8 and 16 with AVX-512 (``VECTOR``, ``VECTOR_F32``), 4 and 8 with AVX2. For 100
    candidates on an AVX2 host the f32 kernel steps 104 lanes instead of 112 and the f64
    kernel 100 instead of 104: a grid generation 1.11x and 1.03x faster for it
    (bench/bench_chunking.py)."""
    return register_bits() // (32 if precision == "f32" else 64)


def chunk_bounds(n, threads=1, width=CHUNK, vector=None):
    """Boundaries ``[n_chunks + 1]`` (int64) of the chunks that the kernel steps in
    parallel for ``n`` candidates: the population padded to whole vectors (``vector``
    lanes; None: ``vector_lanes("f64")``, the f32 kernel's callers pass
    ``vector_lanes("f32")``; ``bounds[-1]`` is the
    padded count), cut into as few chunks of at most ``width`` as cover it, rounded up to a multiple of ``threads`` (every thread gets
    the same number of chunks, of widths within one vector of each other). A chunk's
    loops run over its own width, so no chunk is padded to ``CHUNK``; the last vector's
    padding costs less than stepping its candidates in the loop's scalar remainder
    (bench/bench_study.py). Results do not depend on the chunking (each candidate is a
    lane of its own)."""
    n, threads = int(n), max(1, int(threads))
    vector = vector_lanes("f64") if vector is None else int(vector)
    if n <= 0:
        return np.zeros(1, dtype=np.int64)
    groups = -(-n // vector)
    m = -(-n // width)
    m = min(-(-m // threads) * threads, groups)
    return ((np.arange(m + 1) * groups) // m * vector).astype(np.int64)


def task_table(n, n_records, threads=1, width=CHUNK, vector=None):
    """The kernel's tasks ``[n_tasks, 3]`` (int64: record, first row, end row) for ``n``
    candidates on ``n_records`` sea records: every record's chunks (``chunk_bounds``),
    record after record. numba gives each thread a contiguous block of tasks, so the
    threads share the records' chunks: for 100 candidates on 18 records (in 8-lane
    vectors, chunks of 48 and 56 lanes) each of two threads steps 9 x 104 lanes, where
    one call per record would leave the 48-lane thread idle an eighth of the time."""
    bounds = chunk_bounds(n, threads, width, vector)
    m = bounds.size - 1
    t = np.empty((int(n_records) * m, 3), dtype=np.int64)
    for r in range(int(n_records)):
        t[r * m:(r + 1) * m, 0] = r
        t[r * m:(r + 1) * m, 1] = bounds[:-1]
        t[r * m:(r + 1) * m, 2] = bounds[1:]
    return t


# -- names of parameters and history signals ----------------------------------------
#: Every actuator's core parameters (after ``a<i>_``; their values: ``actuator_values``):
#: lift gain, still-water depth, stroke, rate step, servo factor and its inverse,
#: feedback sign, the cavitation-inception fit (``foil_terms.SectionFit.inception``:
#: cc = c0 - sigma_0, c1, c2), area A_0, rate limit, drag coefficients and speed; its
#: optional physics' follow (``optiride.foil_terms.PHYSICS``).
ACTUATOR_PARAMETERS = ("g", "h0", "lo", "hi", "r", "lag", "ilag", "sign", "cc", "c1", "c2",
                       "A0", "rm", "dq", "di", "du")


def parameter_names(layout):
    """The run-time parameters of the kernel of ``layout``, in ``params`` order."""
    names = ["inv_u", "sig1", "inv_w", "d_a", "d_b", "k_t", "dt"]
    n, m = layout.plant.n_states, layout.plant.n_dof
    names += [f"ad_{i}_{j}" for i in range(n) for j in range(n)]
    names += [f"bd_{i}_{j}" for i in range(n) for j in range(m)]
    for oi, o in enumerate(layout.outputs):
        names += [f"oc_{oi}_{i}" for i, c in enumerate(o.c) if _code(c) == 2]
        names += [f"od_{oi}_{i}" for i, c in enumerate(o.d) if _code(c) == 2]
        if o.diverge_above is not None:
            names.append(f"olim_{oi}")
    for fi, f in enumerate(layout.filters):
        k = len(f.den) - 1
        names += [f"fs_{fi}_{i}_{j}" for i, j in _block_entries(k)]
        names += [f"fq_{fi}_{i}" for i in range(k)] + [f"fo_{fi}_{i}" for i in range(k)]
        names.append(f"fd_{fi}")
    for ai, a in enumerate(layout.actuators):
        names += [f"a{ai}_{s}" for s in ACTUATOR_PARAMETERS]
        names += [f"a{ai}_{s}" for s in physics_names(a)]
        names += [f"af_{ai}_{i}" for i, c in enumerate(a.force) if _code(c) == 2]
        names += [f"am_{ai}_{i}" for i, c in enumerate(a.immersion) if _code(c) == 2]
        names += [f"ai_{ai}_{i}" for i, c in enumerate(a.incidence) if _code(c) == 2]
        if a.flow_velocity is not None:
            names += [f"av_{ai}_{i}" for i, c in enumerate(a.flow_velocity) if _code(c) == 2]
    return tuple(names)


def actuator_values(a, lift_gain, dt, speed, drag=True):
    """{name: value} of an actuator's core parameters, in ``ACTUATOR_PARAMETERS`` order.

    Parameters
    ----------
    a : optiride.layout.Actuator
        The actuator.
    lift_gain : float
        Its lift gain at this speed [kN/rad] (``PreparedLoop.lift_gains``).
    dt, speed : float
        The time step [s] and the ship's speed [m/s].
    drag : bool
        Whether a metric needs its drag (else its drag coefficients are 0).

    Returns
    -------
    dict
        The values under the names of ``ACTUATOR_PARAMETERS`` (after ``a<i>_``).
    """
    lag = servo_factor(a.servo_time, dt)
    # -Cp,min - sigma = cc + |e| (c1 + |e| (c2 + ...)) - sig1 h_s at the effective
    # incidence e (optiride.foil_terms.SectionFit)
    c0, c1, c2, _ = SECTION_FIT.inception(a)
    # size and drag (optiride.drag): A_0 [m^2], rate limit [rad/s], D = dq f + di L^2
    # [kN] at this speed (0 when no metric needs the drag), U [m/s]
    dq, di = drag_coefficients(a.area, a.cl_alpha, speed, a.physics.a0) if drag else (0.0, 0.0)
    return {"g": lift_gain, "h0": a.depth, "lo": a.angle_min, "hi": a.angle_max,
            "r": a.rate_max * dt, "lag": lag, "ilag": 1.0 / lag, "sign": a.sign,
            "cc": c0 - sigma_at_zero_head(speed), "c1": c1, "c2": c2, "A0": a.area,
            "rm": a.rate_max, "dq": dq, "di": di, "du": speed}


def parameter_values(layout, loop):
    """``params`` for ``layout`` on a prepared loop (``optiride.loop.PreparedLoop``)."""
    dt, speed = loop.dt, loop.speed
    q_dyn = 0.5 * RHO_SEA * speed * speed
    d_a, d_b, k_t = pid_coefficients(layout.pid.derivative_filter_s,
                                     layout.pid.tracking_time_s, dt)
    v = {"inv_u": 1.0 / speed, "sig1": RHO_SEA * G / q_dyn,
         "inv_w": 1.0 / CAVITATION_SMOOTH_WIDTH, "d_a": d_a, "d_b": d_b, "k_t": k_t, "dt": dt}
    n, m = layout.plant.n_states, layout.plant.n_dof
    for i in range(n):
        for j in range(n):
            v[f"ad_{i}_{j}"] = loop.ad[i, j]
        for j in range(m):
            v[f"bd_{i}_{j}"] = loop.bd[i, j]
    for oi, o in enumerate(layout.outputs):
        v.update({f"oc_{oi}_{i}": c for i, c in enumerate(o.c)})
        v.update({f"od_{oi}_{i}": c for i, c in enumerate(o.d)})
        if o.diverge_above is not None:
            v[f"olim_{oi}"] = o.diverge_above
    for fi, (sad, sbd, sc, sd) in enumerate(loop.filters):
        k = sad.shape[0]
        v.update({f"fs_{fi}_{i}_{j}": sad[i, j] for i, j in _block_entries(k)})
        v.update({f"fq_{fi}_{i}": sbd[i] for i in range(k)})
        v.update({f"fo_{fi}_{i}": sc[i] for i in range(k)})
        v[f"fd_{fi}"] = float(sd)
    need = {q for _, q in accumulators(layout.metrics)}
    for ai, a in enumerate(layout.actuators):
        drag = f"act:{a.name}:drag" in need or f"act:{a.name}:drag_power" in need
        core = actuator_values(a, loop.lift_gains[ai], dt, speed, drag)
        v.update({f"a{ai}_{k}": x for k, x in core.items()})
        v.update({f"a{ai}_{k}": x for k, x in physics_values(a, speed).items()})
        v.update({f"af_{ai}_{i}": c for i, c in enumerate(a.force)})
        v.update({f"am_{ai}_{i}": c for i, c in enumerate(a.immersion)})
        v.update({f"ai_{ai}_{i}": c for i, c in enumerate(a.incidence)})
        if a.flow_velocity is not None:
            v.update({f"av_{ai}_{i}": c for i, c in enumerate(a.flow_velocity)})
    return np.array([float(v[k]) for k in parameter_names(layout)])


def history_signals(layout):
    """Names of the recorded signals, in ``hist`` order: each output and filter that has a
    history name, each DOF's position ``<dof>_<unit>``, and per actuator its angle,
    incidence, lift and submergence."""
    names = [o.history for o in layout.outputs if o.history]
    names += [f.history for f in layout.filters if f.history]
    names += [f"{d}_{u}" for d, u in zip(layout.plant.dofs, layout.plant.dof_units)]
    for a in layout.actuators:
        names += [f"{a.prefix}_angle_rad", f"{a.prefix}_aoa_rad", f"{a.prefix}_lift_kn",
                  f"{a.prefix}_submergence_m"]
    return tuple(names)


def _code(c):
    """0: structurally zero, 1: exactly one, 3: exactly minus one, 2: a parameter."""
    return 0 if c == 0.0 else (1 if c == 1.0 else (3 if c == -1.0 else 2))


def _block_entries(k):
    """Entries of a real modal form in 2x2 diagonal blocks (a trailing 1x1 for odd k)."""
    out = []
    for i in range(0, k - 1, 2):
        out += [(i, i), (i, i + 1), (i + 1, i), (i + 1, i + 1)]
    if k % 2:
        out.append((k - 1, k - 1))
    return out


def _linear(coeffs, variables, pname):
    """Source of sum_i c_i v_i, left to right, omitting structural zeros; '0.0' if empty."""
    terms = []
    for i, (c, var) in enumerate(zip(coeffs, variables)):
        code = _code(c)
        if code == 0:
            continue
        if code == 1:
            t, sign = var, "+"
        elif code == 3:
            t, sign = var, "-"
        else:
            t, sign = f"{pname}_{i} * {var}", "+"
        if not terms:
            terms.append(t if sign == "+" else f"-{t}")
        else:
            terms.append(f" {sign} {t}")
    return "".join(terms) if terms else "0.0"


# -- the generator ------------------------------------------------------------------
#: The kernel's arguments before the task table (the contract above).
_ARGS = ("gains, P, force_out, force_mid, eta, wvel, head, n_transient, acc_out, diverged_out, "
         "hist")
I1, I2, I3, I4 = "    ", "        ", "            ", "                "
#: Indent of the lane loop's body (one candidate's step).
J = I4


def accumulate(w, indent, op, dst, e):
    """Emit one accumulator's update: ``dst`` (a buffer cell) takes the expression ``e``
    by the reduction ``op`` of ``optiride.metrics`` (sum, sumsq, sumabs, maxabs); ``w``
    writes a line of generated source. The ferry's and the strip kernels' one form."""
    if op == "sum":
        w(indent + f"{dst} += {e}")
    elif op == "sumsq":
        w(indent + f"qq = {e}")
        w(indent + f"{dst} += qq * qq")
    elif op == "sumabs":
        w(indent + f"{dst} += abs({e})")
    else:  # maxabs
        w(indent + f"{dst} = max({dst}, abs({e}))")


def crossing(w, indent, prev, margin, local):
    """Emit the part of the step during which ``margin`` (an expression) is positive,
    linearly interpolated from its value at the previous step (the buffer cell
    ``prev``, which then takes the new value; 0 before the first step, where the part
    is then 1 or 0 by the first margin's sign) into the local ``local``, and return
    that local's name: ``optiride.metrics.crossing_portion``'s expression, the
    reference's. ``w`` writes a line."""
    w(indent + f"mc = {margin}")
    w(indent + f"mp = {prev}")
    w(indent + f"{prev} = mc")
    # selects, not max(): numba's max() of floats carries NaN tests, and the crossing
    # parts then cost half as much again (bench_kernel_revision --search)
    w(indent + f"{local} = ((mc if mc > 0.0 else 0.0) + (mp if mp > 0.0 else 0.0)) / "
               f"(abs(mc) + abs(mp) + {CROSSING_FLOOR:.1e})")
    return local


def task_head(w, names):
    """Emit the head of one task of the generated task loop (``for c in ...``): its
    record, first candidate, width and transient, and the record's run-time parameters
    as locals ``p_<name>`` (``names``: in ``P``'s column order); ``w`` writes a line.
    The ferry's and the strip kernels' one form."""
    w(I2 + "rec = tasks[c, 0]")
    w(I2 + "lo = tasks[c, 1]")
    w(I2 + "cw = tasks[c, 2] - lo")
    w(I2 + "n_tr = n_transient[rec]")
    for k, name in enumerate(names):
        w(I2 + f"p_{name} = P[rec, {k}]")


class _Rows:
    """Row offsets in the per-chunk buffer."""

    def __init__(self):
        self.n = 0

    def take(self, k=1):
        r = self.n
        self.n += k
        return r


class _Kernel:
    """What the stages of one generated kernel share: the layout's structure, the rows
    of the per-chunk buffer (``R_*``: a row each, or a list of rows, of ``CHUNK`` lanes
    and a cache line of padding)
    and the source lines written so far (``w``)."""

    def __init__(self, layout, record, chunk, precision):
        if precision not in PRECISIONS:
            raise ValueError(f"precision {precision!r}: choose one of {', '.join(PRECISIONS)}")
        self.f32 = precision == "f32"
        self.record, self.chunk = record, chunk
        L = self.layout = layout
        self.n, self.m = L.plant.n_states, L.plant.n_dof
        acts, outs, filts = self.acts, self.outs, self.filts = L.actuators, L.outputs, L.filters
        self.accs = accumulators(L.metrics)
        self.need = {q for _, q in self.accs}
        ctrl = self.ctrl = L.controllers
        self.has_i = [any("i" in ci.terms for ci in c.inputs) for c in ctrl]
        self.has_d = [any("d" in ci.terms for ci in c.inputs) for c in ctrl]
        self.d_outputs = sorted({outs.index(L.output(ci.output)) for c in ctrl for ci in c.inputs
                                 if "d" in ci.terms})
        self.flow = [a.flow_velocity is not None for a in acts]
        self.slots = L.gain_slots()
        # per-candidate sizes (layout.design): gains columns after the controller gains;
        # each sized actuator's per-lane values in rows of their own (after R_G: not reset)
        self.dcol = {(ai, q): len(self.slots) + k for k, (ai, q) in enumerate(L.design_slots())}
        rows = _Rows()
        self.R_X = rows.take(self.n)
        self.R_ANG = [rows.take() for _ in acts]
        self.R_I = [rows.take() if self.has_i[k] else None for k in range(len(acts))]
        self.R_D = [rows.take() if self.has_d[k] else None for k in range(len(acts))]
        self.R_EP = {oi: rows.take() for oi in self.d_outputs}
        self.R_DEAD = rows.take()
        self.R_Z = [rows.take(len(f.den) - 1) for f in filts]
        self.R_ATAN = [rows.take() if self.flow[k] else None for k in range(len(acts))]
        self.R_ACC = rows.take(len(self.accs))
        self.R_G = rows.take(len(self.slots))
        self.R_SZ = {}
        for (ai, q) in self.dcol:
            keys = ("sa", "sg", "sird", "sich", "sdq", "sdi") if q == "area" else ("srm", "sr")
            for key in keys:
                self.R_SZ[(key, ai)] = rows.take()
        # each condition quantity that a kept metric reduces: its margin at the previous
        # step (not reset after the transient; the crossing-time fractions)
        self.R_MP = {q: rows.take() for q in sorted(self.need)
                     if q.startswith("act:") and q.rsplit(":", 1)[1] in CROSSING_QUANTITIES}
        self.n_buf = rows.n
        self.ovar = {o.name: f"y{oi}" for oi, o in enumerate(outs)}
        self.xs = [f"x{i}" for i in range(self.n)]
        self.lines = []
        self.w = self.lines.append

    def buf(self, row, off=0):
        """The buffer cell of lane j in ``row`` + ``off``."""
        return f"b[{row + off} * STRIDE + j]"

    def gain_row(self, ai, ii, t):
        return self.R_G + self.slots.index((ai, ii, t))

    def size(self, key, ai, param):
        """The per-lane local of a sized actuator, else its run-time parameter."""
        return f"{key}{ai}" if (key, ai) in self.R_SZ else f"p_a{ai}_{param}"

    def rise(self, ai):
        """The hull's displacement at actuator ``ai`` towards the surface [m]."""
        return _linear(self.acts[ai].immersion, self.xs, f"p_am_{ai}")

    def lines_at(self, indent, lines):
        for ln in lines:
            self.w(indent + ln)


def _header(g):
    """The module, the task loop, the run-time parameters and the per-chunk buffer."""
    w = g.w
    w("import math")
    w("import numba")
    w("import numpy as np")
    w("from optiride.kernel_support import atan_inline as _atan")
    w("from optiride.actuators import ATAN_P, ATAN_Q")
    w(f"CHUNK = {int(g.chunk)}")
    # the buffer's rows one cache line longer than a chunk: at a stride of 64 doubles
    # (512 bytes) the rows of one lane fall into an eighth of the L1 cache's sets, which
    # 64 rows fill and more rows thrash; 9 lines apart they spread over every set
    # (docs/performance.md: the crossing-time fractions' cost)
    w(f"STRIDE = {int(g.chunk) + (16 if g.f32 else 8)}")
    w("_AP0, _AP1, _AP2, _AP3, _AP4 = ATAN_P")
    w("_AQ0, _AQ1, _AQ2, _AQ3, _AQ4 = ATAN_Q")
    w("")
    # No fastmath: 'contract' alone (fused multiply-adds) ran 1.15-1.25x faster, but a
    # rounding change flips rate- and stroke-limit decisions of saturating controllers,
    # and their metrics then moved by up to 0.2 % (fl_angle_mean_rad against the stored
    # fixture of tests/test_layout.py), so the kernel would no longer equal the plain
    # reference loop to 1e-9.
    w("@numba.njit(nogil=True, cache=True, error_model='numpy')")
    w(f"def step_tasks({_ARGS}, tasks):")
    w(I1 + "n_steps = force_out.shape[1]")
    w(I1 + "n_tasks = tasks.shape[0]")
    # one task = one chunk of candidates on one sea record: the records' tasks share the
    # threads, so a population whose chunks do not divide evenly among the threads is
    # balanced over the records instead
    w(I1 + "for c in range(n_tasks):")
    task_head(w, parameter_names(g.layout))
    w(I2 + f"b = np.zeros({g.n_buf} * STRIDE{', dtype=np.float32' if g.f32 else ''})")
    if g.f32:
        w(I2 + f"ba = np.zeros({max(len(g.accs), 1)} * CHUNK)")


def _candidates(g):
    """Each candidate's gains, sizes and initial angles into its lane of the buffer."""
    w, buf, acts = g.w, g.buf, g.acts
    w(I2 + "for j in range(cw):")
    if not g.slots and not acts:
        w(I3 + "pass")
    # gains pre-multiplied by the sign and the PID coefficients: s (kp e + I + D) =
    # (s kp) e + (s I) + (s D) exactly, with the integrator and derivative kept signed.
    for gi, (ai, ii, t) in enumerate(g.slots):
        sign = f"p_a{ai}_sign"
        src = f"gains[lo + j, {gi}]"
        if t == "p":
            expr = f"{sign} * {src}"
        elif t == "i":
            expr = f"{sign} * (p_dt * {src})"
        elif t == "d":
            expr = f"{sign} * (p_d_b * {src})"
        else:
            expr = src
        w(I3 + f"{buf(g.R_G + gi)} = {expr}")
    # sizes: lift ~ A (eq. 15), chord and emergence ramp ~ sqrt(A / A_0), the drag's
    # profile part ~ A and induced part ~ 1 / A (fixed aspect ratio); rate step = rate dt
    for (ai, q), col in g.dcol.items():
        src = f"gains[lo + j, {col}]"
        if q == "area":
            inv_ramp, inv_chord = EMERGENCE.sized_sources(ai, acts[ai], "ra")
            w(I3 + f"ra = {src} / p_a{ai}_A0")
            w(I3 + f"{buf(g.R_SZ[('sa', ai)])} = {src}")
            w(I3 + f"{buf(g.R_SZ[('sg', ai)])} = p_a{ai}_g * ra")
            w(I3 + f"{buf(g.R_SZ[('sird', ai)])} = {inv_ramp}")
            w(I3 + f"{buf(g.R_SZ[('sich', ai)])} = {inv_chord}")
            w(I3 + f"{buf(g.R_SZ[('sdq', ai)])} = p_a{ai}_dq * ra")
            w(I3 + f"{buf(g.R_SZ[('sdi', ai)])} = p_a{ai}_di / ra")
        else:
            w(I3 + f"{buf(g.R_SZ[('srm', ai)])} = {src}")
            w(I3 + f"{buf(g.R_SZ[('sr', ai)])} = {src} * p_dt")
    for ai in range(len(acts)):
        bias = buf(g.gain_row(ai, None, "bias")) if g.ctrl[ai].bias else "0.0"
        w(I3 + f"{buf(g.R_ANG[ai])} = min(max({bias}, p_a{ai}_lo), p_a{ai}_hi)")


def _step_inputs(g):
    """The step loop's head: the accumulators reset at the end of the transient, and the
    step's open-loop inputs (wave forces, each actuator's elevation and what its physics
    reads)."""
    w = g.w
    # One step loop: writing it twice, the transient without the accumulators, saved a
    # few per cent of the run but about doubled numba's compile time, paid on every
    # first run of a layout.
    w(I2 + "for k in range(n_steps):")
    w(I3 + "if k == n_tr:")
    w(I4 + f"for r in range({g.R_ACC} * STRIDE, {g.R_G} * STRIDE):")
    w(I4 + "    b[r] = 0.0")
    if g.f32:
        w(I4 + f"for r in range({len(g.accs)} * CHUNK):")
        w(I4 + "    ba[r] = 0.0")
    for d in range(g.m):
        w(I3 + f"fo{d} = force_out[rec, k, {d}]")
        w(I3 + f"fm{d} = force_mid[rec, k, {d}]")
    for ai, a in enumerate(g.acts):
        w(I3 + f"eta{ai} = eta[rec, k, {ai}]")
        for term in PHYSICS:
            g.lines_at(I3, term.input_source(ai, a))


def _flow_angles(g):
    """Step 1, first part: each foil's flow angle atan(v / U) (eq. 17), in a pass of its
    own over the lanes (a vectorised Cephes arctan, the rare lanes beyond its first
    branch redone with the full function)."""
    w = g.w
    for ai, a in enumerate(g.acts):
        if not g.flow[ai]:
            continue
        xr = _linear(a.flow_velocity, [g.buf(g.R_X, i) for i in range(g.n)],
                     f"p_av_{ai}")
        xr = ORBITAL.flow_source(ai, a, xr)     # the water's own vertical velocity
        w(I3 + "beyond = 0")
        w(I3 + "for j in range(cw):")
        w(I4 + f"xr = ({xr}) * p_inv_u")
        w(I4 + "ax = abs(xr)")
        w(I4 + "a = ax * ax")
        w(I4 + "p = (((_AP0 * a + _AP1) * a + _AP2) * a + _AP3) * a + _AP4")
        w(I4 + "q = ((((a + _AQ0) * a + _AQ1) * a + _AQ2) * a + _AQ3) * a + _AQ4")
        w(I4 + "r = ax * (q + a * p) / q")
        w(I4 + f"{g.buf(g.R_ATAN[ai])} = r if xr >= 0.0 else -r")
        w(I4 + "beyond |= 1 if ax > 0.66 else 0")
        w(I3 + "if beyond:")
        w(I4 + "for j in range(cw):")
        w(I4 + f"    xr = ({xr}) * p_inv_u")
        w(I4 + "    if abs(xr) > 0.66:")
        w(I4 + f"        {g.buf(g.R_ATAN[ai])} = _atan(xr)")


def _lane_state(g):
    """The lane loop over the chunk's candidates: the state, the angles, the sizes."""
    w, buf = g.w, g.buf
    w(I3 + "for j in range(cw):")
    for i in range(g.n):
        w(J + f"x{i} = {buf(g.R_X, i)}")
    for ai in range(len(g.acts)):
        w(J + f"old{ai} = {buf(g.R_ANG[ai])}")
    for (key, ai), row in g.R_SZ.items():
        w(J + f"{key}{ai} = {buf(row)}")


def _actuators(g):
    """Step 1: each actuator's submergence, effective incidence (eq. 17), lift (eq. 15
    through its lift curve, cavity lift factor and lift fraction); their forces."""
    w = g.w
    for ai, a in enumerate(g.acts):
        w(J + f"h{ai} = p_a{ai}_h0 + eta{ai} - ({g.rise(ai)})")
        inc = _linear(a.incidence, g.xs, f"p_ai_{ai}")
        if inc == "0.0":
            aoa = f"old{ai}"
        elif inc.startswith("-") and " " not in inc:    # one term, -x: eq. 17's -x5
            aoa = f"old{ai} - {inc[1:]}"
        else:
            aoa = f"old{ai} + ({inc})"
        if g.flow[ai]:
            aoa = f"({aoa} - {g.buf(g.R_ATAN[ai])})"
        w(J + f"aoa{ai} = {aoa}")
        lines, ea = STALL.curve_source(ai, a, f"aoa{ai}", f"aoa{ai}", f"ea{ai}")
        g.lines_at(J, lines)
        g.lines_at(J, CAVITY_LIFT.factor_source(ai, a, SMITH.head_source(ai, a, g.rise(ai))))
        cav = CAVITY_LIFT.factor_suffix(ai, a)
        g.lines_at(J, EMERGENCE.fraction_source(ai, a, g.size("sird", ai, "ird"),
                                                g.size("sich", ai, "ich")))
        w(J + f"l{ai} = {EMERGENCE.lift_source(ai, a, g.size('sg', ai, 'g'), ea, cav)}")
    for d in range(g.m):
        w(J + f"fa{d} = " + _force_terms(g.acts, d, "l"))


def _outputs(g):
    """Step 2: the measured outputs from the state and the total force at t_k; a lane
    whose watched output leaves its bound is dead from here on."""
    w = g.w
    fvars = [f"(fo{d} + fa{d})" for d in range(g.m)]
    for oi, o in enumerate(g.outs):
        cx = _linear(o.c, g.xs, f"p_oc_{oi}")
        df = _linear(o.d, fvars, f"p_od_{oi}")
        expr = cx if df == "0.0" else (df if cx == "0.0" else f"{cx} + {df}")
        w(J + f"y{oi} = {expr}")
    watch = [oi for oi, o in enumerate(g.outs) if o.diverge_above is not None]
    cond = " or ".join(f"not abs(y{oi}) < p_olim_{oi}" for oi in watch) or "False"
    w(J + f"dead = {g.buf(g.R_DEAD)} > 0.5 or {cond}")
    w(J + f"{g.buf(g.R_DEAD)} = 1.0 if dead else 0.0")


def _filters(g):
    """Step 3: the filters (modal form). They feed only metrics and histories, so a
    filter whose output neither needs is not stepped (its state stays 0)."""
    w, buf = g.w, g.buf
    for fi, f in enumerate(g.filts):
        if not (g.record or f"filt:{f.name}" in g.need):
            continue
        k = len(f.den) - 1
        inp = g.ovar[f.input]
        for i in range(k):
            w(J + f"z{fi}_{i} = {buf(g.R_Z[fi], i)}")
        w(J + f"w{fi} = p_fd_{fi} * {inp}" + "".join(f" + p_fo_{fi}_{i} * z{fi}_{i}" for i in range(k)))
        ents = _block_entries(k)
        for i in range(k):
            row = [(a, b2) for a, b2 in ents if a == i]
            terms = " + ".join(f"p_fs_{fi}_{a}_{b2} * z{fi}_{b2}" for a, b2 in row)
            w(J + f"{buf(g.R_Z[fi], i)} = {terms} + p_fq_{fi}_{i} * {inp}")


def _controllers(g):
    """Step 4: each controller's command; the actuator's servo step with its rate and
    amplitude limits; the integrator's back-calculation."""
    w, buf, outs, L = g.w, g.buf, g.outs, g.layout
    for oi in g.d_outputs:
        w(J + f"de{oi} = y{oi} - {buf(g.R_EP[oi])}")
    for ai, c in enumerate(g.ctrl):
        if g.has_d[ai]:
            dsum = " + ".join(f"{buf(g.gain_row(ai, ii, 'd'))} * de{outs.index(L.output(ci.output))}"
                              for ii, ci in enumerate(c.inputs) if "d" in ci.terms)
            w(J + f"dn{ai} = p_d_a * {buf(g.R_D[ai])} + {dsum}")
        parts = [f"{buf(g.gain_row(ai, ii, 'p'))} * {g.ovar[ci.output]}"
                 for ii, ci in enumerate(c.inputs) if "p" in ci.terms]
        if g.has_i[ai]:
            parts.append(buf(g.R_I[ai]))
        if g.has_d[ai]:
            parts.append(f"dn{ai}")
        core = " + ".join(parts) if parts else "0.0"
        if c.bias:
            core = f"{buf(g.gain_row(ai, None, 'bias'))} + ({core})"
        w(J + f"cmd = {core}")
        w(J + f"stp = (cmd - old{ai}) * p_a{ai}_lag")
        rs = g.size("sr", ai, "r")
        pre = f"act:{L.actuators[ai].name}:"
        if pre + "rate" in g.need:      # the limits' margins (actuators.actuator_margins)
            w(J + f"mr{ai} = abs(stp) - {rs}")
        w(J + f"nw = old{ai} + min(max(stp, -{rs}), {rs})")
        if pre + "amp" in g.need:
            w(J + f"ma{ai} = max(nw - p_a{ai}_hi, p_a{ai}_lo - nw)")
        w(J + f"new{ai} = min(max(nw, p_a{ai}_lo), p_a{ai}_hi)")
        if g.has_i[ai]:
            isum = " + ".join(f"{buf(g.gain_row(ai, ii, 'i'))} * {g.ovar[ci.output]}"
                              for ii, ci in enumerate(c.inputs) if "i" in ci.terms)
            w(J + f"{buf(g.R_I[ai])} += {isum} + p_k_t * ((new{ai} - old{ai}) * p_a{ai}_ilag - (cmd - old{ai}))")
        if g.has_d[ai]:
            w(J + f"{buf(g.R_D[ai])} = dn{ai}")


def _quantities(g):
    """{quantity: source expression} of every quantity the layout has at t_k, writing
    the lines of those the kept metrics need (wetness, cavitation margin, drag)."""
    w, need = g.w, g.need
    qexpr = {}
    for oi, o in enumerate(g.outs):
        qexpr[f"out:{o.name}"] = f"y{oi}"
    for fi, f in enumerate(g.filts):
        qexpr[f"filt:{f.name}"] = f"w{fi}"
    for ai, a in enumerate(g.acts):
        pre = f"act:{a.name}:"
        wanted = {q[len(pre):] for q in need if q.startswith(pre)}
        if wanted:
            w(J + f"wet{ai} = h{ai} > 0.0")
        for term in PHYSICS:
            g.lines_at(J, term.quantity_lines(ai, a, wanted, g.rise(ai)))
            qexpr.update({pre + q: e for q, e in term.quantity_sources(ai, a).items()})
        qexpr.update({pre + "angle": f"old{ai}", pre + "step": f"(new{ai} - old{ai})",
                      pre + "lift": f"l{ai}", pre + "aoa": f"aoa{ai}"})
        # the condition quantities: the part of the step their margin is > 0, from the
        # margin now and at the previous step (``optiride.metrics.crossing_portion``)
        margins = {"amp": f"ma{ai}", "rate": f"mr{ai}", "dry": f"(-h{ai})"}
        for term in PHYSICS:
            margins.update(term.margin_sources(ai, a, lambda key, p, ai=ai: g.size(key, ai, p)))
        for q, m in margins.items():
            if m == "0.0":              # structurally never (a flap's cavitation)
                qexpr[pre + q] = "0.0"
            elif pre + q in g.R_MP:
                qexpr[pre + q] = crossing(w, J, g.buf(g.R_MP[pre + q]), m, f"cq{ai}_{q}")
            else:                       # no kept metric reduces it
                qexpr[pre + q] = f"(1.0 if {m} > 0.0 else 0.0)"
        # added resistance D = dq f + di L^2 [kN] (optiride.drag), its power D U [kW]
        if pre + "drag" in need or pre + "drag_power" in need:
            frac = EMERGENCE.wetted_source(ai, a)
            w(J + f"dr{ai} = {g.size('sdq', ai, 'dq')} * {frac} + {g.size('sdi', ai, 'di')} * (l{ai} * l{ai})")
            g.lines_at(J, CAVITY_LIFT.drag_source(ai, a))
        qexpr[pre + "drag"] = f"dr{ai}"
        qexpr[pre + "drag_power"] = f"(dr{ai} * p_a{ai}_du)"
        qexpr[pre + "area"] = g.size("sa", ai, "A0")
        qexpr[pre + "rate_max"] = g.size("srm", ai, "rm")
    return qexpr


def _accumulators(g):
    """The metrics' running reductions of the quantities at t_k, the histories when
    recording, and the angles and outputs kept for the next step."""
    w, buf = g.w, g.buf
    qexpr = _quantities(g)
    for k, (op, q) in enumerate(g.accs):
        if q not in qexpr:
            raise ValueError(f"metric quantity {q!r}: not a quantity of this layout")
        e = qexpr[q]
        if e == "0.0":               # structurally zero (a flap's cavitation): stays 0
            continue
        accumulate(w, J, op, buf(g.R_ACC + k), e)
    if g.record:
        w(J + "if not dead:")
        w(J + "    col = lo + j")
        sig = []
        sig += [f"y{oi}" for oi, o in enumerate(g.outs) if o.history]
        sig += [f"w{fi}" for fi, f in enumerate(g.filts) if f.history]
        sig += [f"x{2 * d}" for d in range(g.m)]
        for ai in range(len(g.acts)):
            sig += [f"old{ai}", f"aoa{ai}", f"l{ai}", f"h{ai}"]
        for s, v in enumerate(sig):
            w(J + f"    hist[rec, {s}, k, col] = {v}")
    for ai in range(len(g.acts)):
        w(J + f"{buf(g.R_ANG[ai])} = new{ai}")
    for oi in g.d_outputs:
        w(J + f"{buf(g.R_EP[oi])} = y{oi}")


def _plant(g):
    """Step 5: one ZOH step under the wave force at mid-step and the actuators' force
    over the step, the angle's ramp averaged (trapezoid) through the lift curve."""
    w = g.w
    for ai, a in enumerate(g.acts):
        mid = f"(aoa{ai} + 0.5 * (new{ai} - old{ai}))"
        lines, mid = STALL.curve_source(ai, a, mid, f"am{ai}", f"em{ai}")
        g.lines_at(J, lines)
        cav = CAVITY_LIFT.factor_suffix(ai, a)          # the factor held over the step
        w(J + f"lm{ai} = {EMERGENCE.lift_source(ai, a, g.size('sg', ai, 'g'), mid, cav)}")
    for d in range(g.m):
        w(J + f"u{d} = fm{d} + ({_force_terms(g.acts, d, 'lm')})")
    for i in range(g.n):
        terms = [f"p_ad_{i}_{j} * x{j}" for j in range(g.n)] + [f"p_bd_{i}_{d} * u{d}" for d in range(g.m)]
        w(J + f"{g.buf(g.R_X, i)} = " + " + ".join(terms))


def _results(g):
    """The f32 kernel's block sums into float64, and each lane's results out."""
    w, buf, accs = g.w, g.buf, g.accs
    if g.f32 and accs:
        # f32: the step loop accumulates in float32 rows of the buffer, emptied into the
        # float64 ``ba`` every F32_BLOCK steps and at the last step. A float64
        # accumulator in the loop mixed the widths, and LLVM then vectorised the
        # whole loop at 8 lanes instead of 16 (bench/bench_study.py: f32_over_f64).
        # A block sum of F32_BLOCK terms is within F32_BLOCK * 2**-24 = 4e-6 of its
        # exact value; the counts (sums of 0 and 1) are exact.
        w(I3 + f"if (k + 1) % {F32_BLOCK} == 0 or k == n_steps - 1:")
        w(I4 + "for j in range(cw):")
        for k, (op, q) in enumerate(accs):
            src, dst = buf(g.R_ACC + k), f"ba[{k} * CHUNK + j]"
            if op == "maxabs":
                w(I4 + f"    {dst} = max({dst}, {src})")
            else:
                w(I4 + f"    {dst} += {src}")
            w(I4 + f"    {src} = 0.0")
    w(I2 + "for j in range(cw):")
    w(I3 + f"diverged_out[rec, lo + j] = {buf(g.R_DEAD)} > 0.5")
    w(I3 + f"for a in range({len(accs)}):")
    if g.f32:
        w(I4 + "acc_out[rec, lo + j, a] = ba[a * CHUNK + j]")
    else:
        w(I4 + f"acc_out[rec, lo + j, a] = b[({g.R_ACC} + a) * STRIDE + j]")
    # The threads are not in this source: ``optiride.kernel_threads`` runs step_tasks
    # over the tasks on numba's threads through a function pointer, one parallel
    # wrapper for every layout (numba compiled the whole loop with parallel=True 1.4-2.3
    # times as slowly, and a wrapper generated here recompiled the loop inside its
    # parallel region; bench/bench_compile.py).


#: The generator's stages, in the order they write the source: the reference loop's
#: numbered steps (``optiride.reference``: 1 actuators, 2 outputs, 3 filters,
#: 4 controllers, 5 plant) inside the step and lane loops, the metrics' accumulators
#: between 4 and 5 (the quantities at t_k).
STAGES = (_header, _candidates, _step_inputs, _flow_angles, _lane_state, _actuators, _outputs,
          _filters, _controllers, _accumulators, _plant, _results)


def generate_source(layout, record, chunk=CHUNK, precision="f64"):
    """The Python source of the kernel for ``layout`` (with history stores when
    ``record``) over chunks of ``chunk`` candidates: a serial function ``step_tasks``
    over the rows of a task table (see the module doc; ``get_kernel`` runs it on the
    threads), written by the ``STAGES`` in turn. ``precision``: "f64", or "f32" for
    the state and its arithmetic in single precision (``_single_precision``: the
    inputs are passed as float32, every literal is a float32 constant) with the
    accumulators' float32 sums over blocks of ``F32_BLOCK`` steps added into a float64
    buffer of their own."""
    g = _Kernel(layout, record, chunk, precision)
    for stage in STAGES:
        stage(g)
    source = "\n".join(g.lines) + "\n"
    return _single_precision(source) if g.f32 else source


_FLOAT = re.compile(r"(?<![\w.])(\d+\.\d*(?:[eE][-+]?\d+)?)")


def _single_precision(source):
    """The f32 kernel from its source: every float literal of the function's body
    becomes a module-level float32 constant (numba types a literal as float64, which
    would promote the arithmetic), and the arctan coefficients are float32."""
    head, sep, body = source.partition("@numba.njit")
    consts = {}

    def named(m):
        name = "_F32_" + m.group(1).replace(".", "_").replace("-", "m").replace("+", "")
        consts[name] = m.group(1)
        return name

    body = _FLOAT.sub(named, body)
    head = head.replace("_AP0, _AP1, _AP2, _AP3, _AP4 = ATAN_P",
                        "_AP0, _AP1, _AP2, _AP3, _AP4 = (np.float32(v) for v in ATAN_P)")
    head = head.replace("_AQ0, _AQ1, _AQ2, _AQ3, _AQ4 = ATAN_Q",
                        "_AQ0, _AQ1, _AQ2, _AQ3, _AQ4 = (np.float32(v) for v in ATAN_Q)")
    defs = "".join(f"{k} = np.float32({v})\n" for k, v in sorted(consts.items()))
    return head + defs + "\n" + sep + body


def _force_terms(acts, d, var):
    """Source of the generalised force on DOF d from the actuators' lifts ``<var><ai>``."""
    terms = []
    for ai, a in enumerate(acts):
        code = _code(a.force[d])
        if code == 0:
            continue
        t = f"{var}{ai}" if code in (1, 3) else f"p_af_{ai}_{d} * {var}{ai}"
        neg = code == 3
        if not terms:
            terms.append(f"-{t}" if neg else t)
        else:
            terms.append(f" - {t}" if neg else f" + {t}")
    return "".join(terms) if terms else "0.0"


# -- compile and cache ---------------------------------------------------------------
def _cache_dir():
    """Where generated kernels are written: $OPTIRIDE_KERNEL_CACHE, else
    ~/.cache/optiride/kernels (XDG_CACHE_HOME honoured), else a temporary folder."""
    env = os.environ.get("OPTIRIDE_KERNEL_CACHE")
    base = Path(env) if env else Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "optiride" / "kernels"
    for folder in (base, Path(tempfile.gettempdir()) / f"optiride-kernels-{os.getuid() if hasattr(os, 'getuid') else 0}"):
        try:
            folder.mkdir(parents=True, exist_ok=True)
            probe = folder / f".probe.{os.getpid()}"    # its own: processes share the folder
            probe.write_text("")
            probe.unlink()
            return folder
        except OSError:
            continue
    raise OSError("no writable folder for the generated kernels (set OPTIRIDE_KERNEL_CACHE)")


_LOADED = {}
#: (id(layout), record, chunk) -> (layout, kernel): skips regenerating the source on
#: every call with a layout already seen (the layout is kept, so its id stays its own).
_BY_LAYOUT = {}


def atan_array(x):
    """Vector form of the kernel's inlined arctan (for tests)."""
    from .kernel_support import atan_array as fn

    return fn(np.ascontiguousarray(x, dtype=float))


def import_generated(source, name):
    """The module of generated kernel ``source``, written (atomically) to the kernel cache
    folder as ``name``.py and imported under ``name`` (numba's on-disk cache locates its
    compiled functions by that module's file)."""
    _prefer_512_bit_vectors()
    path = _cache_dir() / f"{name}.py"
    if not path.exists() or path.read_text() != source:
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        tmp.write_text(source)
        os.replace(tmp, path)
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def get_kernel(layout, record=False, chunk=CHUNK, precision="f64"):
    """The compiled kernel for ``layout``'s structure over chunks of ``chunk`` candidates
    in ``precision`` (generated and compiled, or loaded from the caches, on first use in
    a process)."""
    seen = _BY_LAYOUT.get((id(layout), bool(record), chunk, precision))
    if seen is not None and seen[0] is layout:     # the same layout object: its kernel
        return seen[1]
    source = generate_source(layout, bool(record), chunk, precision)
    key = hashlib.sha256(f"{GENERATOR_VERSION}\n{source}".encode()).hexdigest()[:20]
    if key in _LOADED:
        _BY_LAYOUT[(id(layout), bool(record), chunk, precision)] = (layout, _LOADED[key])
        return _LOADED[key]
    module = import_generated(source, f"optiride_kernel_{key}")
    from .kernel_threads import ThreadedKernel

    fn = ThreadedKernel(module.step_tasks)
    _LOADED[key] = fn
    _BY_LAYOUT[(id(layout), bool(record), chunk, precision)] = (layout, fn)
    return fn


__all__ = ["ACTUATOR_PARAMETERS", "CHUNK", "F32_BLOCK", "PRECISIONS", "STAGES", "VECTOR",
           "VECTOR_F32", "actuator_values", "chunk_bounds",
           "register_bits", "task_head", "task_table",
           "generate_source", "get_kernel", "history_signals", "parameter_names",
           "parameter_values", "vector_lanes"]
