"""The seed 000 ferry on strip theory: its heave-pitch coefficients and its wave forces at
any speed and heading from a hull (``ferry110``: optiride/data/hulls/ferry110.toml),
an alternative to the assumed coefficient set of optiride/data/ferry110.toml and to the
printed 40 kn waves-to-forces transfer functions (eqs 9-10), which other speeds and
oblique headings otherwise remap.

:func:`strip_theory_ferry` returns a :class:`StripTheoryFerry`: the ferry (its foils,
WVA point, sources) with

    hull    m33 .. c55 of Table 1's names and units (t, kN, m) from strip theory at the
            condition's speed and heading, the radiation terms frozen at one encounter
            frequency (default the condition's spectral peak: seed 000's choice);
    forces  strip theory's heave force [kN/m] and pitch moment [kN m/m] per metre of
            wave amplitude at the c.o.g., for each wave component at its own wave
            frequency, heading and encounter frequency (``wave_force_gains``, read by
            ``optiride.conditions.force_gains`` and so by the batch simulator and
            ``optiride.freqdomain``).

Each is flagged in the prepared condition's ``approximations``. The forces are referred
to the wave at the c.o.g., as ``waves.WaveComponents`` are, and each foil's elevation is
taken at its own position in that frame: no bow re-referencing (that belongs to the
printed eqs 9-10 only).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..constants import knots_to_ms
from ..vessel import Hull as CoefficientHull
from ..vessel import Vessel
from . import strip
from .hull import load_hull
from .timedomain import HEAVE_PITCH, ferry_coefficients, time_domain_model

N_PER_KN = 1e-3     # N -> kN
#: Frequency grids whose strip-theory forces a ferry keeps (a few seas of one study).
MEMO_SIZE = 8


@dataclass(frozen=True)
class StripTheoryFerry(Vessel):
    """A :class:`optiride.vessel.Vessel` whose ``hull`` coefficients and wave forces come
    from strip theory on ``strip_hull`` (an :class:`optiride.hydro.hull.Hull`) at
    ``strip_speed_kn`` [kn]; ``omega_freeze`` [rad/s] the encounter frequency of the
    frozen radiation terms; ``strip_notes`` what the model still is."""

    strip_hull: Any = None
    strip_speed_kn: float = 40.0
    omega_freeze: float = 1.46
    strip_notes: tuple = ()
    #: forces already computed, by (heading, wave frequencies): every seed of a sea on
    #: the same time grid has the same components' frequencies (only their phases
    #: differ), so the strip-theory solve is done once per grid. Not model data: a
    #: variant made with dataclasses.replace starts with an empty one.
    _force_memo: dict = field(default_factory=dict, init=False, compare=False, repr=False)

    def __post_init__(self):
        super().__post_init__()
        if self.strip_hull is None:
            raise ValueError("strip_hull: a strip-theory ferry needs its hull")

    def describe(self):
        """The ferry's record (:meth:`Vessel.describe`) with what strip theory replaced:
        ``forces`` lists the printed models kept for reference only."""
        d = super().describe()
        d["strip_theory"] = {"hull": self.strip_hull.name, "speed_kn": self.strip_speed_kn,
                             "omega_freeze_rad_s": self.omega_freeze,
                             "replaces": ["hull", "forces"], "notes": list(self.strip_notes)}
        return d

    def wave_force_gains(self, comps, speed_kn):
        """(heave [kN/m], pitch [kN m/m], note) per wave component of ``comps`` (its
        ``omega`` [rad/s], ``heading`` [rad], ``amplitude``), at ``speed_kn`` [kn]."""
        if abs(speed_kn - self.strip_speed_kn) > 1e-9:
            raise ValueError(f"speed_kn: this strip-theory ferry was built for "
                             f"{self.strip_speed_kn:g} kn (hull coefficients of that "
                             f"speed), not {speed_kn:g} kn; build one per speed")
        omega = np.asarray(comps.omega, float)
        amp = np.asarray(comps.amplitude)
        keep = (omega > 0) & (amp != 0)
        heave = np.zeros(omega.shape, complex)
        pitch = np.zeros(omega.shape, complex)
        if np.any(keep):
            key = (float(comps.heading), omega[keep].tobytes())
            if key not in self._force_memo:
                r = strip.raos(self.strip_hull, knots_to_ms(speed_kn), [key[0]], omega[keep])
                if len(self._force_memo) >= MEMO_SIZE:
                    self._force_memo.pop(next(iter(self._force_memo)))
                # strip theory writes a wave that overtakes the ship (omega_e < 0) at
                # |omega_e| on the conjugate wave; WaveComponents take the gain at the
                # signed omega_e (its conjugate), and fold it back themselves
                over = r.omega_e[0] < 0
                f3 = r.force[0, :, strip.DOFS.index("heave")] * N_PER_KN
                f5 = r.force[0, :, strip.DOFS.index("pitch")] * N_PER_KN
                self._force_memo[key] = (np.where(over, np.conj(f3), f3),
                                         np.where(over, np.conj(f5), f5))
            heave[keep], pitch[keep] = self._force_memo[key]
        return heave, pitch, "; ".join(self.strip_notes)


def strip_theory_ferry(vessel, condition, hull="ferry110", omega_freeze=None):
    """The ferry ``vessel`` (an :class:`optiride.vessel.Vessel`) with its hull
    coefficients and wave forces from strip theory on ``hull`` (a built-in name, a
    vessel file or an :class:`optiride.hydro.hull.Hull`), for ``condition``'s speed
    (> 0) and heading (a :class:`optiride.conditions.SeaCondition`); radiation terms
    frozen at ``omega_freeze`` [rad/s] or, by default, at the condition's peak encounter
    frequency."""
    h = load_hull(hull) if isinstance(hull, (str, bytes)) or hasattr(hull, "__fspath__") \
        else hull
    if not condition.speed > 0:
        raise ValueError("speed_kn: strip theory's frozen model needs a forward speed > 0")
    w = condition.peak_encounter_frequency if omega_freeze is None else omega_freeze
    if not (isinstance(w, (int, float)) and math.isfinite(w) and w > 0):
        raise ValueError(f"omega_freeze: must be > 0 rad/s, got {w!r}")
    model = time_domain_model(h, condition.speed, condition.heading, [1.0], dofs=HEAVE_PITCH,
                              omega_freeze=float(w))
    coeffs = CoefficientHull(**ferry_coefficients(model), xc=0.0, damping_scale=1.0)
    notes = (f"hull coefficients and wave forces at {condition.speed_kn:g} kn, "
             f"{condition.heading_deg:g} deg from strip theory (STF 1970, Lewis sections, "
             f"no transom terms, deep water) on the hull '{h.name}', radiation terms "
             f"frozen at omega_e = {float(w):.3f} rad/s; "
             + "; ".join(h.approximations),)
    sources = dict(vessel.sources)
    sources["hull"] = f"strip theory (optiride.hydro.ferry) on {h.name}"
    sources["forces"] = "strip theory (optiride.hydro.ferry): Froude-Krylov + diffraction"
    return StripTheoryFerry(**{f.name: getattr(vessel, f.name)
                               for f in dataclasses.fields(Vessel)
                               if f.name not in ("hull", "sources")},
                            hull=coeffs, sources=sources, strip_hull=h,
                            strip_speed_kn=float(condition.speed_kn), omega_freeze=float(w),
                            strip_notes=notes)


__all__ = ["StripTheoryFerry", "strip_theory_ferry"]
