"""The optional physics of a ferry actuator, one object each: what the compiled kernel
(``optiride.kernel``) generates for it and what the plain reference loop
(``optiride.reference``) computes for it, side by side.

Every switch of ``optiride.layout.FoilModel`` (its fields but the section's numbers
``a0`` and ``section_cl_alpha``) has one object in :data:`PHYSICS`, and the object
declares all of that physics:

* ``switch``: the ``FoilModel`` field, and ``on(a)``: whether actuator ``a`` has it;
* ``values(a, speed)``: its run-time parameters {name: value} (the kernel's
  ``a<i>_<name>``; speed [m/s]); their names are the keys (``names(a)``), so a name
  and its value are written once, and ``kernel.parameter_names`` lists, per actuator,
  the core parameters and then each object's in the order of :data:`PHYSICS`;
* ``*_source`` methods: the lines or expressions it adds to the kernel at each stage
  of the loop (``optiride.reference``'s numbered steps), for actuator index ``ai``
  (names of the generated locals: ``h<ai>`` submergence, ``aoa<ai>`` incidence,
  ``ea<ai>`` the stalled one, ``l<ai>`` lift, ``wet<ai>``, ...);
* ``quantities``: the per-step quantities it defines for the metrics (``stall``,
  ``vent``, ``cav``, ``cav_smooth``: ``optiride.metrics``), with their kernel sources
  (``quantity_sources``, ``quantity_lines``) and the reference's record (``quantity``);
* scalar methods: what the reference loop calls for the same step.

Switched off, an object's methods give the seed's model (no parameters, no lines,
the linear lift, the switch at the surface); so a new physics is one class here and its
switch, and the kernel and the reference cannot read it differently.

The section's cavitation-inception fit enters the kernel's core parameters (``cc``,
``c1``, ``c2``: the -Cp,min fit at the effective incidence, :meth:`SectionFit.inception`,
whichever fit the foil has) before the optional ones (``c3`` of :class:`SectionFit`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from . import actuators as act
from .cavitation import (PARTIAL_CAVITY_LIMIT, SUPERCAVITATING_LIFT_RATIO, cavitation_margin,
                         cavitation_number_from_head, cavity_drag, cavity_lift_factor)
from .constants import P_ATM_KPA, P_VAPOUR_KPA, RHO_SEA
from .emergence import lift_fraction
from .metrics import crossing_series
from .stall import is_stalled, lift_coefficient_stalled

#: Speed [m/s] at which ``names`` evaluates the values (the names do not depend on it).
_NAMES_SPEED = 1.0


def sigma_at_zero_head(speed):
    """The cavitation number at zero pressure head (``optiride.cavitation``: sigma =
    sigma_0 + rho g h / (0.5 rho U^2) at a head h [m]).

    Parameters
    ----------
    speed : float
        The ship's speed U [m/s].

    Returns
    -------
    float
        sigma_0 = (p_atm - p_v) / (0.5 rho U^2) [-].
    """
    q_dyn = 0.5 * RHO_SEA * speed * speed
    return (P_ATM_KPA - P_VAPOUR_KPA) / q_dyn


def section_incidence(a, eff):
    """The section incidence of a foil's wetted-flow lift.

    Parameters
    ----------
    a : optiride.layout.Actuator
        The foil (its ``physics``: section lift slope a0 and 3-D lift slope C_La).
    eff : float
        Its (stalled) effective incidence [rad].

    Returns
    -------
    float
        alpha_2D = C_L / a0 [rad] with C_L = C_La eff.
    """
    return a.physics.section_cl_alpha * eff / a.physics.a0


@dataclass(frozen=True)
class FoilTerm:
    """One optional physics (see the module doc); this base is a term without
    parameters, inputs or lines."""

    #: The ``FoilModel`` field that switches it.
    switch = ""
    #: The per-step quantities it defines (``act:<actuator>:<q>``, ``optiride.metrics``:
    #: each in ``ACT_QUANTITIES``), every one 0 when it is off.
    quantities = ()

    def on(self, a):
        """Whether actuator ``a`` has this physics."""
        v = getattr(a.physics, self.switch)
        return v is not None and v is not False

    def values(self, a, speed):
        """{name: value} of its run-time parameters for actuator ``a`` (on) at ``speed``
        [m/s]."""
        return {}

    def parameters(self, a, speed):
        """{name: value} of actuator ``a``'s parameters of this physics ({} when off)."""
        return self.values(a, speed) if self.on(a) else {}

    def names(self, a):
        """Names of actuator ``a``'s parameters of this physics: the keys of
        :meth:`parameters`, in their order."""
        return tuple(self.parameters(a, _NAMES_SPEED))

    def input_source(self, ai, a):
        """Lines loading the per-step inputs it reads (before the lane loop)."""
        return []

    def quantity_lines(self, ai, a, wanted, rise):
        """Lines computing what its ``quantities`` read at t_k, for those of them in
        ``wanted`` (the kept metrics'; ``rise``: the hull's displacement at the foil)."""
        return []

    def quantity_sources(self, ai, a):
        """{quantity: source expression} of its ``quantities`` ('0.0' when off)."""
        return {}

    def margin_sources(self, ai, a, size):
        """{quantity: source expression} of the signed margins of its condition
        quantities (> 0 while the condition holds; the kernel measures them at their
        crossings, ``optiride.metrics.crossing_portion``); ``size(key, param)`` gives a
        sized actuator's per-lane local or its parameter (``kernel._Kernel.size``)."""
        return {}

    def quantity(self, a, q, series, speed):
        """The reference's record of quantity ``q`` (an array over every step of the
        record, transient included; the reference keeps the scored steps) from the
        stored histories ``series(key)`` (``optiride.reference``) at ``speed``."""
        raise KeyError(q)


