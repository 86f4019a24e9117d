"""A strip-theory vessel in the batch simulator: the frozen-frequency or fitted model
(``optiride.hydro.timedomain``) as a closed-loop layout and a prepared loop on one
random-phase sea, so that the compiled kernel (``optiride.kernel``) steps it like the
ferry, at any speed and heading, for heave-pitch or sway-roll.

    plant     M + A(omega_freeze), B(omega_freeze), C of the chosen DOFs [t, kN]; for a
              fitted model M + A_inf, B_inf, C and the memory term's states
              (``Plant.memory``)
    outputs   each DOF's position (``<dof>`` [m or rad]), watched for divergence
    forces    the exciting force of each wave component (strip theory's RAO, N/m ->
              kN per m of amplitude), felt at its encounter frequency, at t_k and at
              t_k + dt/2 (the kernel's centred hold)
    actuators and controllers: given by the caller (a roll fin for sway-roll, a foil
              for heave-pitch), as ``optiride.layout`` descriptions; each sees the
              same sea's elevation at its ``eta_x`` on the centreline, and where its
              ``FoilModel`` asks, the vertical orbital velocity and the dynamic
              pressure head at its still-water depth (``timedomain.sea_at``)

The radiation terms are frozen (seed 000's choice) or fitted
(``radiation="fitted"``); ``model.approximations`` says which, and
``timedomain.freezing_error`` measures either against strip theory's RAO.
"""

from __future__ import annotations

import numpy as np

from ..layout import Layout, Output
from ..loop import prepare_loop
from ..metrics import signal_metrics
from .timedomain import as_plant, random_phase_force, sea_at

#: |position| beyond this [m or rad] declares a run diverged.
DIVERGE_ABOVE = 1.0e3


def position_outputs(plant):
    """One output per DOF: its position (the state q_i), gain units for a PID on it."""
    outs = []
    for i, (d, u) in enumerate(zip(plant.dofs, plant.dof_units)):
        c = [0.0] * plant.n_states
        c[2 * i] = 1.0
        outs.append(Output(d, u, tuple(c), (0.0,) * plant.n_dof,
                           (f"rad_per_{u}", f"rad_per_{u}_s", f"rad_s_per_{u}"),
                           history=f"{d}_{u}", diverge_above=DIVERGE_ABOVE))
    return tuple(outs)


def strip_layout(model, actuators=(), controllers=(), metrics=None, pid=None):
    """The layout of a strip-theory model (frozen or fitted) with optional actuators and their
    controllers; metrics default to each DOF's mean |q|, RMS and largest |q|."""
    from ..controllers import PIDStructure

    plant = as_plant(model)
    outputs = position_outputs(plant)
    if metrics is None:
        metrics = tuple(m for o in outputs for m in signal_metrics(o.name, o.unit, o.unit))
    return Layout(plant, tuple(actuators), outputs, tuple(controllers), tuple(metrics),
                  pid=pid or PIDStructure(), name="strip theory, " + ", ".join(model.dofs))


def strip_loop(layout, model, spectrum_values, *, dt, duration_s, transient_s, seed=0):
    """The prepared loop of ``layout`` (from :func:`strip_layout`) on one random-phase
    sea of the model's wave frequencies with spectrum ``spectrum_values``
    [m^2 s/rad]: the same realisation at t_k and t_k + dt/2, and over each actuator
    (its elevation at ``eta_x`` on the centreline, so a foil near the surface can
    leave the water; the orbital velocity and pressure head at its depth where its
    physics reads them). A fin's transverse position is not in the layout: it sees
    the centreline's sea."""
    if model.speed <= 0:
        raise ValueError("speed: the batch simulator's foils need a forward speed > 0")
    n_transient = int(round(transient_s / dt))
    n_steps = n_transient + int(round(duration_s / dt))
    t = np.arange(n_steps) * dt
    kn = 1e-3                                   # N -> kN
    force_out, amp, phase = random_phase_force(model, spectrum_values, t,
                                               np.random.default_rng(seed))
    force_mid = random_phase_force(model, spectrum_values, t + dt / 2,
                                   np.random.default_rng(seed))[0]
    n_act = len(layout.actuators)
    eta, wvel, head = (np.zeros((n_steps, n_act)) for _ in range(3))
    for ai, a in enumerate(layout.actuators):
        e, v, h = sea_at(model, amp, phase, t, a.eta_x, a.depth)
        eta[:, ai] = e
        if a.physics.orbital and a.flow_velocity is not None:
            wvel[:, ai] = v
        if a.physics.smith:
            head[:, ai] = h
    return prepare_loop(layout, dt=dt, speed=model.speed, n_transient=n_transient,
                        force_out=force_out * kn, force_mid=force_mid * kn, eta=eta,
                        wvel=wvel, head=head)


__all__ = ["DIVERGE_ABOVE", "position_outputs", "strip_layout", "strip_loop"]
