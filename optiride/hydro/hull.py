"""A hull as data: stations of Lewis sections (beam, draught, area) with the ship's mass
properties, from an offsets table or from main dimensions.

Coordinates: x [m] forward from midship (Lpp / 2), z [m] up from the keel. Every length
is in metres, mass in kg, density in kg/m^3. ``Hull`` is frozen; variants are made with
``dataclasses.replace``. ``load_hull(name_or_path)`` reads a TOML file (the built-ins
``kcs``, ``kcs-t2015-model``, ``series60-50m``, ``ferry110`` live in optiride/data/hulls/).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from optiride.constants import G
from optiride.hydro import conformal

RHO_WATER = 1025.0   # kg/m^3, sea water: optiride.constants.RHO_SEA (1.025 t/m^3)
HULL_DIR = Path(__file__).resolve().parent.parent / "data" / "hulls"
BUILTIN_HULLS = ("ferry110", "kcs", "kcs-lines", "kcs-offsets", "kcs-t2015-model",
                 "kcs-t2015-model-lines", "kcs-t2015-model-offsets", "series60-50m")


def _finite_positive(name, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ValueError(f"{name}: must be a finite number > 0, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class Hull:
    """Stations of a hull and its mass properties.

    ``x`` [m] station positions forward of midship (strictly increasing), ``dx`` [m] the
    integration weight of each station, ``beam`` [m] waterline beam, ``draught`` [m]
    section draught, ``area`` [m^2] submerged section area; ``lpp`` [m]; ``kg`` [m] centre
    of gravity above the keel, ``lcg`` [m] forward of midship; radii of gyration ``kxx``,
    ``kyy``, ``kzz`` [m]; ``gm`` [m] transverse metacentric height (None: from the
    sections, KB + BM - KG); ``rho`` [kg/m^3]; ``midship_coefficient`` Cm [-] (read by
    Ikeda's roll damping). ``sources`` names where each number came from;
    ``approximations`` what the hull still is. ``section_maps`` [n_stations, 1 + N]
    (optional): each station's N-term conformal map, M [m] then a_1, a_3, ... [-]
    (:mod:`optiride.hydro.conformal`; M = 0 where a station has no wetted contour); when
    given, strip theory uses these sections instead of Lewis forms of beam, draught and
    area. ``centroid_depth`` [n_stations] (optional, m): each section's area centroid
    below the waterline (a hull from offsets), used for KB, the Froude-Krylov pitch
    moment's (z - zG) part and the submerged stations ahead of the stem.
    """

    name: str
    x: np.ndarray
    dx: np.ndarray
    beam: np.ndarray
    draught: np.ndarray
    area: np.ndarray
    lpp: float
    kg: float
    lcg: float
    kxx: float
    kyy: float
    kzz: float
    gm: float | None = None
    rho: float = RHO_WATER
    midship_coefficient: float = 0.98
    sources: dict = field(default_factory=dict)
    approximations: tuple = ()
    section_maps: np.ndarray | None = None
    centroid_depth: np.ndarray | None = None

    def __post_init__(self):
        for name in ("x", "dx", "beam", "draught", "area"):
            arr = np.asarray(getattr(self, name), float)
            if arr.ndim != 1 or arr.size < 3:
                raise ValueError(f"{name}: need a 1-D array of at least 3 stations")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"{name}: must be finite")
            object.__setattr__(self, name, arr)
        n = self.x.size
        for name in ("dx", "beam", "draught", "area"):
            if getattr(self, name).size != n:
                raise ValueError(f"{name}: {getattr(self, name).size} values for {n} stations")
        if np.any(np.diff(self.x) <= 0):
            raise ValueError("x: station positions must be strictly increasing")
        if np.any(self.draught < 0):
            raise ValueError("draught: a section draught is negative")
        if np.any(self.beam < 0) or np.any(self.area < 0):
            raise ValueError("beam, area: must be >= 0")
        for name in ("lpp", "kxx", "kyy", "kzz", "rho"):
            _finite_positive(name, getattr(self, name))
        if not (math.isfinite(self.kg) and self.kg > 0):
            raise ValueError(f"kg: must be a finite height above the keel > 0, got {self.kg!r}")
        if not math.isfinite(self.lcg) or abs(self.lcg) > self.lpp / 2:
            raise ValueError(f"lcg: must be within the ship's length, got {self.lcg!r}")
        if self.gm is not None and not math.isfinite(self.gm):
            raise ValueError("gm: must be finite")
        if self.section_maps is not None:
            maps = np.asarray(self.section_maps, float)
            if maps.ndim != 2 or maps.shape[0] != n or maps.shape[1] < 2:
                raise ValueError(f"section_maps: need [{n} stations, 1 + N terms], got "
                                 f"shape {maps.shape}")
            if not np.all(np.isfinite(maps)) or np.any(maps[:, 0] < 0):
                raise ValueError("section_maps: must be finite with scales M >= 0")
            object.__setattr__(self, "section_maps", maps)
        if self.centroid_depth is not None:
            cd = np.asarray(self.centroid_depth, float)
            if cd.shape != (n,) or not np.all(np.isfinite(cd)) or np.any(cd < 0):
                raise ValueError(f"centroid_depth: need {n} finite depths >= 0 m")
            object.__setattr__(self, "centroid_depth", cd)

    # --- hydrostatics (from the stations) ------------------------------------------
    @property
    def volume(self):
        """Displaced volume [m^3]."""
        return float(np.sum(self.area * self.dx))

    @property
    def mass(self):
        """Displacement mass [kg]."""
        return self.rho * self.volume

    @property
    def waterplane_area(self):
        """Waterplane area [m^2]."""
        return float(np.sum(self.beam * self.dx))

    @property
    def draught_mean(self):
        """Largest section draught [m] (the design draught T)."""
        return float(self.draught.max())

    @property
    def beam_max(self):
        return float(self.beam.max())

    @property
    def block_coefficient(self):
        return self.volume / (self.lpp * self.beam_max * self.draught_mean)

    @property
    def x_cg(self):
        """Station positions measured from the centre of gravity [m]."""
        return self.x - self.lcg

    @property
    def kb(self):
        """Centre of buoyancy above the keel [m]: each section's centroid (the offsets'
        own where the hull has them, ``centroid_depth`` below the waterline at the
        draught T; else Morrish's estimate KB_s = T_s (5/6 - sigma_s/3), exact for a
        rectangle and a triangle), volume-weighted."""
        if self.centroid_depth is not None:
            return float(self.draught_mean - np.sum(self.centroid_depth * self.area * self.dx)
                         / self.volume)
        sig = np.where(self.beam * self.draught > 0,
                       self.area / np.maximum(self.beam * self.draught, 1e-12), 0.0)
        kb_s = self.draught * (5.0 / 6.0 - sig / 3.0)
        return float(np.sum(kb_s * self.area * self.dx) / self.volume)

    @property
    def bm(self):
        """Transverse metacentric radius I_T / V [m], I_T = int b^3/12 dx."""
        return float(np.sum(self.beam**3 / 12.0 * self.dx) / self.volume)

    @property
    def gm_used(self):
        """GM [m]: the given one, else KB + BM - KG."""
        return self.gm if self.gm is not None else self.kb + self.bm - self.kg


# ------------------------------------------------------------------------------------
# Builders


def _two_sided_exponents(mean, centroid):
    """Exponents (n_aft, n_fwd) of f = 1 - |xi|^n on each side of midship, xi in [-1, 1],
    whose mean over [-1, 1] is ``mean`` and whose centroid is ``centroid`` (in units of
    L/2, forward positive). With u = 1/(n+1): mean = 1 - (u_a + u_f)/2 and
    centroid = (u_a/(1+u_a) - u_f/(1+u_f)) / (2 mean)."""
    s = 2.0 * (1.0 - mean)
    if not 0.0 < s < 2.0:
        raise ValueError(f"coefficient {mean!r}: must be between 0 and 1")

    def resid(ua):
        uf = s - ua
        return (ua / (1 + ua) - uf / (1 + uf)) / (2 * mean) - centroid
    lo, hi = 1e-6, s - 1e-6
    if resid(lo) * resid(hi) > 0:
        raise ValueError(f"centroid {centroid * 1:.3f} (of L/2) cannot be reached with "
                         f"a fullness of {mean:.3f}")
    ua = brentq(resid, lo, hi, xtol=1e-12)
    uf = s - ua
    return 1.0 / ua - 1.0, 1.0 / uf - 1.0


def _shape(xi, n_aft, n_fwd):
    n = np.where(xi < 0, n_aft, n_fwd)
    return 1.0 - np.abs(xi) ** n


def hull_from_main_dimensions(name, lpp, beam, draught, cb, cm, cwp, lcb, kg, kxx, kyy,
                              kzz=None, lcf=None, lcg=None, gm=None, n_stations=21,
                              rho=RHO_WATER, sources=None):
    """A hull of Lewis sections from main dimensions: Lpp, B, T [m], block, midship and
    waterplane coefficients Cb, Cm, Cwp [-], LCB [m forward of midship].

    Sectional area curve A(x) = Am (1 - |xi|^n) and waterline beam b(x) = B (1 - |xi|^m)
    with different exponents fore and aft, chosen so that the prismatic coefficient
    Cp = Cb / Cm and LCB, and Cwp and LCF (default LCB), are exact; constant draught;
    ``n_stations`` equal strips, stations at their centres (midpoint rule). Each
    section's area coefficient is A / (b T), moved into the Lewis-valid range where
    needed. ``lcg`` defaults to LCB (the ship floats level); kzz to kyy.
    """
    for nm, v in (("lpp", lpp), ("beam", beam), ("draught", draught), ("cb", cb),
                  ("cm", cm), ("cwp", cwp), ("kg", kg), ("kxx", kxx), ("kyy", kyy)):
        _finite_positive(nm, v)
    for nm, v in (("cb", cb), ("cm", cm), ("cwp", cwp)):
        if v > 1:
            raise ValueError(f"{nm}: a hull coefficient must be <= 1, got {v!r}")
    if cb > cm:
        raise ValueError(f"cb: {cb} exceeds cm {cm} (prismatic coefficient above 1)")
    if not isinstance(n_stations, int) or n_stations < 5:
        raise ValueError("n_stations: need an integer >= 5")
    lcf = lcb if lcf is None else lcf
    lcg = lcb if lcg is None else lcg
    half = lpp / 2.0
    na, nf = _two_sided_exponents(cb / cm, lcb / half)
    ma, mf = _two_sided_exponents(cwp, lcf / half)
    xi = -1.0 + (np.arange(n_stations) + 0.5) * 2.0 / n_stations
    x = xi * half
    dx = np.full(n_stations, lpp / n_stations)
    area = cm * beam * draught * _shape(xi, na, nf)
    b = beam * _shape(xi, ma, mf)
    t = np.full(n_stations, float(draught))
    src = {"construction": "main dimensions -> Lewis sections (optiride.hydro.hull)"}
    src.update(sources or {})
    return Hull(name=name, x=x, dx=dx, beam=b, draught=t, area=area, lpp=float(lpp),
                kg=float(kg), lcg=float(lcg), kxx=float(kxx), kyy=float(kyy),
                kzz=float(kzz if kzz is not None else kyy), gm=gm, rho=float(rho),
                midship_coefficient=float(cm), sources=src,
                approximations=("hull form generated from main dimensions (parabolic-type "
                                "sectional area and waterline curves), not the real lines",))


def hull_from_offsets(name, stations, waterlines, half_breadths, draught, kg, kxx, kyy,
                      kzz=None, lcg=None, gm=None, lpp=None, rho=RHO_WATER, sources=None,
                      midship_coefficient=None, map_terms=conformal.DEFAULT_TERMS):
    """A hull from an offsets table: ``stations`` [m forward of midship, increasing],
    ``waterlines`` [m above the keel, increasing, from 0], ``half_breadths`` [m]
    [n_stations, n_waterlines], design ``draught`` [m]. Each station keeps its contour
    (the half-breadths up to the draught, :func:`optiride.hydro.conformal.section_contour`),
    to which an N-term conformal map (``map_terms`` terms at most) is fitted
    (:func:`optiride.hydro.conformal.fit_section_maps`; its Lewis form where no map fits
    better); strip theory uses those maps. Waterline beam, draught (design draught minus
    the height of the lowest wetted point), area (trapezoidal rule over the waterlines)
    and area centroid are kept for the hydrostatics. A station wholly below
    the waterline (a bulb ahead of the stem: beam 0) counts in the displacement and
    carries the forces of a small submerged body (:mod:`optiride.hydro.strip`).
    Stations are integrated by the trapezoidal rule; ``lcg`` defaults to the
    stations' LCB (level trim); ``midship_coefficient`` to the largest section's
    area / (beam x draught)."""
    st = np.asarray(stations, float)
    wl = np.asarray(waterlines, float)
    hb = np.asarray(half_breadths, float)
    if not (math.isfinite(draught) and draught > 0):
        raise ValueError(f"draught: must be > 0, got {draught!r}")
    if st.ndim != 1 or st.size < 3 or np.any(np.diff(st) <= 0):
        raise ValueError("stations: positions must be strictly increasing (3 or more)")
    if wl.ndim != 1 or wl.size < 2 or np.any(np.diff(wl) <= 0):
        raise ValueError("waterlines: heights must be strictly increasing (2 or more)")
    if hb.shape != (st.size, wl.size):
        raise ValueError(f"half_breadths: shape {hb.shape}, need "
                         f"[{st.size} stations, {wl.size} waterlines]")
    if not np.all(np.isfinite(hb)) or np.any(hb < 0):
        raise ValueError("half_breadths: must be finite and >= 0")
    if wl[0] > 1e-9 or wl[-1] < draught:
        raise ValueError(f"waterlines: must run from 0 (keel) to at least the draught {draught}")
    if not isinstance(map_terms, int) or isinstance(map_terms, bool) or map_terms < 1:
        raise ValueError(f"map_terms: need an integer >= 1, got {map_terms!r}")
    zq = np.linspace(0.0, draught, 201)
    hq = np.stack([np.interp(zq, wl, row) for row in hb])
    beam = 2.0 * hq[:, -1]
    area = 2.0 * np.trapezoid(hq, zq, axis=1) if hasattr(np, "trapezoid") \
        else 2.0 * np.trapz(hq, zq, axis=1)
    wet = hq > 1e-9
    lowest = np.where(wet.any(axis=1), zq[np.argmax(wet, axis=1)], draught)
    t = draught - lowest
    dx = np.concatenate([[st[1] - st[0]], st[2:] - st[:-2],
                                               [st[-1] - st[-2]]]) / 2.0
    if not np.sum(area * dx) > 0:
        raise ValueError("half_breadths: the stations displace no volume")
    if lcg is None:
        lcg = float(np.sum(area * st * dx) / np.sum(area * dx))
    maps = _fit_station_maps(wl, hb, draught, beam, map_terms)
    half_area = np.trapezoid(hq, zq, axis=1) if hasattr(np, "trapezoid") \
        else np.trapz(hq, zq, axis=1)
    moment = np.trapezoid(hq * zq, zq, axis=1) if hasattr(np, "trapezoid") \
        else np.trapz(hq * zq, zq, axis=1)
    safe = np.where(half_area > 0, half_area, 1.0)
    depth = np.where(half_area > 0, draught - moment / safe, 0.0)
    cm = (midship_coefficient if midship_coefficient is not None
          else float(area.max() / (beam.max() * draught)))
    src = {"construction": "offsets table -> N-term conformal-map sections "
                           "(optiride.hydro.hull, optiride.hydro.conformal)"}
    src.update(sources or {})
    return Hull(name=name, x=st, dx=dx, beam=beam, draught=t, area=area,
                lpp=float(lpp if lpp is not None else st[-1] - st[0]), kg=float(kg),
                lcg=float(lcg), kxx=float(kxx), kyy=float(kyy),
                kzz=float(kzz if kzz is not None else kyy), gm=gm, rho=float(rho),
                midship_coefficient=float(cm), sources=src, section_maps=maps,
                centroid_depth=depth,
                approximations=("sections are conformal maps fitted to the offsets "
                                f"(up to {map_terms} terms; the Lewis form where no map "
                                "fits better); a bulb ahead of the stem (no waterline) "
                                "as small submerged bodies: Froude-Krylov and long-wave "
                                "diffraction with a22 = a33 = rho A, no wave damping",))


def _fit_station_maps(waterlines, half_breadths, draught, beam, n_terms):
    """[n_stations, 1 + n_terms] maps (M [m], a_1..) of the stations with a waterline
    beam (zeros elsewhere), fitted to their contours scaled to unit half-beam (so a
    model-scale copy of a table reuses the full-scale fit, :func:`_fit_unit_contours`)."""
    maps = np.zeros((beam.size, 1 + n_terms))
    idx, unit, half = [], [], []
    for i in range(beam.size):
        if beam[i] <= 1e-9:
            continue
        c = conformal.section_contour(waterlines, half_breadths[i], draught)
        if c is None:
            continue
        b = c[0][0]
        idx.append(i)
        half.append(b)
        unit.append((tuple(np.round(c[0] / b, 10)), tuple(np.round(c[1] / b, 10))))
    if idx:
        scale, coeffs = _fit_unit_contours(tuple(unit), n_terms)
        maps[idx, 0] = np.asarray(scale) * np.asarray(half)
        maps[idx, 1:] = coeffs
    return maps


@functools.lru_cache(maxsize=16)
def _fit_unit_contours(unit_contours, n_terms):
    """Memoised :func:`optiride.hydro.conformal.fit_section_maps` of unit-half-beam
    contours (a pure function of its arguments: the fit of a built-in table is done once
    per process)."""
    scale, coeffs, _, _ = conformal.fit_section_maps(
        [(np.array(x), np.array(y)) for x, y in unit_contours], n_terms)
    return scale, coeffs


def hull_from_sections(name, stations, beam, draught, area, kg, kxx, kyy, kzz=None,
                       lcg=None, gm=None, lpp=None, rho=RHO_WATER, midship_coefficient=None,
                       sources=None):
    """A hull from a table of sections already reduced to Lewis parameters: ``stations``
    [m forward of midship, increasing], each section's waterline ``beam`` [m], ``draught``
    [m, from its lowest wetted point to the waterline] and submerged ``area`` [m^2] (the
    three numbers a Lewis form keeps of an offsets station). A station wholly below the
    waterline (a bulb forward of the stem: beam 0, area > 0) counts in the displacement
    and the centre of buoyancy but carries no strip hydrodynamics. Stations are integrated
    by the trapezoidal rule; ``lcg`` defaults to the stations' LCB (level trim)."""
    st = np.asarray(stations, float)
    arrs = {"beam": np.asarray(beam, float), "draught": np.asarray(draught, float),
            "area": np.asarray(area, float)}
    if st.ndim != 1 or st.size < 3 or np.any(np.diff(st) <= 0):
        raise ValueError("stations: positions must be strictly increasing (3 or more)")
    for key, arr in arrs.items():
        if arr.shape != st.shape:
            raise ValueError(f"{key}: {arr.size} values for {st.size} stations")
        if not np.all(np.isfinite(arr)) or np.any(arr < 0):
            raise ValueError(f"{key}: must be finite and >= 0")
    dx = np.concatenate([[st[1] - st[0]], st[2:] - st[:-2], [st[-1] - st[-2]]]) / 2.0
    a = arrs["area"]
    if not np.sum(a * dx) > 0:
        raise ValueError("area: the sections displace no volume")
    if lcg is None:
        lcg = float(np.sum(a * st * dx) / np.sum(a * dx))
    bm, tm = arrs["beam"].max(), arrs["draught"].max()
    cm = midship_coefficient if midship_coefficient is not None else float(a.max() / (bm * tm))
    src = {"construction": "section table (beam, draught, area) -> Lewis sections "
                           "(optiride.hydro.hull)"}
    src.update(sources or {})
    return Hull(name=name, x=st, dx=dx, beam=arrs["beam"], draught=arrs["draught"], area=a,
                lpp=float(lpp if lpp is not None else st[-1] - st[0]), kg=float(kg),
                lcg=float(lcg), kxx=float(kxx), kyy=float(kyy),
                kzz=float(kzz if kzz is not None else kyy), gm=gm, rho=float(rho),
                midship_coefficient=float(cm), sources=src,
                approximations=("sections reduced to Lewis forms (beam, draught, area of "
                                "each station; a bulb below the waterline and a skeg are "
                                "kept as displacement, not as their own 2-D shapes)",))


