"""The compiled kernel of a strip-surface loop (``optiride.strip_layout``), generated for
its structure: the discrete loop of that module's doc, stepped over chunks of candidates.

As ``optiride.kernel`` does for a ferry layout: the source is written for the
structure (DOFs, strips, which physics objects are present, the pitch columns, the
accumulators the metrics need), every number is a run-time parameter
(``optiride.strip_layout.parameters``, one row of ``P`` per sea record), the source's
hash is its cache key, numba compiles it (its on-disk cache keeps the machine code), and
``optiride.kernel_threads`` runs its serial ``step_tasks`` over a task table (a chunk of
candidates on one record) on numba's threads. The arguments keep that module's
contract: ``gains[n, n_gains]``, ``P[n_records, n_params]``, ``force_out`` and
``force_mid[n_records, n_steps, n_dof]`` (the wave's generalised forces at t_k and
t_k + dt/2), ``eta[n_records, n_steps, n_strips]`` (here the sea's transverse velocity
at each strip [m/s]), ``wvel[n_records, n_steps, 1]`` (at the reference strip), ``head``
(unused), ``n_transient[n_records]``, ``acc_out[n_records, n, n_acc]``
(``optiride.metrics.accumulators``), ``diverged_out[n_records, n]``, ``hist`` (unused),
``tasks``. Every operation that feeds back is written in the reference's order
(``optiride.roll.sim.reference_run``), and both use the same arctan
(``optiride.actuators.atan``), so the two agree to rounding.
"""

from __future__ import annotations

import hashlib

import numpy as np

from .kernel import CHUNK, accumulate, import_generated, task_head, task_table
from .metrics import accumulators, finalise
from .strip_layout import DIVERGE_ROLL, parameter_names, parameters

#: Part of the cache key with the generated source.
GENERATOR_VERSION = 1


