"""The closed loop as data: one immutable description that every implementation reads.

A :class:`Layout` says what the loop is made of:

* ``plant``: the hull as an n-DOF linear plant, M q'' + B q' + C q = F (inertia,
  damping, stiffness matrices; generalised forces F per DOF). States are ordered
  (q_0, q_0', q_1, q_1', ...) and named ``<dof>`` and ``<dof>_rate``, inputs
  ``<dof>_force``, as python-control names signals;
* ``actuators``: control surfaces, each with its kind, the generalised force its lift
  gives on each DOF, its immersion and incidence as linear forms of the state, its
  limits, servo, lift effectiveness and section data;
* ``outputs``: measured signals, linear in the state and the total force
  (y = c x + d F: an acceleration at a point, a rate, an angle), referred to by name
  by controllers and metrics;
* ``filters``: continuous SISO filters on an output (the eq. 12 sickness weighting);
* ``controllers``: per-candidate discrete blocks, one per actuator: a PID from each of
  one or more named outputs (a SISO PID, a MIMO PID, or static output feedback when
  only proportional terms are given), and optionally a gain for the mean command;
* ``metrics``: the registry (``optiride.metrics``) of what is reported, its unit, how
  it is reduced over the record and its finite value for a diverged run;
* ``design``: actuator sizes made per-candidate design variables
  (:class:`DesignVariable`): extra columns of the gains array, after the controller
  gains, named ``<prefix>_area_m2`` (the actuator's planform area [m^2]) and
  ``<prefix>_rate_max_rad_s`` (its rate limit [rad/s]). Geometric similarity is kept:
  span and chord scale with sqrt(A / A_0), so the aspect ratio and the lift slope
  C_La do not change; lift scales with A (eq. 15's 0.5 rho A C_La U^2), the emergence
  ramp depth and the chord of ``FoilModel.emergence`` with sqrt(A / A_0). The depth,
  position, stroke, servo lag and section stay those of the actuator. A_0 is the
  actuator's own ``area``; at A = A_0 the loop is the plain layout's, bit for bit.

The compiled kernel (``optiride.kernel``) is generated for a layout: its sizes, the
coefficients that are structurally 0 or 1, the controllers' wiring and the accumulators
the metrics need are fixed in the generated source, every other number is a run-time
parameter; the plain reference loop (``optiride.reference``) and the linear frequency-domain loop
read the same description. Gains are addressed by name (``Layout.gain_names``), in
the order of the controllers and, inside one, of its inputs and terms.

Linear forms are tuples of floats; a coefficient that is exactly 0 or 1 is a
structural fact (the kernel omits it), any other value is a parameter.
Units: SI with the seed's tonnes and kN (kN / t = m/s^2), radians.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .controllers import PIDStructure

ACTUATOR_KINDS = ("foil", "flap", "fin")
PID_TERMS = ("p", "i", "d")
_TERM_GAIN = {"p": "kp", "i": "ki", "d": "kd"}


def _floats(name, values, n=None):
    try:
        t = tuple(float(v) for v in values)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of numbers, got {values!r}") from None
    if n is not None and len(t) != n:
        raise ValueError(f"{name} must have {n} entries, got {len(t)}")
    if not all(math.isfinite(v) for v in t):
        raise ValueError(f"{name} must be finite, got {t}")
    return t


def _matrix(name, m, n):
    rows = tuple(_floats(f"{name}[{i}]", r, n) for i, r in enumerate(m))
    if len(rows) != n:
        raise ValueError(f"{name} must be {n} x {n}, got {len(rows)} rows")
    return rows


@dataclass(frozen=True)
class Plant:
    """M q'' + B q' + mu + C q = F over ``dofs``; ``dof_units``: the unit of each q
    ('m' or 'rad'); mass [t, t m, t m^2], damping [kN s/m ...], stiffness [kN/m ...].
    ``memory`` (optional): a radiation memory term mu = c z [kN, kN m], z' = a z + b q'
    (``optiride.hydro.radiation``), as (a [n_z, n_z], b [n_z, n], c [n, n_z]); its n_z
    states follow the DOFs' in the state vector (none by default)."""

    dofs: tuple
    dof_units: tuple
    mass: tuple
    damping: tuple
    stiffness: tuple
    memory: tuple = ()

    def __post_init__(self):
        n = len(self.dofs)
        if n < 1 or len(set(self.dofs)) != n or len(self.dof_units) != n:
            raise ValueError(f"plant: dofs {self.dofs!r} must be distinct names with a unit each")
        for name in ("mass", "damping", "stiffness"):
            object.__setattr__(self, name, _matrix(f"plant.{name}", getattr(self, name), n))
        if np.linalg.det(np.array(self.mass)) <= 0.0:
            raise ValueError("plant.mass must be non-singular (positive determinant)")
        if self.memory:
            try:
                a, b, c = self.memory
            except (TypeError, ValueError):
                raise ValueError("plant.memory must be (a, b, c)") from None
            nz = len(a)
            mem = (_matrix("plant.memory a", a, nz),
                   tuple(_floats(f"plant.memory b[{i}]", r, n) for i, r in enumerate(b)),
                   tuple(_floats(f"plant.memory c[{i}]", r, nz) for i, r in enumerate(c)))
            if len(mem[1]) != nz or len(mem[2]) != n:
                raise ValueError(f"plant.memory: b must be {nz} x {n} and c {n} x {nz}")
            object.__setattr__(self, "memory", mem)

    @property
    def n_dof(self):
        return len(self.dofs)

    @property
    def n_memory(self):
        """States of the radiation memory term (0 without one)."""
        return len(self.memory[0]) if self.memory else 0

    @property
    def n_states(self):
        return 2 * len(self.dofs) + self.n_memory

    @property
    def state_names(self):
        return (tuple(s for d in self.dofs for s in (d, f"{d}_rate"))
                + tuple(f"memory_{k}" for k in range(self.n_memory)))

    def state_space(self):
        """Continuous (A [n_states, n_states], B [n_states, n]) with states (q_0, q_0',
        q_1, q_1', ..., then the memory term's z) and inputs F; the inertia matrix is
        inverted here."""
        n = self.n_dof
        ns = self.n_states
        minv = np.linalg.inv(np.array(self.mass))
        kq = minv @ np.array(self.stiffness)
        bq = minv @ np.array(self.damping)
        a = np.zeros((ns, ns))
        b = np.zeros((ns, n))
        for i in range(n):
            a[2 * i, 2 * i + 1] = 1.0
            for j in range(n):
                a[2 * i + 1, 2 * j] = -kq[i, j]
                a[2 * i + 1, 2 * j + 1] = -bq[i, j]
            b[2 * i + 1, :] = minv[i, :]
        if self.n_memory:
            ma, mb, mc = (np.array(x) for x in self.memory)
            z = slice(2 * n, ns)
            a[z, z] = ma
            a[z, 1:2 * n:2] = mb                    # z' = a z + b q'
            a[1:2 * n:2, z] = -minv @ mc            # q'' gets -M^-1 mu
        return a, b

    def position(self, dof):
        """Index of a DOF's position in the state vector."""
        return 2 * self.dofs.index(dof)