# ------------------------------------------------------------------------------------
# Files


def _num(table, key, where, required=True, default=None):
    if key not in table:
        if required:
            raise ValueError(f"{where}.{key}: missing")
        return default
    v = table[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError(f"{where}.{key}: must be a finite number, got {v!r}")
    return float(v)


def hull_from_dict(data, origin="<dict>"):
    """Build a hull from a parsed vessel file (see optiride/data/hulls/kcs.toml).
    ``[hull] kind`` is ``main_dimensions`` (the generator), ``offsets`` (stations x
    waterlines half-breadths, with the same optional ``midship`` and ``scale``, and
    ``map_terms`` the most conformal-map terms fitted) or ``sections`` (per station: beam, draught, area; optional
    ``midship`` [m] the stations' origin is moved to, and ``scale`` [-] that divides the
    table's lengths and, squared, its areas: a model from a full-scale table)."""
    if not isinstance(data, dict):
        raise ValueError(f"{origin}: not a table")
    name = str(data.get("name", origin))
    h = data.get("hull")
    m = data.get("mass")
    if not isinstance(h, dict):
        raise ValueError(f"{origin}: missing [hull] table")
    if not isinstance(m, dict):
        raise ValueError(f"{origin}: missing [mass] table")
    kind = h.get("kind", "main_dimensions")
    mass = dict(kg=_num(m, "kg", "mass"), kxx=_num(m, "kxx", "mass"),
                kyy=_num(m, "kyy", "mass"), kzz=_num(m, "kzz", "mass", False),
                gm=_num(m, "gm", "mass", False))
    sources = dict(data.get("sources", {}))
    rho = _num(h, "rho", "hull", False, RHO_WATER)
    if kind == "main_dimensions":
        draught = _num(h, "draught", "hull")
        if draught <= 0:
            raise ValueError(f"hull.draught: must be > 0, got {draught}")
        ns = h.get("n_stations", 21)
        if not isinstance(ns, int) or isinstance(ns, bool):
            raise ValueError("hull.n_stations: must be an integer")
        return hull_from_main_dimensions(
            name, _num(h, "lpp", "hull"), _num(h, "beam", "hull"), draught,
            _num(h, "cb", "hull"), _num(h, "cm", "hull"), _num(h, "cwp", "hull"),
            _num(h, "lcb", "hull"), lcf=_num(h, "lcf", "hull", False),
            lcg=_num(m, "lcg", "mass", False), n_stations=ns, rho=rho, sources=sources,
            **mass)
    if kind == "offsets":
        for key in ("stations", "waterlines", "half_breadths"):
            if key not in h:
                raise ValueError(f"hull.{key}: missing")
        scale = _num(h, "scale", "hull", False, 1.0)
        if scale <= 0:
            raise ValueError(f"hull.scale: must be > 0, got {scale}")
        draught = _num(h, "draught", "hull") / scale
        terms = h.get("map_terms", conformal.DEFAULT_TERMS)
        try:
            hb = np.asarray(h["half_breadths"], float) / scale
        except ValueError:
            raise ValueError("hull.half_breadths: must be a table of numbers "
                             "[stations][waterlines]") from None
        st = np.asarray(h["stations"], float) / scale
        return hull_from_offsets(name, st - _num(h, "midship", "hull", False, 0.0) / scale,
                                 np.asarray(h["waterlines"], float) / scale, hb,
                                 draught, lcg=_num(m, "lcg", "mass", False),
                                 lpp=_num(h, "lpp", "hull", False), rho=rho,
                                 midship_coefficient=_num(h, "cm", "hull", False),
                                 map_terms=terms, sources=sources, **mass)
    if kind == "sections":
        for key in ("stations", "beam", "draught", "area"):
            if key not in h:
                raise ValueError(f"hull.{key}: missing")
        scale = _num(h, "scale", "hull", False, 1.0)
        if scale <= 0:
            raise ValueError(f"hull.scale: must be > 0, got {scale}")
        lin = np.asarray(h["stations"], float) / scale
        return hull_from_sections(
            name, lin - _num(h, "midship", "hull", False, 0.0) / scale,
            np.asarray(h["beam"], float) / scale, np.asarray(h["draught"], float) / scale,
            np.asarray(h["area"], float) / scale**2,
            lcg=_num(m, "lcg", "mass", False), lpp=_num(h, "lpp", "hull", False),
            rho=rho, midship_coefficient=_num(h, "cm", "hull", False), sources=sources,
            **mass)
    raise ValueError(f"hull.kind: {kind!r}, use 'main_dimensions', 'offsets' or 'sections'")


def load_hull(name_or_path):
    """A built-in hull by name (``BUILTIN_HULLS``) or a TOML/JSON vessel file by path."""
    text = str(name_or_path)
    if text in BUILTIN_HULLS:
        path = HULL_DIR / f"{text}.toml"
    else:
        path = Path(text)
        if not path.is_file():
            raise ValueError(f"vessel {text!r}: not a built-in hull "
                             f"({', '.join(BUILTIN_HULLS)}) nor a file")
    try:
        if path.suffix == ".json":
            import json
            data = json.loads(path.read_text())
        else:
            data = tomllib.loads(path.read_text())
    except (OSError, ValueError) as exc:
        raise ValueError(f"vessel {text!r}: cannot read: {exc}") from None
    return hull_from_dict(data, origin=text)


def froude_number(speed, lpp):
    """Fn = U / sqrt(g L) for U [m/s], L [m]."""
    return speed / math.sqrt(G * lpp)