@dataclass(frozen=True)
class Cavitation(FoilTerm):
    """Inception at the leading-edge suction peak: margin = -Cp,min - sigma > 0 while
    wetted (``cav``), and the smooth indicator (``cav_smooth``); off (a transom flap in
    ventilated flow) both are 0."""

    switch = "cavitates"
    quantities = ("cav", "cav_smooth")

    def quantity_lines(self, ai, a, wanted, rise):
        if not self.on(a):
            return []
        lines = []
        if "cav" in wanted or "cav_smooth" in wanted:
            lines += self.margin_source(ai, a, SMITH.head_source(ai, a, rise))
        if "cav_smooth" in wanted:
            lines += self.smooth_source(ai)
        return lines

    def margin_source(self, ai, a, head):
        """Lines of ``mg<ai>`` = -Cp,min - sigma at the (stalled) effective incidence
        and the pressure head ``head`` (an expression, [m])."""
        poly = SECTION_FIT.polynomial_source(ai, a, f"aa{ai}")
        return [f"aa{ai} = abs({STALL.effective(ai, a)})",
                f"mg{ai} = p_a{ai}_cc + {poly} - p_sig1 * max({head}, 0.0)"]

    def smooth_source(self, ai):
        return [f"zz{ai} = min(max(mg{ai} * p_inv_w, -1.0), 1.0)"]

    def quantity_sources(self, ai, a):
        """{quantity: expression} of ``cav`` and ``cav_smooth``."""
        if not self.on(a):
            return {"cav": "0.0", "cav_smooth": "0.0"}
        return {"cav": f"(1.0 if (wet{ai} and mg{ai} > 0.0) else 0.0)",
                "cav_smooth": f"((0.5 + zz{ai} * (0.75 - 0.25 * zz{ai} * zz{ai})) if wet{ai} "
                              "else 0.0)"}

    def margin_sources(self, ai, a, size):
        """``cav``: min(submergence [m], -Cp,min - sigma [-]), > 0 exactly while wetted
        and cavitating (off: structurally 0)."""
        return {"cav": f"min(h{ai}, mg{ai})" if self.on(a) else "0.0"}

    def margin(self, a, eff, hs, speed):
        """-Cp,min - sigma [-] at the (stalled) effective incidence ``eff`` [rad] and the
        pressure head ``hs`` [m] (``SectionFit.margin``)."""
        return SECTION_FIT.margin(a, eff, hs, speed)

    def quantity(self, a, q, series, speed):
        if not self.on(a):
            return np.zeros_like(series("h"))
        wet = series("h") > 0.0
        margin = np.array([self.margin(a, e, hh, speed)
                           for e, hh in zip(series("eff"), series("hs"))])
        if q == "cav":
            return crossing_series(np.minimum(series("h"), margin))
        smooth = np.array([act.smooth_cavitation(mg) for mg in margin])
        return np.where(wet, smooth, 0.0)