@dataclass(frozen=True)
class Output:
    """A measured signal y = c . x + d . F [unit] (x the plant state, F the total
    generalised force at the same instant). ``gain_units``: the unit tokens that name
    a PID's kp, ki, kd on this output in gain names (e.g. 'rad_per_ms2');
    ``history``: the signal's name in time histories; ``diverge_above``: a run whose
    |y| exceeds this (or is not finite) is declared diverged (None: not watched)."""

    name: str
    unit: str
    c: tuple
    d: tuple
    gain_units: tuple = ("", "", "")
    history: str = ""
    diverge_above: float | None = None

    def checked(self, plant):
        return _replace(self, c=_floats(f"output {self.name}.c", self.c, plant.n_states),
                        d=_floats(f"output {self.name}.d", self.d, plant.n_dof))


@dataclass(frozen=True)
class Filter:
    """A continuous SISO filter num(s)/den(s) (descending powers) on the output
    ``input``; the filtered signal is named ``name`` (history ``history``)."""

    name: str
    input: str
    num: tuple
    den: tuple
    unit: str = ""
    history: str = ""


@dataclass(frozen=True)
class FoilModel:
    """An actuator's physics beyond eq. 15's linear lift; every field's default is the
    seed's model (``docs/physics_fixes.md``). Each switch (every field but the numbers
    a0 and section_cl_alpha) is read, by the kernel and the reference alike, through its
    one object of ``optiride.foil_terms.PHYSICS``: a new switch comes with its object.

    cavitates: whether a leading-edge suction peak applies (False for a transom flap in
    ventilated flow: its cavitation quantities are 0);
    section_fit: (c0, c1, c2, c3) of the section's -Cp,min = c0 + c1|a| + c2 a^2 +
    c3|a|^3 at the *section* incidence a = alpha_2D = C_L / a0 [rad]
    (``optiride.sections``), or None for the actuator's ``cpmin`` quadratic read at the
    effective incidence (the seed's reading);
    a0 [1/rad]: the section's lift slope; section_cl_alpha [1/rad]: the foil's own 3-D
    lift slope C_La that gives C_L = C_La alpha_eff (without the calibrated lift scale,
    an effective-area factor);
    stall: (C_L,max [-], blend [rad]) with C_L saturating at C_L,max past alpha_s =
    C_L,max / C_La (``optiride.stall``), or None for linear lift;
    emergence: (ramp depth [m], chord [m] or 0) for a lift fraction rising from 0 at the
    surface to 1 at the ramp depth (``optiride.emergence``; a chord > 0 adds the
    free-surface proximity factor), or None for the seed's switch (full lift when
    submerged, none out of the water);
    orbital: the sea's vertical orbital velocity enters eq. 17's flow angle;
    smith: the cavitation number takes the still-water depth plus the wave's dynamic
    pressure head instead of the local submergence;
    cavity_lift: past inception the lift is multiplied by the cavity's lift factor and the
    drag gains the cavity's pressure drag (``optiride.cavitation.cavity_lift_factor``,
    ``cavity_drag``), read at the step's wetted section incidence and sigma (a foil that
    cavitates only)."""

    cavitates: bool = True
    section_fit: tuple | None = None
    a0: float = 2.0 * math.pi
    section_cl_alpha: float = 0.0
    stall: tuple | None = None
    emergence: tuple | None = None
    orbital: bool = False
    smith: bool = False
    cavity_lift: bool = False

    def checked(self, where):
        if self.cavity_lift and not (self.cavitates and self.section_fit is not None):
            raise ValueError(f"{where}.cavity_lift needs a cavitating foil with a section fit")
        if self.section_fit is not None:
            fit = _floats(f"{where}.section_fit", self.section_fit, 4)
            if not (self.a0 > 0 and self.section_cl_alpha > 0):
                raise ValueError(f"{where}: a section fit needs a0 > 0 and section_cl_alpha > 0")
            object.__setattr__(self, "section_fit", fit)
        if self.stall is not None:
            st = _floats(f"{where}.stall", self.stall, 2)
            if not (st[0] > 0 and st[1] > 0 and self.section_cl_alpha > 0):
                raise ValueError(f"{where}.stall: C_L,max and blend must be > 0 (and "
                                 f"section_cl_alpha > 0), got {st}")
            if not st[1] < st[0] / self.section_cl_alpha:
                raise ValueError(f"{where}.stall: the blend must be below the stall angle")
            object.__setattr__(self, "stall", st)
        if self.emergence is not None:
            em = _floats(f"{where}.emergence", self.emergence, 2)
            if not (em[0] > 0 and em[1] >= 0):
                raise ValueError(f"{where}.emergence: ramp depth must be > 0 m and chord >= 0 m, got {em}")
            object.__setattr__(self, "emergence", em)
        return self

    @property
    def stall_angle(self):
        """alpha_s = C_L,max / C_La [rad] (None without a stall model)."""
        return None if self.stall is None else self.stall[0] / self.section_cl_alpha