def generate_source(layout, names, chunk=CHUNK):
    """The Python source of the kernel of ``layout`` whose run-time parameters are
    ``names`` (``optiride.strip_layout.parameter_names``), over chunks of ``chunk``."""
    s = layout.surface
    pl = layout.plant
    n, m = pl.n_states, pl.n_dof
    S, P = s.n_strips, s.n_pitch
    accs = accumulators(layout.metrics)
    need = {q for _, q in accs}
    jl, fa, law, servo = s.unsteady, s.flow_angle, s.pitch_law, s.servo
    # rows of the per-chunk buffer
    row = {"x": 0}
    r = n
    if jl is not None:
        row["jo"] = r
        r += jl.n_poles * S
    row["i"], row["f"], row["th"] = r, r + 1, r + 2
    r += 2 + P
    # the previous step's strip force, incidence and signal (mid-step extrapolation)
    row["qp"], row["ap"], row["ep"] = r, r + m, r + m + S
    r += m + S + 1
    row["dead"] = r
    r += 1
    row["acc"] = r
    r += len(accs)
    row["g"] = r
    terms = s.gain_terms
    r += len(terms)
    n_buf = r

    def buf(k):
        return f"b[{k} * CHUNK + j]"

    def gain(t):
        return buf(row["g"] + terms.index(t))

    lines = []
    w = lines.append
    I1, I2, I3, I4 = "    ", "        ", "            ", "                "
    w("import math")
    w("import numba")
    w("import numpy as np")
    w("from optiride.kernel_support import atan_inline as _atan")
    w(f"CHUNK = {int(chunk)}")
    w("")
    w("@numba.njit(nogil=True, cache=True, error_model='numpy')")
    w("def step_tasks(gains, P, force_out, force_mid, eta, wvel, head, n_transient, acc_out, "
      "diverged_out, hist, tasks):")
    w(I1 + "n_steps = force_out.shape[1]")
    w(I1 + "for c in range(tasks.shape[0]):")
    task_head(w, names)
    w(I2 + f"b = np.zeros({n_buf} * CHUNK)")
    w(I2 + "for j in range(cw):")
    for gi in range(len(terms)):
        w(I3 + f"{buf(row['g'] + gi)} = gains[lo + j, {gi}]")
    w(I2 + "for k in range(n_steps):")
    w(I3 + "if k == n_tr:")
    w(I4 + f"for r in range({row['acc']} * CHUNK, {row['g']} * CHUNK):")
    w(I4 + "    b[r] = 0.0")
    for d in range(m):
        w(I3 + f"fo{d} = force_out[rec, k, {d}]")
        w(I3 + f"fm{d} = force_mid[rec, k, {d}]")
    for st in range(S):
        w(I3 + f"wv{st} = eta[rec, k, {st}]")
    if law is not None and not law.local:
        w(I3 + "wr = wvel[rec, k, 0]")
    w(I3 + "for j in range(cw):")
    J = I4
    for i in range(n):
        w(J + f"x{i} = {buf(i)}")
    rates = [f"x{pl.position(d) + 1}" for d in pl.dofs]     # q' of each DOF
    # 1. each strip's flow and flow angle
    for st in range(S):
        flow = " + ".join(f"p_fl_{st}_{d} * {rates[d]}" for d in range(m))
        w(J + f"v{st} = {flow} - wv{st}")
        w(J + f"t{st} = v{st} * p_inv_u")
        w(J + f"ph{st} = {fa.angle_source(f't{st}')}")
    # 2.-4. the pitch law, the PID, the pitch
    if law is not None and not law.local:
        ref = " + ".join(f"p_rf_{d} * {rates[d]}" for d in range(m))
        w(J + f"tr = ({ref} - wr) * p_inv_u")
        w(J + f"t0r = {fa.angle_source('tr')}")
    w(J + f"e = x{layout.signal_state}")
    w(J + f"fl = {buf(row['f'])}")
    w(J + "dterm = (e - fl) * p_itf")
    w(J + f"pid = {gain('kp')} * e + {gain('ki')} * {buf(row['i'])} + {gain('kd')} * dterm")
    w(J + "sat = False")
    w(J + "rl = False")
    for p in range(P):
        if law is None:
            w(J + f"cmd{p} = -pid")
        else:
            th0 = f"ph{p}" if law.local else "t0r"
            w(J + f"cmd{p} = {gain('w')} * {th0} - pid")
        w(J + f"cs{p} = min(max(cmd{p}, -p_amax), p_amax)")
        w(J + f"sat = sat | (cmd{p} > p_amax) | (cmd{p} < -p_amax)")
        if servo is not None:
            w(J + f"th{p} = {buf(row['th'] + p)}")
            w(J + f"sp{p} = (cs{p} - th{p}) * p_lag")
            w(J + f"rl = rl | (sp{p} > p_rs) | (sp{p} < -p_rs)")
            w(J + f"sp{p} = min(max(sp{p}, -p_rs), p_rs)")
        else:
            w(J + f"th{p} = cs{p}")
            w(J + f"sp{p} = th{p} - {buf(row['th'] + p)} if k > 0 else 0.0")
            w(J + f"rl = rl | (sp{p} > p_rs) | (sp{p} < -p_rs)")
    # 5. incidence, effective incidence, lift, forces
    w(J + "st = False")
    for st in range(S):
        w(J + f"al{st} = ph{st} - th{s.pitch_of(st)}")
        if jl is not None:
            xs = [buf(row["jo"] + jl.n_poles * st + jj) for jj in range(jl.n_poles)]
            w(J + f"ae{st} = {jl.effective_source(st, f'al{st}', xs)}")
        else:
            w(J + f"ae{st} = al{st}")
        w(J + f"st = st | (ae{st} > p_sa) | (ae{st} < -p_sa)")
        w(J + f"g{st} = p_lpa_{st} * ae{st}")
        for ln in fa.forces_source(f"g{st}", f"t{st}", st):
            w(J + ln)
    for d in range(m):
        w(J + f"q{d} = " + " + ".join(f"p_fo_{st}_{d} * fn{st}" for st in range(S)))
    # 6. outputs and the metrics' quantities
    for oi, o in enumerate(layout.outputs):
        cx = " + ".join(f"p_oc_{oi}_{i} * x{i}" for i in range(n))
        df = " + ".join(f"p_od_{oi}_{d} * (fo{d} + q{d})" for d in range(m))
        w(J + f"y{oi} = {cx} + {df}")
    q = {f"out:{o.name}": f"y{oi}" for oi, o in enumerate(layout.outputs)}
    pre = f"act:{s.name}:"
    if any(k.startswith(pre) for k in need):
        w(J + "thr = " + " + ".join(f"tt{st}" for st in range(S)))
        w(J + "drg = " + " + ".join(f"p_dc_{st} * (p_u2 + v{st} * v{st})" for st in range(S)))
        if s.local_pitch:
            w(J + "pw = " + " + ".join(f"abs(lf{st} * p_arm_{st} * (sp{st} * p_idt))"
                                       for st in range(S)))
        else:
            w(J + "tq = " + " + ".join(f"lf{st} * p_arm_{st}" for st in range(S)))
            w(J + "pw = abs(tq * (sp0 * p_idt))")
        w(J + "pk = " + _max_abs([f"th{p}" for p in range(P)]))
    q.update({pre + "thrust": "thr", pre + "drag": "drg", pre + "net_thrust": "(thr - drg)",
              pre + "pitch_power": "pw", pre + "angle_peak": "pk",
              pre + "rate": "(1.0 if rl else 0.0)", pre + "amp": "(1.0 if sat else 0.0)",
              pre + "stall": "(1.0 if st else 0.0)"})
    if s.local_pitch:
        q.update({f"{pre}angle:{p}": f"th{p}" for p in range(P)})
        q.update({f"{pre}step:{p}": f"sp{p}" for p in range(P)})
    else:
        q.update({pre + "angle": "th0", pre + "step": "sp0"})
    for k, (op, qn) in enumerate(accs):
        if qn not in q:
            raise ValueError(f"metric quantity {qn!r}: not a quantity of this loop")
        accumulate(w, J, op, buf(row["acc"] + k), q[qn])
    # 7. the step: plant (ZOH), lag states, integrator, filter, pitch; what they are
    # driven by taken at mid-step, extrapolated from this step and the last
    for d in range(m):
        w(J + f"qx{d} = {_mid(f'q{d}', buf(row['qp'] + d))}")
        w(J + f"{buf(row['qp'] + d)} = q{d}")
        w(J + f"u{d} = fm{d} + qx{d}")
    for i in range(n):
        t = [f"p_ad_{i}_{jj} * x{jj}" for jj in range(n)] + [f"p_bd_{i}_{d} * u{d}" for d in range(m)]
        w(J + f"n{i} = " + " + ".join(t))
    if jl is not None:
        for st in range(S):
            w(J + f"ax{st} = {_mid(f'al{st}', buf(row['ap'] + st))}")
            w(J + f"{buf(row['ap'] + st)} = al{st}")
            for jj in range(jl.n_poles):
                x = buf(row["jo"] + jl.n_poles * st + jj)
                w(J + f"{x} = {jl.update_source(st, jj, x, f'ax{st}')}")
    w(J + f"ex = {_mid('e', buf(row['ep']))}")
    w(J + f"{buf(row['ep'])} = e")
    w(J + f"{buf(row['i'])} = {buf(row['i'])} + p_dt * ex")
    w(J + f"{buf(row['f'])} = fl + p_fa * (ex - fl)")
    for p in range(P):
        if servo is not None:
            w(J + f"{buf(row['th'] + p)} = th{p} + sp{p}")
        else:
            w(J + f"{buf(row['th'] + p)} = th{p}")
    roll = f"n{pl.position(layout.roll_dof)}"
    fin = " + ".join(f"abs(n{i})" for i in range(n))
    # a diverged lane keeps stepping (its metrics become the penalties): no branch in
    # the lane loop, which stays one vectorised pass
    w(J + f"dead = ({buf(row['dead'])} > 0.5) | (not abs({roll}) <= {DIVERGE_ROLL!r}) "
      f"| (not ({fin}) < math.inf)")
    w(J + f"{buf(row['dead'])} = 1.0 if dead else 0.0")
    for i in range(n):
        w(J + f"{buf(i)} = n{i}")
    w(I2 + "for j in range(cw):")
    w(I3 + f"diverged_out[rec, lo + j] = {buf(row['dead'])} > 0.5")
    w(I3 + f"for a in range({len(accs)}):")
    w(I4 + f"acc_out[rec, lo + j, a] = b[({row['acc']} + a) * CHUNK + j]")
    return "\n".join(lines) + "\n"