@dataclass(frozen=True)
class SectionFit(FoilTerm):
    """The section's -Cp,min fit c0 + c1|a| + c2 a^2 + c3|a|^3 at alpha_2D = C_L / a0
    (``optiride.sections``), written at the effective incidence e as the fit scaled by
    (C_La / a0)^n (alpha_2D = e C_La / a0); off, the actuator's ``cpmin`` quadratic in
    degrees at the effective incidence (the seed's reading)."""

    switch = "section_fit"

    def inception(self, a):
        """(c0, c1, c2, c3 or None) of -Cp,min at the effective incidence [rad^-n]."""
        ph = a.physics
        if not self.on(a):
            deg = 180.0 / math.pi
            return a.cpmin[0], a.cpmin[1] * deg, a.cpmin[2] * deg * deg, None
        kappa = ph.section_cl_alpha / ph.a0
        c0, c1, c2, c3 = ph.section_fit
        return c0, c1 * kappa, c2 * kappa ** 2, c3 * kappa ** 3

    def values(self, a, speed):
        return {"c3": self.inception(a)[3]}

    def polynomial_source(self, ai, a, aa):
        """-Cp,min - c0 at |e| = ``aa``: Horner's form of the fit."""
        if self.on(a):
            return f"{aa} * (p_a{ai}_c1 + {aa} * (p_a{ai}_c2 + {aa} * p_a{ai}_c3))"
        return f"{aa} * (p_a{ai}_c1 + p_a{ai}_c2 * {aa})"

    def margin(self, a, eff, hs, speed):
        ph = a.physics
        if self.on(a):
            return cavitation_margin(ph.section_cl_alpha * eff, ph.a0, *ph.section_fit,
                                     cavitation_number_from_head(hs, speed))
        return act.minus_cp_min(eff, *a.cpmin) - act.cavitation_number(hs, speed)


@dataclass(frozen=True)
class Stall(FoilTerm):
    """C_L saturating at C_L,max past alpha_s = C_L,max / C_La (``optiride.stall``):
    the lift per unit lift gain is C_L(alpha) / C_La, the blend a quadratic over
    alpha_s +- blend; parameters s1 = alpha_s - blend, s2 = alpha_s + blend,
    s4 = 1 / (4 blend), sa = alpha_s [rad]. Off: linear lift, never stalled."""

    switch = "stall"
    quantities = ("stall",)

    def values(self, a, speed):
        a_s, blend = a.physics.stall_angle, a.physics.stall[1]
        return {"s1": a_s - blend, "s2": a_s + blend, "s4": 1.0 / (4.0 * blend), "sa": a_s}

    def effective(self, ai, a):
        """The local holding the effective incidence of the lift at t_k."""
        return f"ea{ai}" if self.on(a) else f"aoa{ai}"

    def curve_source(self, ai, a, expr, src, dst):
        """(lines, local): the lift curve at the incidence ``expr``, as ``dst`` =
        C_L(``src``) / C_La, branch-free: min(|a|, s2) - d^2 / (4 blend), d = |a| - s1
        clipped to [0, 2 blend] (``expr`` is first held in ``src`` if it is not that
        local); off: (no lines, ``expr``)."""
        if not self.on(a):
            return [], expr
        lines = [] if expr == src else [f"{src} = {expr}"]
        lines += [f"sx{ai} = abs({src})",
                  f"sd{ai} = min(max(sx{ai} - p_a{ai}_s1, 0.0), p_a{ai}_s2 - p_a{ai}_s1)",
                  f"sx{ai} = min(sx{ai}, p_a{ai}_s2) - sd{ai} * sd{ai} * p_a{ai}_s4",
                  f"{dst} = sx{ai} if {src} >= 0.0 else -sx{ai}"]
        return lines, dst

    def quantity_sources(self, ai, a):
        """``stall``: 1 while |incidence| is past the stall angle."""
        return {"stall": f"(1.0 if abs(aoa{ai}) > p_a{ai}_sa else 0.0)" if self.on(a)
                else "0.0"}

    def margin_sources(self, ai, a, size):
        """``stall``: |incidence| - stall angle [rad]."""
        return {"stall": f"(abs(aoa{ai}) - p_a{ai}_sa)" if self.on(a) else "0.0"}

    def lift_curve(self, a, alpha):
        """The lift per unit of the lift gain [rad]: alpha (eq. 15), or C_L(alpha) / C_La."""
        ph = a.physics
        if not self.on(a) or abs(alpha) <= ph.stall_angle - ph.stall[1]:
            return alpha      # eq. 15's linear range (C_La alpha / C_La, without its rounding)
        return lift_coefficient_stalled(alpha, ph.section_cl_alpha, ph.stall[0], ph.stall[1]) \
            / ph.section_cl_alpha

    def stalled(self, a, alpha):
        """1.0 where |alpha| [rad] is past the stall angle, else 0.0."""
        if not self.on(a):
            return 0.0
        return float(is_stalled(alpha, a.physics.section_cl_alpha, a.physics.stall[0]))

    def margin(self, a, alpha):
        """|alpha| - the stall angle [rad]: > 0 exactly where ``stalled``."""
        return abs(alpha) - a.physics.stall_angle

    def quantity(self, a, q, series, speed):
        if not self.on(a):
            return np.zeros_like(series("aoa"))
        return crossing_series([self.margin(a, v) for v in series("aoa")])


