"""Sea conditions and their preparation for simulation.

A :class:`SeaCondition` names what the ship meets (speed, sea state, heading, the wave
realisation's seed, duration, transient). :func:`prepare_condition` turns it, for one
vessel and one time step, into everything that is open-loop and so shared by every
candidate controller (common random numbers): the ZOH-discretised plant and sickness
filter, the wave forces and the wave elevation at each foil.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from . import waves
from .comfort import SICKNESS_FILTER
from .constants import knots_to_ms
from .statespace import discretise_siso, ship_state_space, zoh

SPEEDS_KN = (20.0, 30.0, 40.0)
#: Longest fade-in of the sea at the start of a simulation [s] (half-cosine window).
RAMP_S = 20.0


def _ramp(t, ramp_s):
    """Half-cosine fade-in 0 -> 1 over [0, ramp_s] [s]; 1 after (and for ramp_s = 0)."""
    if ramp_s <= 0.0:
        return np.ones_like(t)
    return np.where(t < ramp_s, 0.5 * (1.0 - np.cos(np.pi * np.minimum(t, ramp_s) / ramp_s)), 1.0)
SEA_METHODS = ("spectrum", "shaping_filter")
#: What the synthesised sea is periodic on: the scored record (its transient the end of
#: the record's sea), or the whole simulated time (the record a part of the period).
SEA_PERIODS = ("record", "simulation")


@dataclass(frozen=True)
class SeaCondition:
    """One sea condition the ship meets: speed, sea, heading and wave realisation.

    Attributes
    ----------
    speed_kn : float
        Ship speed [kn].
    ssn : int or None
        Sea state number (4, 5, 6), or None with ``hs`` and ``tp`` given.
    seed : int
        Seed of the wave realisation.
    duration_s : float
        The scored record [s].
    transient_s : float
        Simulated first and discarded [s].
    heading_deg : float
        Wave heading [deg], 0-360: 180 is head seas, 0 following, 90 and 270 beam
        seas (waves from starboard and from port). Below 90 and above 270 deg the
        waves overtaking the ship are met from astern (``optiride.waves``).
    spectrum : {"bretschneider", "jonswap"}
        The wave spectrum (Bretschneider is the paper's).
    method : {"spectrum", "shaping_filter"}
        Random-phase synthesis, or eq. 13's shaping filter (the paper's method,
        scaled to Hs).
    hs : float or None
        Significant wave height [m] (with ``ssn=None``).
    tp : float or None
        Peak period [s] (with ``ssn=None``).
    period : {"record", "simulation"}
        What the sea's frequency grid is the period of. "record" (default): the scored
        record is one period, and the transient is simulated on the end of the record's
        sea, so every component fills the record over whole periods: the record's
        variance of a linear response is the spectrum's on the grid, without the
        leakage of a part-period (about half the standard error of MSI, see
        docs/accuracy.md). "simulation": the whole simulated time is one period (the
        record a part of it), as runs made before this setting.

    Raises
    ------
    ValueError
        A bad field, named (``SeaCondition.heading_deg must be within 0-360 deg``).
    """

    speed_kn: float = 40.0
    ssn: int | None = 5
    seed: int = 0
    duration_s: float = 600.0
    transient_s: float = 50.0
    heading_deg: float = 180.0
    spectrum: str = "bretschneider"
    method: str = "spectrum"
    hs: float | None = None
    tp: float | None = None
    period: str = "record"

    def __post_init__(self):
        def num(name, v, positive=True, allow_zero=False):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise ValueError(f"SeaCondition.{name} must be a finite number, got {v!r}")
            if positive and (v < 0 or (v == 0 and not allow_zero)):
                raise ValueError(f"SeaCondition.{name} must be {'>= 0' if allow_zero else '> 0'}, got {v!r}")

        num("speed_kn", self.speed_kn)
        num("duration_s", self.duration_s)
        num("transient_s", self.transient_s, allow_zero=True)
        num("heading_deg", self.heading_deg, positive=False)
        if not 0.0 <= self.heading_deg <= 360.0:
            raise ValueError(f"SeaCondition.heading_deg must be within 0-360 deg, got {self.heading_deg}")
        if self.ssn is None:
            if self.hs is None or self.tp is None:
                raise ValueError("SeaCondition: give ssn, or both hs and tp")
            num("hs", self.hs, allow_zero=True)
            num("tp", self.tp)
        else:
            waves.sea_state(self.ssn)
            for name in ("hs", "tp"):
                v = getattr(self, name)
                if v is not None:
                    num(name, v, allow_zero=(name == "hs"))
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) or self.seed < 0:
            raise ValueError(f"SeaCondition.seed must be a non-negative integer, got {self.seed!r}")
        waves.spectrum_function(self.spectrum)
        if self.method not in SEA_METHODS:
            raise ValueError(f"SeaCondition.method must be one of {SEA_METHODS}, got {self.method!r}")
        if self.period not in SEA_PERIODS:
            raise ValueError(f"SeaCondition.period must be one of {SEA_PERIODS}, got {self.period!r}")
        if self.method == "shaping_filter" and not waves.is_one_to_one(self.speed, self.heading):
            raise ValueError(f"SeaCondition.method: {waves.SHAPING_FILTER_FOLLOWING} "
                             f"(heading_deg = {self.heading_deg:g})")

    @property
    def speed(self):
        """Ship speed [m/s]."""
        return knots_to_ms(self.speed_kn)

    @property
    def heading(self):
        """Heading [rad]."""
        return math.radians(self.heading_deg)

    @property
    def significant_height(self):
        """Hs [m]."""
        return self.hs if self.hs is not None else waves.sea_state(self.ssn).hs

    @property
    def modal_period(self):
        """Tp [s]."""
        return self.tp if self.tp is not None else waves.sea_state(self.ssn).tp

    @property
    def peak_encounter_frequency(self):
        """Encounter frequency of the spectral peak [rad/s] (eqs 3-7): its magnitude, the
        frequency at which it is met (in following seas the peak wave may overtake the
        ship, omega_e < 0)."""
        return abs(float(waves.encounter_frequency(2 * math.pi / self.modal_period,
                                                   self.speed, self.heading)))

    def label(self):
        """A short name of the condition, for file names and tables.

        Returns
        -------
        str
            Speed, sea, heading and seed, e.g. ``40kn-SSN5-180deg-seed0``.
        """
        sea = f"SSN{self.ssn}" if self.ssn is not None else f"Hs{self.hs:g}Tp{self.tp:g}"
        return f"{self.speed_kn:g}kn-{sea}-{self.heading_deg:g}deg-seed{self.seed}"


@dataclass(frozen=True)
class PreparedCondition:
    """Everything open-loop for one (vessel, condition, dt): the sea and what it does
    to the hull and at each actuator (the closed loop is the layout's).

    Arrays over time have length n_steps = n_transient + n_record; step k is t = k dt.
    ad (4, 4), bd (4, 2): ZOH plant; c_wva (4,), d_wva (2,): WVA output;
    force_out (n_steps, 2): wave heave force [kN] and pitch moment [kN m] at t_k;
    force_mid (n_steps, 2): the same at t_k + dt/2, held over each step (a centred
    hold: second-order accurate in dt for the smooth, precomputed wave forcing);
    sick_*: eq. 12 filter, ZOH; approximations: what this preparation had to assume.
    """

    condition: SeaCondition
    dt: float
    speed: float
    wva_x: float
    n_transient: int
    n_record: int
    ad: np.ndarray
    bd: np.ndarray
    c_wva: np.ndarray
    d_wva: np.ndarray
    force_out: np.ndarray = field(repr=False)
    force_mid: np.ndarray = field(repr=False)
    eta_cog: np.ndarray = field(repr=False)
    sick_ad: np.ndarray
    sick_bd: np.ndarray
    sick_c: np.ndarray
    sick_d: float
    approximations: tuple
    #: wave elevation [m] per step over each fitted actuator, by name
    eta_at: dict = field(default_factory=dict, repr=False)
    #: the sea's vertical orbital velocity [m/s] and dynamic pressure head [m] per step at
    #: the foils whose physics asks for them, by name
    wvel_at: dict = field(default_factory=dict, repr=False)
    head_at: dict = field(default_factory=dict, repr=False)

    @property
    def n_steps(self):
        return self.n_transient + self.n_record


def force_gains(vessel, comps, speed_kn):
    """Complex heave [kN/m] and pitch [kN m/m] gains of each wave component, and the
    approximation used (None when the vessel has the force model of this speed).

    For a speed without a printed model the nearest speed's transfer functions are kept
    fixed in *wave* frequency and remapped to this speed's encounter frequency
    (MODEL_REFERENCE s4): component of wave frequency omega gets G_ref(j omega_e,ref(omega)).
    """
    own = getattr(vessel, "wave_force_gains", None)
    if own is not None:   # a vessel with its own wave forces (optiride.hydro.ferry)
        return own(comps, speed_kn)
    fm, exact = vessel.force_model(speed_kn)
    if exact:
        s = 1j * comps.omega_e
        note = None
    else:
        u_ref = knots_to_ms(fm.speed_kn)
        s = 1j * waves.encounter_frequency(comps.omega, u_ref, comps.heading)
        note = (f"waves-to-forces at {speed_kn:g} kn: the {fm.speed_kn:g} kn model (eqs 9-10) "
                f"remapped at fixed wave frequency (not printed in the seed)")
    heave = fm.heave(s)
    pitch = fm.pitch(s)
    heave[comps.amplitude == 0] = 0.0
    pitch[comps.amplitude == 0] = 0.0
    return heave, pitch, note


def prepare_condition(vessel, condition, dt):
    """Prepare one condition for one vessel at time step dt [s] (see the class doc)."""
    if isinstance(dt, bool) or not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a positive number of seconds, got {dt!r}")
    c = condition
    n_transient = int(round(c.transient_s / dt))
    n_record = int(round(c.duration_s / dt))
    if n_record < 2:
        raise ValueError(f"SeaCondition.duration_s = {c.duration_s} s is shorter than two steps of {dt} s")
    n_steps = n_transient + n_record
    speed = c.speed
    approximations = []
    own_forces = hasattr(vessel, "wave_force_gains")   # their note names the hull's source
    if abs(c.speed_kn - 40.0) > 1e-9 and not own_forces:
        approximations.append(f"hull coefficients at {c.speed_kn:g} kn: the 40 kn set frozen at "
                              f"omega_e = 1.46 rad/s (Fig. 4 illegible in the seed)")
    rng = np.random.default_rng(c.seed)
    hs, tp = c.significant_height, c.modal_period
    # the frequency grid's period in steps; the steps before it are its continuation
    n_period = n_record if c.period == "record" else n_steps
    if c.method == "spectrum":
        spec_fn = waves.spectrum_function(c.spectrum)
        comps = waves.random_phase_components(lambda w: spec_fn(w, hs, tp), speed, n_period, dt,
                                              rng, c.heading)
    else:
        printed = c.ssn == 5 and abs(c.speed_kn - 40.0) < 1e-9 and c.heading_deg == 180.0 \
            and c.hs is None and c.tp is None
        peak = waves.SHAPING_FILTER_PEAK if printed else c.peak_encounter_frequency
        if not printed:
            approximations.append(f"shaping filter for {c.label()}: eq. 13 (SSN5, 40 kn) "
                                  f"stretched to peak at {peak:.3f} rad/s and scaled to Hs")
        comps = waves.shaping_filter_components(hs, speed, n_period, dt, rng, c.heading, peak)
    if n_period != n_steps:
        comps = replace(comps, n_lead=n_steps - n_period)
    heave_g, pitch_g, note = force_gains(vessel, comps, c.speed_kn)
    if note:
        approximations.append(note)
    fm, _ = vessel.force_model(c.speed_kn)
    if fm.phase_reference == "bow" and not own_forces:
        # eqs 9-10 map the elevation at the bow to the forces (eq. 7's phase reference);
        # a vessel's own (strip-theory) forces are referred to the c.o.g. already
        from .phase_reference import bow_force_gain

        heave_g = bow_force_gain(heave_g, comps, fm.bow_distance)
        pitch_g = bow_force_gain(pitch_g, comps, fm.bow_distance)
        approximations.append(f"waves-to-forces driven by the wave at the bow (eq. 7), "
                              f"{fm.bow_distance:g} m ahead of the c.o.g. (the vessel file's "
                              f"bow_distance_m; the seed does not give it)")
    if c.heading_deg != 180.0 and not own_forces:
        following = "" if waves.is_one_to_one(speed, c.heading) else (
            "; where a wave overtakes the ship (omega_e < 0) the gain at |omega_e| on the "
            "wave met from astern, and the up to three wave lengths met at one |omega_e| "
            "given one force gain (the fits know omega_e only, not the wave length)")
        approximations.append(f"heading {c.heading_deg:g} deg: the head-seas waves-to-forces "
                              f"transfer functions (eqs 9-10) applied at this heading's "
                              f"encounter frequencies (the seed studies head seas only)"
                              + following)
    if comps.bin is not None and hs > 0:
        spec_fn = waves.spectrum_function(c.spectrum)
        kept = (comps.significant_height() / 4.0) ** 2 / waves.spectrum_variance(
            lambda w: spec_fn(w, hs, tp))
        if kept < 0.99:
            approximations.append(
                f"sea at {c.heading_deg:g} deg, {c.speed_kn:g} kn: {100 * (1 - kept):.1f} % "
                f"of the variance is met at |omega_e| outside the synthesis band "
                f"{waves.SYNTHESIS_BAND[0]:g}-{waves.SYNTHESIS_BAND[1]:g} rad/s (the force "
                f"fits' range) and left out")
    # The sea is faded in over the first half of the transient (at most RAMP_S) so the
    # ship does not start with an impulse: the scored record is untouched, and what the
    # integrators remember of the start no longer depends on the time step.
    ramp_s = min(RAMP_S, 0.5 * n_transient * dt)
    ramp_out = _ramp(np.arange(n_steps) * dt, ramp_s)
    ramp_mid = _ramp((np.arange(n_steps) + 0.5) * dt, ramp_s)
    force_out = np.stack([comps.series(heave_g), comps.series(pitch_g)], axis=1) * ramp_out[:, None]
    force_mid = np.stack([comps.series(heave_g, t_offset=dt / 2),
                          comps.series(pitch_g, t_offset=dt / 2)], axis=1) * ramp_mid[:, None]

    a, b, c_wva, d_wva = ship_state_space(vessel.hull, vessel.wva_x)
    ad, bd = zoh(a, b, dt)
    sad, sbd, sc, sd = discretise_siso(SICKNESS_FILTER, dt)

    def eta_at(x):
        return comps.series(None, x=x) * ramp_out

    wvel_at, head_at = _sea_at_foils(vessel, comps, ramp_out)
    return PreparedCondition(
        condition=c, dt=float(dt), speed=speed, wva_x=float(vessel.wva_x),
        n_transient=n_transient, n_record=n_record,
        ad=ad, bd=bd, c_wva=c_wva, d_wva=d_wva,
        force_out=np.ascontiguousarray(force_out), force_mid=np.ascontiguousarray(force_mid),
        eta_cog=comps.series(None) * ramp_out,
        sick_ad=sad, sick_bd=sbd, sick_c=sc, sick_d=sd,
        approximations=tuple(approximations),
        eta_at={f.name: eta_at(f.x) for f in vessel.fitted_actuators},
        wvel_at=wvel_at, head_at=head_at,
    )


def _sea_at_foils(vessel, comps, ramp):
    """({name: orbital vertical velocity [m/s]}, {name: dynamic pressure head [m]}) per
    step at each fitted foil whose [foil_physics] asks for them (``orbital``, ``smith``:
    ``optiride.wavekinematics``, at the foil's still-water depth, with the sea's fade-in)."""
    from .wavekinematics import dynamic_pressure_head, orbital_vertical_velocity

    wvel, head = {}, {}
    for f in vessel.fitted_actuators:
        if f.physics is None:
            continue
        if f.physics.orbital and f.flow_terms:
            wvel[f.name] = orbital_vertical_velocity(comps, f.x, f.depth, ramp)
        if f.physics.smith and f.physics.cavitates:
            head[f.name] = dynamic_pressure_head(comps, f.x, f.depth, ramp)
    return wvel, head
