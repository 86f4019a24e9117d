"""Robustness of a chosen controller: each actuator's loop broken at its input (the
command, before the servo), the other actuators' loops closed, linearised at the design
condition, with python-control.

The linear plant is ``optiride.freqdomain``'s continuous loop without its controllers:
the layout's heave-pitch state space with each fitted actuator's lift, lift = gain
(angle + inc . x) (eq. 15/17 linearised about the design speed; ``inc`` the incidence
the motion adds, which stays inside the plant), and the actuator's servo lag 1/(tau s +
1). Each controller is its continuous PID, angle command = sign C(s) y, C(s) = Kp +
Ki/s + Kd s/(Tf s + 1) over its inputs y (the layout's outputs). With M(s) = (servo x
controller) x plant, from the actuator commands to themselves, the loop of actuator i
is L_i = -T_ii, T the map from a command injected at the inputs to the returned command
with every loop but i closed (positive feedback, since M already carries the signs), so
that 1 + L_i = 0 marks instability in the usual negative-feedback convention.

Per loop: gain margin (factor and dB; inf when the phase never crosses -180 deg), phase
margin [deg] at the gain crossover, delay margin [s] (the smallest phase margin / its
crossover frequency over every crossover: the pure delay the loop tolerates), and the
sensitivity peak Ms = max |1 / (1 + L_i(j omega))| on a frequency grid. The sampled
loop's own delay (about one sample, 1/40 s at 40 Hz, and the hold's half sample) is not
in L_i: compare it with the delay margin. Saturation, emergence and cavitation are left
out (linear).
"""

from __future__ import annotations

import math

import numpy as np

#: Frequency grid of the sensitivity peak and the plots [rad/s].
OMEGA = np.logspace(-2, 2.5, 2000)


def plant_ss(layout, speed_ms, gains):
    """(A, B, C, D, acts) of the plant from the fitted actuators' angles [rad] to the
    layout's outputs (state space of ``layout.plant`` with the actuators' lift), and the
    actuators (``freqdomain._loop_actuators``: gains per output, sign, servo)."""
    from optiride.controllers import validate_gains
    from optiride.freqdomain import _loop_actuators

    g = validate_gains([gains[n] for n in layout.gain_names], layout.gain_names)[0]
    acts = _loop_actuators(layout, speed_ms, g)
    a, b = layout.plant.state_space()
    c = np.array([o.c for o in layout.outputs], dtype=float)
    d = np.array([o.d for o in layout.outputs], dtype=float)
    a = np.array(a, dtype=float)
    b = np.array(b, dtype=float)
    push = [f.dirn * f.gain for f in acts]          # generalised force per rad, per DOF
    fb = sum((np.outer(p, f.inc) for p, f in zip(push, acts)), np.zeros((b.shape[1], a.shape[0])))
    a_p = a + b @ fb
    c_p = c + d @ fb
    b_u = np.column_stack([b @ p for p in push]) if acts else np.zeros((a.shape[0], 0))
    d_u = np.column_stack([d @ p for p in push]) if acts else np.zeros((c.shape[0], 0))
    return a_p, b_u, c_p, d_u, acts


def _controller_row(f, tf_s):
    """1 x n_outputs transfer function: sign x servo x PID of actuator ``f``."""
    import control

    s = control.tf("s")
    servo = 1 / (f.tau * s + 1) if f.tau > 0.0 else control.tf([1.0], [1.0])
    row = []
    for kp, ki, kd in zip(f.kp, f.ki, f.kd):
        c = control.tf([0.0], [1.0])
        if kp or ki or kd:
            from optiride.controllers import pid_tf

            c = pid_tf(float(kp), float(ki), float(kd), tf_s)
        row.append(control.minreal(f.sign * servo * c, verbose=False)
                   if (kp or ki or kd) else c)
    return row


def _mimo_ss(rows):
    """The state space of a matrix of SISO transfer functions (rows x columns), each
    realised on its own (python-control needs slycot for a MIMO conversion)."""
    import control

    n_out, n_in = len(rows), len(rows[0])
    blocks = [(j, o, control.ss(rows[j][o])) for j in range(n_out) for o in range(n_in)]
    n = sum(b.nstates for _, _, b in blocks)
    a, bm = np.zeros((n, n)), np.zeros((n, n_in))
    c, d = np.zeros((n_out, n)), np.zeros((n_out, n_in))
    at = 0
    for j, o, b in blocks:
        k = b.nstates
        a[at:at + k, at:at + k] = b.A
        bm[at:at + k, o] = np.ravel(b.B)
        c[j, at:at + k] = np.ravel(b.C)
        d[j, o] += float(np.ravel(b.D)[0])
        at += k
    return control.ss(a, bm, c, d)