@dataclass(frozen=True)
class Emergence(FoilTerm):
    """The lift fraction rising from 0 at the surface to 1 at the ramp depth
    (``optiride.emergence``), times the free-surface proximity factor when the chord is
    given (> 0); parameters ird = 1 / ramp depth, ich = 1 / chord [1/m] (products in the
    step loop, not divisions), each scaled by sqrt(A_0 / A) for a sized actuator. Off:
    full lift when submerged, none out of the water."""

    switch = "emergence"
    quantities = ("vent",)

    def values(self, a, speed):
        em = a.physics.emergence
        v = {"ird": 1.0 / em[0]}
        if em[1] > 0:
            v["ich"] = 1.0 / em[1]
        return v

    def sized_sources(self, ai, a, ratio):
        """(1 / ramp depth, 1 / chord) of a candidate of area ratio ``ratio`` = A / A_0
        (0.0 where there is none)."""
        em = a.physics.emergence if self.on(a) else None
        return (f"p_a{ai}_ird / math.sqrt({ratio})" if em else "0.0",
                f"p_a{ai}_ich / math.sqrt({ratio})" if em and em[1] > 0 else "0.0")

    def fraction_source(self, ai, a, inv_ramp, inv_chord):
        """Lines of the lift fraction ``ef<ai>`` at submergence ``h<ai>`` (``inv_ramp``,
        ``inv_chord``: the expressions of 1 / ramp depth and 1 / chord)."""
        if not self.on(a):
            return []
        lines = [f"ez{ai} = min(max(h{ai} * {inv_ramp}, 0.0), 1.0)",
                 f"ef{ai} = ez{ai} * ez{ai} * (3.0 - 2.0 * ez{ai})"]
        if a.physics.emergence[1] > 0:
            lines += [f"er{ai} = h{ai} * {inv_chord}", f"er{ai} = 16.0 * er{ai} * er{ai}",
                      f"ef{ai} = ef{ai} * (1.0 + er{ai}) / (2.0 + er{ai})"]
        return lines

    def lift_source(self, ai, a, gain, incidence, factor):
        """The lift: ``gain`` x ``incidence`` x the fraction x ``factor`` (a source
        suffix, '' or ' * cf<ai>')."""
        if self.on(a):
            return f"{gain} * {incidence} * ef{ai}{factor}"
        return f"{gain} * {incidence}{factor} if h{ai} > 0.0 else 0.0"

    def wetted_source(self, ai, a):
        """The wetted fraction the profile drag is taken over."""
        return f"ef{ai}" if self.on(a) else f"(1.0 if wet{ai} else 0.0)"

    def quantity_sources(self, ai, a):
        """``vent``: 1 while the lift fraction is below 1 (off: while out of the water)."""
        return {"vent": f"(1.0 if ef{ai} < 1.0 else 0.0)" if self.on(a)
                else f"(0.0 if wet{ai} else 1.0)"}

    def margin_sources(self, ai, a, size):
        """``vent``: 1 - submergence / ramp depth (the lift fraction is below 1 exactly
        while it is > 0); with the free-surface factor (a chord) the fraction is below 1
        at every depth, 1 - fraction; off: -submergence (out of the water)."""
        if not self.on(a):
            return {"vent": f"(-h{ai})"}
        if a.physics.emergence[1] > 0:
            return {"vent": f"(1.0 - ef{ai})"}
        return {"vent": f"(1.0 - h{ai} * {size('sird', 'ird')})"}

    def margin(self, a, h, frac):
        """The ``vent`` margin [-] at submergence ``h`` [m] and lift fraction ``frac``
        [-] (as ``margin_sources``; ``a``: the candidate's sized actuator)."""
        if not self.on(a):
            return -h
        if a.physics.emergence[1] > 0:
            return 1.0 - frac
        return 1.0 - h * (1.0 / a.physics.emergence[0])

    def quantity(self, a, q, series, speed):
        return crossing_series([self.margin(a, h, f)
                                for h, f in zip(series("h"), series("frac"))])

    def fraction(self, a, h):
        """Lift fraction [-] at submergence h [m]."""
        em = a.physics.emergence
        if not self.on(a):
            return 1.0 if h > 0.0 else 0.0
        if em[1] > 0:
            return lift_fraction(h, em[1], em[0] / em[1], free_surface=True)
        return lift_fraction(h, em[0], 1.0, free_surface=False)

    def resized(self, a, ratio):
        """``a.physics`` for the area ratio ``ratio`` = A / A_0: ramp depth and chord
        times sqrt(ratio) (geometric similarity)."""
        if not self.on(a):
            return a.physics
        em = a.physics.emergence
        return dataclasses.replace(
            a.physics, emergence=(em[0] * math.sqrt(ratio), em[1] * math.sqrt(ratio)))