@dataclass(frozen=True)
class Actuator:
    """A control surface whose lift [kN] is lift_gain x incidence (eq. 15), zero out of
    the water, with lift_gain = 0.5 rho A C_La U^2 x lift_scale [kN/rad]: area A
    [m^2], cl_alpha C_La [1/rad], lift_scale a calibrated multiplier [-].

    kind: 'foil' (a lifting foil, eq. 17 flow terms when ``flow_velocity`` is given),
    'flap' (a transom flap), 'fin' (a roll fin); prefix: the metric and gain prefix
    ('tf'); active: False for a placeholder that keeps the layout's gains but gives no
    force and zero metrics (a ship without it);
    force: generalised force on each DOF per kN of lift [kN/kN, kN m/kN];
    depth [m]: still-water depth; immersion: the hull's displacement of the actuator
    towards the surface as a linear form of the state [m]; eta_x [m]: where the wave
    elevation that covers it is taken (ahead of the c.o.g.);
    incidence: angle terms added to the mechanical angle, linear in the state [rad]
    (eq. 17: -x5); flow_velocity: the flow's velocity normal to the foil as a linear
    form of the state [m/s] (eq. 17: dx3 - x dx5), whose arctan over U is subtracted
    from the incidence, or None;
    angle_min, angle_max [rad], rate_max [rad/s], servo_time [s] (first-order lag),
    sign: the feedback sign (+1/-1) that makes positive gains oppose the measured
    output; cpmin: (c0, c1 [1/deg], c2 [1/deg^2]) of -Cp,min(alpha) at the effective
    incidence (used when ``physics`` has no section fit); physics: the
    :class:`FoilModel` (stall, emergence, section, orbital velocity, Smith)."""

    name: str
    prefix: str
    kind: str
    area: float
    cl_alpha: float
    force: tuple
    depth: float
    immersion: tuple
    eta_x: float
    incidence: tuple
    flow_velocity: tuple | None
    angle_min: float
    angle_max: float
    rate_max: float
    servo_time: float
    sign: float
    cpmin: tuple = (0.41, 0.16, 0.035)
    lift_scale: float = 1.0
    active: bool = True
    physics: FoilModel = field(default_factory=FoilModel)

    def lift_gain(self, speed):
        """Eq. 15's gain 0.5 rho A C_La U^2 x lift_scale [kN/rad] at speed [m/s]; 0 for an
        inactive placeholder."""
        from .actuators import lift_coefficient

        if not self.active:
            return 0.0
        return lift_coefficient(self.area, self.cl_alpha, speed) * self.lift_scale

    def checked(self, plant):
        if self.kind not in ACTUATOR_KINDS:
            raise ValueError(f"actuator {self.name}.kind must be one of {ACTUATOR_KINDS}, got {self.kind!r}")
        if self.sign not in (-1.0, 1.0):
            raise ValueError(f"actuator {self.name}.sign must be +1 or -1, got {self.sign!r}")
        if not self.angle_min <= self.angle_max:
            raise ValueError(f"actuator {self.name}: angle_min must be <= angle_max")
        if not (self.rate_max > 0 and math.isfinite(self.rate_max)):
            raise ValueError(f"actuator {self.name}.rate_max must be a positive number")
        n = plant.n_states
        flow = self.flow_velocity
        return _replace(
            self, force=_floats(f"actuator {self.name}.force", self.force, plant.n_dof),
            immersion=_floats(f"actuator {self.name}.immersion", self.immersion, n),
            incidence=_floats(f"actuator {self.name}.incidence", self.incidence, n),
            flow_velocity=None if flow is None else _floats(f"actuator {self.name}.flow_velocity", flow, n),
            cpmin=_floats(f"actuator {self.name}.cpmin", self.cpmin, 3),
            physics=_replace(self.physics).checked(f"actuator {self.name}.physics"))