def loop_transfer_functions(layout, speed_ms, gains):
    """{actuator prefix: L_i} (``control.StateSpace``, SISO) of every fitted actuator,
    broken at its command with the others closed (module doc)."""
    import control

    a_p, b_u, c_p, d_u, acts = plant_ss(layout, speed_ms, gains)
    if not acts:
        return {}
    plant = control.ss(a_p, b_u, c_p, d_u)
    tf_s = layout.pid.derivative_filter_s
    rows = [_controller_row(f, tf_s) for f in acts]
    k = _mimo_ss(rows)
    m = control.series(plant, k)                     # commands -> commands: K G
    out = {}
    for i, f in enumerate(acts):
        e = np.eye(len(acts))
        e[i, i] = 0.0
        t = control.feedback(m, control.ss([], [], [], e), sign=1)
        out[f.tag] = -t[i, i]
    return out


def margins_of(loop, omega=OMEGA):
    """``margins_from_response`` of a loop transfer function (an LTI system of
    python-control) on the grid ``omega`` [rad/s]."""
    return margins_from_response(omega, np.squeeze(loop(1j * np.asarray(omega))))


def margins_from_response(omega, response):
    """Margins of a loop in the negative-feedback convention from its frequency response
    ``response`` (complex) on the increasing grid ``omega`` [rad/s] (python-control's
    ``stability_margins`` of the frequency-response data, interpolated between grid
    points, so a delay e^(-s theta) can be part of the loop): dict with gain_margin
    (factor, the smallest over the phase crossovers), gain_margin_db,
    phase_margin_deg (180 deg - |arg L| at the gain crossover, the smallest over them:
    the phase error of either sign the loop tolerates), gain_crossover_rad_s,
    phase_crossover_rad_s, delay_margin_s (the smallest over the gain crossovers of the
    lag (arg L + 180 deg) mod 360 deg over the crossover frequency: the pure delay that
    brings L to -1), ms (the sensitivity peak on the grid, or 1, its limit as omega -> inf
    for a strictly proper L, where the grid's is below 1: its omega inf) and
    ms_omega_rad_s. No crossover in the grid: the
    margin is inf (its frequency nan). The grid's ends bound what is seen: the default
    starts at 0.01 rad/s, below the sea's encounter band."""
    import control

    omega = np.asarray(omega, dtype=float)
    resp = np.asarray(response, dtype=complex)
    data = control.frd(resp, omega, smooth=True)
    gms, pms, _, wpcs, wgcs, _ = (np.atleast_1d(v) for v in control.stability_margins(
        data, returnall=True))
    gains = [(float(g), float(w)) for g, w in zip(gms, wpcs) if np.isfinite(g) and g > 0
             and omega[0] < w < omega[-1]]
    # at each gain crossover: the angle from L to -1 the short way (robustness to a
    # phase error of either sign) and the lag a pure delay must add to reach -1
    pairs, delays = [], []
    for w in (float(w) for p, w in zip(pms, wgcs) if np.isfinite(p) and omega[0] < w < omega[-1]):
        arg = math.degrees(np.angle(complex(np.squeeze(data(1j * w)))))
        pairs.append((180.0 - abs(arg), w))
        delays.append(math.radians((arg + 180.0) % 360.0) / w)
    gm, wpc = min(gains) if gains else (math.inf, math.nan)
    pm, wgc = min(pairs) if pairs else (math.inf, math.nan)
    sens = np.abs(1.0 / (1.0 + resp))
    j = int(np.argmax(sens))
    # L is strictly proper (servo lag, filtered derivative), so |S| -> 1 as omega -> inf:
    # a peak on the grid below 1 is the grid's end, and the peak is that limit
    ms, ms_omega = (float(sens[j]), float(omega[j])) if sens[j] >= 1.0 else (1.0, math.inf)
    return {"gain_margin": gm,
            "gain_margin_db": 20 * math.log10(gm) if math.isfinite(gm) else math.inf,
            "phase_margin_deg": pm, "gain_crossover_rad_s": wgc,
            "phase_crossover_rad_s": wpc,
            "delay_margin_s": min(delays) if delays else math.inf,
            "ms": ms, "ms_omega_rad_s": ms_omega}