def _mid(now, before):
    """Source of the mid-step value 1.5 now - 0.5 before (at the first step: now)."""
    return f"(1.5 * {now} - 0.5 * {before} if k > 0 else {now})"


def _max_abs(vars_):
    """Source of max(|v_0|, |v_1|, ...) (left to right)."""
    out = f"abs({vars_[0]})"
    for v in vars_[1:]:
        out = f"max({out}, abs({v}))"
    return out


_LOADED = {}
#: (id(layout), names, chunk) -> (layout, kernel): no new source for a layout already seen.
_BY_LAYOUT = {}


def get_kernel(layout, names, chunk=CHUNK):
    """The compiled kernel of ``layout`` (generated, or loaded from the caches)."""
    from .kernel_threads import ThreadedKernel

    seen = _BY_LAYOUT.get((id(layout), names, chunk))
    if seen is not None and seen[0] is layout:
        return seen[1]
    source = generate_source(layout, names, chunk)
    key = hashlib.sha256(f"strip {GENERATOR_VERSION}\n{source}".encode()).hexdigest()[:20]
    if key in _LOADED:
        _BY_LAYOUT[(id(layout), names, chunk)] = (layout, _LOADED[key])
        return _LOADED[key]
    module = import_generated(source, f"optiride_strip_kernel_{key}")
    fn = ThreadedKernel(module.step_tasks)
    _LOADED[key] = fn
    _BY_LAYOUT[(id(layout), names, chunk)] = (layout, fn)
    return fn