@dataclass(frozen=True)
class ControllerInput:
    """One output a controller feeds back, with the PID terms it uses ('p', 'i', 'd')."""

    output: str
    terms: tuple = PID_TERMS


@dataclass(frozen=True)
class Controller:
    """The controller of one actuator: command = u0 + s (sum over inputs of
    Kp e + Ki int e dt + Kd de/dt filtered) with s the actuator's sign, u0 the 'mean'
    gain [rad] when ``bias`` is set (else 0); anti-windup by back-calculation on the
    one integrator (``optiride.controllers``)."""

    actuator: str
    inputs: tuple
    bias: bool = False


#: Design quantities of an actuator: quantity -> (gain-name suffix, unit).
DESIGN_QUANTITIES = {"area": ("area_m2", "m^2"), "rate_max": ("rate_max_rad_s", "rad/s")}


@dataclass(frozen=True)
class DesignVariable:
    """An actuator's ``quantity`` ('area' [m^2] or 'rate_max' [rad/s], see
    ``DESIGN_QUANTITIES``) read per candidate from its own gains column."""

    actuator: str
    quantity: str


@dataclass(frozen=True)
class Layout:
    """The closed loop (see the module doc). ``pid``: the derivative filter and the
    anti-windup time, shared by every controller."""

    plant: Plant
    actuators: tuple
    outputs: tuple
    controllers: tuple
    metrics: tuple
    filters: tuple = ()
    pid: PIDStructure = field(default_factory=PIDStructure)
    name: str = "loop"
    design: tuple = ()

    def __post_init__(self):
        p = self.plant
        object.__setattr__(self, "actuators", tuple(a.checked(p) for a in self.actuators))
        object.__setattr__(self, "outputs", tuple(o.checked(p) for o in self.outputs))
        for kind, items in (("actuator", self.actuators), ("output", self.outputs),
                            ("filter", self.filters)):
            names = [i.name for i in items]
            if len(set(names)) != len(names):
                raise ValueError(f"layout: duplicate {kind} names {names}")
        outs = {o.name for o in self.outputs}
        for f in self.filters:
            if f.input not in outs:
                raise ValueError(f"filter {f.name}: unknown input output {f.input!r}")
        acts = [a.name for a in self.actuators]
        if sorted(c.actuator for c in self.controllers) != sorted(acts):
            raise ValueError(f"layout: one controller per actuator {acts}, got "
                             f"{[c.actuator for c in self.controllers]}")
        order = {n: i for i, n in enumerate(acts)}
        object.__setattr__(self, "controllers",
                           tuple(sorted(self.controllers, key=lambda c: order[c.actuator])))
        for c in self.controllers:
            if not c.inputs and not c.bias:
                raise ValueError(f"controller of {c.actuator}: no input and no bias")
            for ci in c.inputs:
                if ci.output not in outs:
                    raise ValueError(f"controller of {c.actuator}: unknown output {ci.output!r}")
                if not ci.terms or any(t not in PID_TERMS for t in ci.terms):
                    raise ValueError(f"controller of {c.actuator}: terms {ci.terms!r} must "
                                     f"be a non-empty subset of {PID_TERMS}")
        names = [m.name for m in self.metrics]
        if len(set(names)) != len(names):
            raise ValueError(f"layout: duplicate metric names {names}")
        seen = set()
        for dv in self.design:
            if not isinstance(dv, DesignVariable) or dv.quantity not in DESIGN_QUANTITIES:
                raise ValueError(f"layout.design: {dv!r} must be a DesignVariable of a "
                                 f"quantity in {tuple(DESIGN_QUANTITIES)}")
            if dv.actuator not in acts:
                raise ValueError(f"layout.design: unknown actuator {dv.actuator!r}; the "
                                 f"layout's: {', '.join(acts)}")
            if not self.actuator(dv.actuator).active:
                raise ValueError(f"layout.design: actuator {dv.actuator!r} is not fitted")
            if (dv.actuator, dv.quantity) in seen:
                raise ValueError(f"layout.design: {dv.actuator}.{dv.quantity} given twice")
            seen.add((dv.actuator, dv.quantity))
        gains = self.gain_names
        if len(set(gains)) != len(gains):
            raise ValueError(f"layout: duplicate gain names {gains}")

    # -- names ---------------------------------------------------------------------
    def actuator(self, name):
        for a in self.actuators:
            if a.name == name:
                return a
        raise KeyError(name)

    def output(self, name):
        for o in self.outputs:
            if o.name == name:
                return o
        raise KeyError(name)

    def gain_slots(self):
        """One (actuator index, input index or None for the bias, term) per gain, in
        gain-column order."""
        slots = []
        for ai, c in enumerate(self.controllers):
            for ii, ci in enumerate(c.inputs):
                for t in PID_TERMS:
                    if t in ci.terms:
                        slots.append((ai, ii, t))
            if c.bias:
                slots.append((ai, None, "bias"))
        return tuple(slots)

    @property
    def gain_names(self):
        """Gain column names, with units: ``<prefix>_<kp|ki|kd>[_<output>]_<unit>`` (the
        output is named for every input but a controller's first), and
        ``<prefix>_mean_rad`` for a bias."""
        names = []
        for ai, ii, t in self.gain_slots():
            a = self.actuators[ai]
            if t == "bias":
                names.append(f"{a.prefix}_mean_rad")
                continue
            ci = self.controllers[ai].inputs[ii]
            unit = self.output(ci.output).gain_units[PID_TERMS.index(t)]
            mid = "" if ii == 0 else f"_{ci.output}"
            names.append(f"{a.prefix}_{_TERM_GAIN[t]}{mid}" + (f"_{unit}" if unit else ""))
        for ai, q in self.design_slots():
            names.append(f"{self.actuators[ai].prefix}_{DESIGN_QUANTITIES[q][0]}")
        return tuple(names)

    def design_slots(self):
        """One (actuator index, quantity) per design column, in column order (after the
        ``gain_slots`` columns)."""
        index = {a.name: i for i, a in enumerate(self.actuators)}
        return tuple((index[dv.actuator], dv.quantity) for dv in self.design)

    def design_defaults(self):
        """The actuators' own values of the design columns (area [m^2], rate_max
        [rad/s]), in column order: the plain layout's loop."""
        return tuple(float(getattr(self.actuators[ai], q)) for ai, q in self.design_slots())

    @property
    def n_gains(self):
        """Columns of the gains array: controller gains, then design variables."""
        return len(self.gain_slots()) + len(self.design)

    @property
    def metric_names(self):
        return tuple(m.name for m in self.metrics)

    @property
    def metric_units(self):
        return {m.name: m.unit for m in self.metrics}


def _replace(obj, **changes):
    import dataclasses

    return dataclasses.replace(obj, **changes)


__all__ = ["ACTUATOR_KINDS", "DESIGN_QUANTITIES", "DesignVariable", "Actuator", "FoilModel", "Controller", "ControllerInput", "Filter", "Layout",
           "Output", "PID_TERMS", "Plant"]