def controller_margins(layout, speed_ms, gains):
    """{actuator prefix: ``margins_of`` its loop} at speed ``speed_ms`` [m/s], with
    ``stable``: the closed loop's stability (``freqdomain.layout_closed_loop``)."""
    from optiride.freqdomain import layout_closed_loop

    loops = loop_transfer_functions(layout, speed_ms, gains)
    out = {tag: margins_of(lf) for tag, lf in loops.items()}
    stable = layout_closed_loop(layout, speed_ms, [gains[n] for n in layout.gain_names]
                                ).is_stable()
    for v in out.values():
        v["closed_loop_stable"] = bool(stable)
    return out


def design_speed_ms(record):
    """The design condition's speed [m/s]: the run's first sea condition's."""
    from optiride.constants import knots_to_ms

    return knots_to_ms(float(record["conditions"][0]["speed_kn"]))


def run_margins(run_dir, gains):
    """``controller_margins`` of ``gains`` on the run in ``run_dir`` (its closed loop and
    design speed), and the loop transfer functions for plotting."""
    from .plc import run_layout
    from .results import read_run_json

    layout = run_layout(run_dir)
    speed = design_speed_ms(read_run_json(run_dir))
    return (controller_margins(layout, speed, gains),
            loop_transfer_functions(layout, speed, gains), layout)


def render_margins(margins, labels=None):
    """Lines of a table of the margins (one row per actuator loop)."""
    labels = labels or {}
    head = (f"  {'loop broken at':<16}{'gain margin':>16}{'phase margin':>14}"
            f"{'crossover':>12}{'delay margin':>14}{'Ms':>8}")
    lines = [head]
    for tag, m in margins.items():
        gm = "inf" if not math.isfinite(m["gain_margin_db"]) else f"{m['gain_margin_db']:.1f} dB"
        pm = "inf" if not math.isfinite(m["phase_margin_deg"]) else f"{m['phase_margin_deg']:.1f} deg"
        wc = "-" if not math.isfinite(m["gain_crossover_rad_s"]) \
            else f"{m['gain_crossover_rad_s']:.3g} rad/s"
        dm = "inf" if not math.isfinite(m["delay_margin_s"]) else f"{m['delay_margin_s']:.3g} s"
        lines.append(f"  {labels.get(tag, tag):<16}{gm:>16}{pm:>14}{wc:>12}{dm:>14}"
                     f"{m['ms']:>8.3g}")
    return lines