@dataclass(frozen=True)
class Orbital(FoilTerm):
    """The sea's vertical orbital velocity at the foil (``optiride.wavekinematics``,
    input ``wvel``) subtracted from the flow's normal velocity in eq. 17's flow angle
    (a foil with flow terms only)."""

    switch = "orbital"

    def on(self, a):
        return bool(a.physics.orbital) and a.flow_velocity is not None

    def input_source(self, ai, a):
        return [f"wv{ai} = wvel[rec, k, {ai}]"] if self.on(a) else []

    def flow_source(self, ai, a, v):
        """The flow's normal velocity from ``v``, the foil's own motion's."""
        return f"{v} - wv{ai}" if self.on(a) else v

    def flow(self, a, loop, k, ai, v):
        """The same at step k of ``loop`` for actuator ``ai`` [m/s]."""
        return v - loop.wvel[k, ai] if self.on(a) else v


@dataclass(frozen=True)
class Smith(FoilTerm):
    """The cavitation number's pressure head from the still-water depth plus the wave's
    dynamic pressure head (input ``head``) instead of the local submergence (Smith
    effect, ``optiride.cavitation``; a cavitating foil only)."""

    switch = "smith"

    def on(self, a):
        return bool(a.physics.smith) and a.physics.cavitates

    def input_source(self, ai, a):
        return [f"hd{ai} = head[rec, k, {ai}]"] if self.on(a) else []

    def head_source(self, ai, a, rise):
        """The pressure head [m] (``rise``: the hull's displacement at the foil)."""
        return f"(p_a{ai}_h0 + hd{ai} - ({rise}))" if self.on(a) else f"h{ai}"

    def head(self, a, loop, k, ai, rise, h):
        """The pressure head [m] at step k, from the hull's ``rise`` [m] and the
        submergence ``h`` [m]."""
        return a.depth + loop.head[k, ai] - rise if self.on(a) else h