def run(layout, records, gains, threads=None):
    """Metrics {name: [n, n_records]} and diverged [n, n_records] (bool) of the
    candidates ``gains`` [n, n_gains] (``layout.gain_names``) on every record (all of
    one length and transient); a diverged run's metrics are the registry's
    penalties, an inactive surface's 0."""
    import numba

    gains = np.ascontiguousarray(np.atleast_2d(np.asarray(gains, float)))
    if gains.shape[1] != len(layout.gain_names):
        raise ValueError(f"gains: {gains.shape[1]} columns for {len(layout.gain_names)} "
                         f"({', '.join(layout.gain_names)})")
    n = gains.shape[0]
    recs = list(records)
    steps = {r.n_steps for r in recs}
    trans = {r.n_transient for r in recs}
    if len(steps) != 1 or len(trans) != 1:
        raise ValueError("records: every record needs the same steps and transient")
    names = parameter_names(layout, recs[0])
    values = [parameters(layout, r) for r in recs]
    if any(tuple(v) != names for v in values):
        raise ValueError("records: every record needs the same strips and outputs")
    P = np.array([[v[k] for k in names] for v in values])
    n_steps = steps.pop()
    force_out = np.ascontiguousarray(np.stack([r.force_out for r in recs]))
    force_mid = np.ascontiguousarray(np.stack([r.force_mid for r in recs]))
    wave_v = np.ascontiguousarray(np.stack([r.wave_v for r in recs]))
    wave_r = np.ascontiguousarray(np.stack([r.wave_vref for r in recs])[:, :, None])
    head = np.zeros((1, 1, 1))
    n_tr = np.array([r.n_transient for r in recs], dtype=np.int64)
    accs = accumulators(layout.metrics)
    threads = numba.get_num_threads() if threads is None else int(threads)
    tasks = task_table(n, len(recs), threads)
    n_pad = int(tasks[:, 2].max()) if tasks.size else n
    g = np.zeros((max(n_pad, n), gains.shape[1]))
    g[:n] = gains
    acc = np.zeros((len(recs), g.shape[0], max(len(accs), 1)))
    div = np.zeros((len(recs), g.shape[0]), dtype=np.bool_)
    hist = np.zeros((1, 1, 1, 1))
    kernel = get_kernel(layout, names)
    kernel(g, P, force_out, force_mid, wave_v, wave_r, head, n_tr, acc, div, hist, tasks)
    index = {a: i for i, a in enumerate(accs)}
    metrics = {}
    for ri in range(len(recs)):
        mm = finalise(layout.metrics, acc[ri, :n], index, n_steps - recs[ri].n_transient,
                      recs[ri].dt)
        for name, v in mm.items():
            metrics.setdefault(name, []).append(v)
    out = {k: np.stack(v, axis=1) for k, v in metrics.items()}
    diverged = div[:, :n].T.copy()
    for m in layout.metrics:
        out[m.name] = np.where(diverged, m.penalty, out[m.name])
    return out, diverged


__all__ = ["GENERATOR_VERSION", "generate_source", "get_kernel", "run"]