def plot_loops(loops, path_bode, path_nyquist, labels=None, omega=OMEGA):
    """Bode (|L|, phase) and Nyquist plots of the loop transfer functions ``loops``
    {prefix: L} into two PNG files."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    labels = labels or {}
    fig, (ax_m, ax_p) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for tag, lf in loops.items():
        h = np.squeeze(lf(1j * omega))
        with np.errstate(divide="ignore"):     # an idle loop (L = 0): -inf dB, not drawn
            db = 20 * np.log10(np.abs(h))
        ax_m.semilogx(omega, db, label=labels.get(tag, tag))
        ax_p.semilogx(omega, np.degrees(np.unwrap(np.angle(h))), label=labels.get(tag, tag))
    ax_m.axhline(0.0, color="k", lw=0.6)
    ax_p.axhline(-180.0, color="k", lw=0.6)
    ax_m.set_ylabel("|L(j omega)| [dB]")
    ax_p.set_ylabel("phase of L [deg]")
    ax_p.set_xlabel("frequency omega [rad/s]")
    ax_m.legend()
    ax_m.set_title("Loop broken at each actuator's command (others closed)")
    fig.tight_layout()
    fig.savefig(path_bode, dpi=110)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(6, 6))
    for tag, lf in loops.items():
        h = np.squeeze(lf(1j * omega))
        line, = ax.plot(h.real, h.imag, label=labels.get(tag, tag))
        ax.plot(h.real, -h.imag, ls="--", color=line.get_color(), lw=0.8)
    t = np.linspace(0, 2 * np.pi, 200)
    ax.plot(-1 + 0.5 * np.cos(t), 0.5 * np.sin(t), color="grey", lw=0.6,
            label="|1 + L| = 0.5 (Ms = 2)")
    ax.plot([-1], [0], "k+", ms=12)
    ax.set_xlim(-3, 2)
    ax.set_ylim(-2.5, 2.5)
    ax.set_aspect("equal")
    ax.set_xlabel("Re L(j omega) [-]")
    ax.set_ylabel("Im L(j omega) [-]")
    ax.legend(loc="lower right")
    ax.set_title("Nyquist (solid omega > 0, dashed omega < 0)")
    fig.tight_layout()
    fig.savefig(path_nyquist, dpi=110)
    plt.close(fig)
    return path_bode, path_nyquist


def inspect_margins(run_dir, gains, out_dir, tag):
    """The margins of ``gains`` on the run in ``run_dir`` as text lines, and its Bode and
    Nyquist plots written into ``out_dir`` (bode_<tag>.png, nyquist_<tag>.png);
    returns (lines, {figure name: path}, margins {actuator name: ``margins_of``})."""
    from pathlib import Path

    m, loops, layout = run_margins(run_dir, gains)
    names = {a.prefix: a.name for a in layout.actuators}       # keyed by actuator name
    m = {names[k]: v for k, v in m.items()}
    loops = {names[k]: v for k, v in loops.items()}
    out_dir = Path(out_dir)
    paths = {"bode": out_dir / f"bode_{tag}.png", "nyquist": out_dir / f"nyquist_{tag}.png"}
    plot_loops(loops, paths["bode"], paths["nyquist"])
    stable = all(v["closed_loop_stable"] for v in m.values())
    head = (f"loop margins of the {tag} solution (each actuator's loop broken at its "
            f"command, the others closed; linear, continuous, at "
            f"{design_speed_ms(_record(run_dir)):.4g} m/s; closed loop "
            f"{'stable' if stable else 'UNSTABLE'}):")
    return [head] + render_margins(m), paths, m


def _record(run_dir):
    from .results import read_run_json

    return read_run_json(run_dir)


#: The coarser grid the search's sensitivity-peak constraint uses [rad/s]: 0.1-100
#: rad/s, 600 points (6 per cent apart), around the 0.3-10 rad/s encounter band.
SEARCH_OMEGA = np.logspace(-1, 2, 600)


def sensitivity_peaks(layout, speed_ms, gains, omega=SEARCH_OMEGA):
    """Ms of every fitted actuator's loop (``controller_margins``' ``ms``) for a
    population: ``gains`` (n, >= number of controller gains) in ``layout.gain_names``
    order -> (n, n_fitted) array. Vectorised over frequency: the plant's response from
    the angles to the outputs is computed once, each candidate's controllers are the PID
    formula (with the servo lag) at j omega, and the loop of actuator i with the others
    closed is -(M_ii + M_i,o (I - M_oo)^-1 M_o,i), M = K P (module doc)."""
    a_p, b_u, c_p, d_u, acts = plant_ss(layout, speed_ms,
                                        dict(zip(layout.gain_names, np.zeros(layout.n_gains))))
    gains = np.atleast_2d(np.asarray(gains, dtype=float))
    if not acts:
        return np.ones((len(gains), 0))
    s = 1j * np.asarray(omega, dtype=float)
    n = a_p.shape[0]
    x = np.linalg.solve(s[:, None, None] * np.eye(n) - a_p, np.broadcast_to(b_u, (len(s),) + b_u.shape))
    plant = np.einsum("yi,fia->fya", c_p, x) + d_u            # [n_freq, n_outputs, n_act]
    tf_s = layout.pid.derivative_filter_s
    out = np.empty((len(gains), len(acts)))
    from optiride.freqdomain import _loop_actuators

    n_ctrl = len(layout.gain_slots())
    for c, row in enumerate(gains):
        fs = _loop_actuators(layout, speed_ms, np.asarray(row[:n_ctrl]).tolist()
                             + [0.0] * (layout.n_gains - n_ctrl))
        k = np.stack([f.sign * (1.0 / (f.tau * s + 1.0) if f.tau > 0.0 else 1.0)[:, None]
                      * (f.kp[None, :] + f.ki[None, :] / s[:, None]
                         + f.kd[None, :] * s[:, None] / (tf_s * s[:, None] + 1.0))
                      for f in fs], axis=1)                   # [n_freq, n_act, n_outputs]
        m = np.einsum("fay,fyb->fab", k, plant)
        for i in range(len(fs)):
            o = [j for j in range(len(fs)) if j != i]
            loop = -m[:, i, i]
            if o:
                inner = np.eye(len(o)) - m[:, o][:, :, o]
                loop = loop - np.einsum("fo,fo->f", m[:, i, o],
                                        np.linalg.solve(inner, m[:, o, i][:, :, None])[:, :, 0])
            # at least 1, |S|'s limit as omega -> inf (``margins_of``)
            out[c, i] = max(float(np.max(np.abs(1.0 / (1.0 + loop)))), 1.0)
    return out