@dataclass(frozen=True)
class CavityLift(FoilTerm):
    """Past the partial-cavity limit the lift is multiplied by the cavity's lift factor
    F = R + (1 - R) S (``optiride.cavitation.cavity_lift_factor``, S the breakdown
    smoothstep, R the supercavitating ratio) and the drag gains the cavity's pressure
    drag |L| alpha_2D (1 - S), read at the step's sigma and wetted section incidence and
    held over the step; parameters sg0 = sigma at zero head [-] (sigma = sg0 + sig1 h_s),
    kb = 2 K C_La / a0 (the limit's sigma is kb |e|) and ka = C_La / a0
    (alpha_2D = ka |e|)."""

    switch = "cavity_lift"

    def values(self, a, speed):
        kappa = a.physics.section_cl_alpha / a.physics.a0
        return {"sg0": sigma_at_zero_head(speed), "kb": 2.0 * PARTIAL_CAVITY_LIMIT * kappa,
                "ka": kappa}

    def factor_source(self, ai, a, head):
        """Lines of the lift factor ``cf<ai>`` at the pressure head ``head`` [m, an
        expression] and the (stalled) effective incidence."""
        if not self.on(a):
            return []
        ea = STALL.effective(ai, a)
        r = SUPERCAVITATING_LIFT_RATIO
        return [f"cg{ai} = p_a{ai}_sg0 + p_sig1 * max({head}, 0.0)",
                f"cx{ai} = min(cg{ai} / max(p_a{ai}_kb * abs({ea}), 1.0e-30), 1.0)",
                f"cs{ai} = cx{ai} * cx{ai} * (3.0 - 2.0 * cx{ai})",
                f"cf{ai} = {r!r} + {1.0 - r!r} * cs{ai}"]

    def factor_suffix(self, ai, a):
        """The lift's factor as a source suffix: ' * cf<ai>', or '' when off."""
        return f" * cf{ai}" if self.on(a) else ""

    def drag_source(self, ai, a):
        """Lines adding the cavity's pressure drag to ``dr<ai>``."""
        if not self.on(a):
            return []
        ea = STALL.effective(ai, a)
        return [f"dr{ai} = dr{ai} + abs(l{ai}) * (p_a{ai}_ka * abs({ea})) * (1.0 - cs{ai})"]

    def factor(self, a, eff, hs, speed):
        """The lift factor [-] at the (stalled) effective incidence ``eff`` [rad] and the
        pressure head ``hs`` [m]: 1 when off."""
        if not self.on(a):
            return 1.0
        return cavity_lift_factor(cavitation_number_from_head(hs, speed), section_incidence(a, eff))

    def drag(self, a, lift, hs, eff, speed):
        """The cavity's pressure drag [kN] over a record: lift [kN], head [m], (stalled)
        effective incidence [rad] per step (0 when off)."""
        if not self.on(a):
            return 0.0
        return np.array([cavity_drag(lv, cavitation_number_from_head(hh, speed),
                                     section_incidence(a, e))
                         for lv, hh, e in zip(lift, hs, eff)])


CAVITATION = Cavitation()
SECTION_FIT = SectionFit()
STALL = Stall()
EMERGENCE = Emergence()
ORBITAL = Orbital()
SMITH = Smith()
CAVITY_LIFT = CavityLift()
#: Every optional physics, in the order of their parameters in the kernel's vector.
PHYSICS = (CAVITATION, SECTION_FIT, STALL, EMERGENCE, ORBITAL, SMITH, CAVITY_LIFT)


def physics_names(a):
    """The kernel's names of an actuator's optional-physics parameters.

    Parameters
    ----------
    a : optiride.layout.Actuator
        The actuator.

    Returns
    -------
    tuple of str
        Each object's of :data:`PHYSICS` (after ``a<i>_``), in that order.
    """
    return tuple(n for t in PHYSICS for n in t.names(a))


def physics_values(a, speed):
    """The values of an actuator's optional-physics parameters.

    Parameters
    ----------
    a : optiride.layout.Actuator
        The actuator.
    speed : float
        The ship's speed [m/s].

    Returns
    -------
    dict
        {name: value} (names as :func:`physics_names`, in its order).
    """
    v = {}
    for t in PHYSICS:
        v.update(t.parameters(a, speed))
    return v


__all__ = ["CAVITATION", "CAVITY_LIFT", "EMERGENCE", "FoilTerm", "ORBITAL", "PHYSICS",
           "SECTION_FIT", "SMITH", "STALL", "physics_names", "physics_values",
           "section_incidence", "sigma_at_zero_head"]
