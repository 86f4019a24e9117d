"""The ride-control search problem: design vector -> gains -> one batch simulation.

Design vector ``x``: one variable per free gain of the simulated closed loop's layout
(``BatchSimulator.gain_names``; the ferry's seven: ``GAIN_NAMES``), in that order; a
gain whose bounds collapse (lo = hi) is no variable of x but a constant of the gains
array (``GainSpace``):

* a PID gain (kp, ki, kd) is searched in **log10 with an off decade**: a gain with
  bounds [lo, hi] (lo > 0 the smallest non-zero gain, in its natural units) is searched
  as v in [log10(lo) - 1, log10(hi)]; v < log10(lo) maps to a gain of exactly 0 (the
  term switched off), otherwise gain = 10**v. hi = 0 fixes the gain at 0; lo = hi > 0
  fixes it at that value (neither is then a variable).
* an actuator's mean deflection (``<prefix>_mean_rad``, the flaps' ``fl_mean_rad``)
  [rad] is linear in [lo, hi], within the actuator's stroke.
* an actuator size made a design variable (``design``: ``<prefix>_area_m2`` [m^2],
  ``<prefix>_rate_max_rad_s`` [rad/s], ``optiride.layout.DesignVariable``) is linear
  in [lo, hi] (default: half to twice the vessel's value; lo = hi fixes it); these
  columns come after the controller gains.

Gains are non-negative: the simulator applies each foil's physics-fixed
``feedback_sign`` so that positive gains oppose the WVA. All gains 0 is the ship with
its actuators held at fl_mean (T-foil at 0); the fixed-actuator baseline
(``optiride.baseline``) also holds the flaps at mid-travel, fl_mean = 7.5 deg.

Every problem evaluates the whole population with ONE ``BatchSimulator.run`` call per
generation, on wave realisations fixed at construction (common random numbers).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from pathlib import Path

import numpy as np
from pymoo.core.problem import Problem

from optiride import objectives as obj
from optiride.constants import rad



def __getattr__(name):
    """``GAIN_NAMES`` (the built-in ferry's gain columns, derived once from its actuators:
    ``optiride.heave_pitch.ferry_gain_names``) and ``DEFAULT_BOUNDS`` (their default
    bounds, each mean deflection over its actuator's stroke), when first asked for."""
    if name == "GAIN_NAMES":
        from optiride.heave_pitch import ferry_gain_names

        return ferry_gain_names()
    if name == "DEFAULT_BOUNDS":
        return default_bounds(__getattr__("GAIN_NAMES"), ferry_strokes())
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def ferry_strokes():
    """{prefix: (angle_min, angle_max) [rad]} of the built-in ferry's actuators."""
    from optiride.vessel import default_vessel

    return {a.prefix: (a.angle_min, a.angle_max)
            for a in default_vessel(calibrated=False).actuators}

#: Default (smallest non-zero gain, largest gain) of a PID gain by its unit token
#: (``optiride.heave_pitch``). WVA feedback: a WVA of ~1.5 m/s^2 at ~1.5 rad/s and a
#: stroke of 0.26 rad (15 deg) give Kp ~ 0.1 rad/(m/s^2) at full stroke; the bounds span
#: two to three decades around that. Pitch-rate feedback: ~0.05 rad/s RMS at 40 kn in
#: SSN5 gives Kp ~ 5 s at full stroke; likewise two to three decades.
TERM_BOUNDS = {"rad_per_ms2": (1e-3, 1.0), "rad_per_ms": (1e-3, 1.0), "rad_per_ms3": (1e-4, 0.1),
               "s": (1e-2, 10.0), "rad_per_rad": (1e-2, 10.0), "s2": (1e-3, 1.0)}
MEAN_SUFFIX = "_mean_rad"
#: Gain-name suffixes of the actuator sizes (``optiride.layout.DESIGN_QUANTITIES``).
DESIGN_SUFFIXES = ("_area_m2", "_rate_max_rad_s")
#: Default bounds of a size, as factors of the vessel's value.
DESIGN_BOUND_FACTORS = (0.5, 2.0)


def is_design(name):
    """Whether a gain column is an actuator size (linear, positive)."""
    return name.endswith(DESIGN_SUFFIXES)


def default_bounds(gain_names, strokes, sizes=None):
    """Default bounds of every gain in natural units: PID gains by their unit token
    (``TERM_BOUNDS``), a mean deflection over its actuator's stroke ``strokes[prefix]``
    [rad], a size over ``DESIGN_BOUND_FACTORS`` times its vessel value ``sizes[name]``."""
    out = {}
    for name in gain_names:
        if is_design(name):
            v = float(sizes[name])
            out[name] = (DESIGN_BOUND_FACTORS[0] * v, DESIGN_BOUND_FACTORS[1] * v)
            continue
        if name.endswith(MEAN_SUFFIX):
            out[name] = tuple(strokes[name[:-len(MEAN_SUFFIX)]])
            continue
        token = max((t for t in TERM_BOUNDS if name.endswith("_" + t)), key=len, default=None)
        if token is None:
            raise ValueError(f"gain {name}: no default bound for its unit; give --bound {name}=LO,HI")
        out[name] = TERM_BOUNDS[token]
    return out



CONFIG_FORMAT = 1


def _finite(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def check_bounds(bounds, gain_names=None, strokes=None, sizes=None):
    """Merge user bounds into the defaults and validate; returns {name: (lo, hi)}.

    gain_names: the layout's gains (default: the built-in ferry's); strokes: {actuator
    prefix: (min, max) [rad]} for the mean deflections (default: the ferry's); sizes: {design column name:
    the vessel's value} (``problems.base.DESIGN_SUFFIXES``). Raises ``ValueError``
    naming the bound when it is unknown, non-finite, negative, inverted, or (a mean
    deflection) outside its actuator's stroke [rad].
    """
    if gain_names is None:
        gain_names = __getattr__("GAIN_NAMES")
    strokes = ferry_strokes() if strokes is None else dict(strokes)
    merged = default_bounds(gain_names, strokes, sizes)
    for name, pair in dict(bounds or {}).items():
        if name not in merged:
            raise ValueError(f"bound {name!r}: unknown; choose from {', '.join(gain_names)}")
        try:
            lo, hi = pair
        except (TypeError, ValueError):
            raise ValueError(f"bound {name}: give two numbers (lo, hi), got {pair!r}") from None
        if not (_finite(lo) and _finite(hi)):
            raise ValueError(f"bound {name}: ({lo!r}, {hi!r}) must be finite numbers")
        merged[name] = (float(lo), float(hi))
    for name, (lo, hi) in merged.items():
        mean = name.endswith(MEAN_SUFFIX)
        if lo > hi:
            raise ValueError(f"bound {name}: lower {lo:g} > upper {hi:g}")
        if is_design(name):
            if lo <= 0.0:
                raise ValueError(f"bound {name}: an actuator size must be > 0, got lower {lo:g}")
            continue
        if lo < 0.0 and not mean:   # a mean deflection: checked on its stroke
            raise ValueError(f"bound {name}: gains are non-negative (the feedback sign is "
                             f"fixed by the physics), got lower {lo:g}")
        if not mean and lo == 0.0 and hi > 0.0:
            raise ValueError(f"bound {name}: the lower bound is the smallest non-zero gain "
                             f"(searched in log10; the decade below it maps to 0), got 0")
        if mean:
            s_lo, s_hi = strokes[name[:-len(MEAN_SUFFIX)]]
            if lo < s_lo - 1e-12 or hi > s_hi + 1e-12:
                raise ValueError(f"bound {name}: [{lo:g}, {hi:g}] rad is outside its actuator's "
                                 f"stroke [{s_lo:g}, {s_hi:g}] rad")
    return merged


@dataclasses.dataclass(frozen=True)
class GainSpace:
    """The mapping design vector x <-> gains (see the module docstring). ``bounds``: one
    (lo, hi) per gain in natural units; ``linear``: per gain, True for a mean deflection
    or a size (searched linearly), False for a PID gain (log10 with an off decade).

    A gain whose bounds collapse (lo == hi: a size fixed at a value, a PID gain fixed
    at lo > 0 or switched off with hi = 0, a mean deflection fixed) is no design
    variable: it is not a column of x and ``to_gains`` fills it in as that constant.
    So x has ``n_var`` columns, the free gains in gain order (``free``), and the gains
    array ``n_gains``; a problem with some bounds collapsed searches exactly the
    space of the problem without those gains (the same pymoo stream for the same seed).
    """

    bounds: tuple
    linear: tuple = (False,) * 6 + (True,)

    @classmethod
    def from_dict(cls, bounds, names=None):
        names = tuple(__getattr__("GAIN_NAMES") if names is None else names)
        return cls(tuple(tuple(bounds[n]) for n in names),
                   tuple(n.endswith(MEAN_SUFFIX) or is_design(n) for n in names))

    @property
    def n_gains(self):
        """Columns of the gains array: every gain, free or fixed."""
        return len(self.bounds)

    @property
    def free(self):
        """Indices (into the gains) of the design variables: the gains with lo < hi."""
        return tuple(i for i, (lo, hi) in enumerate(self.bounds) if lo != hi)

    @property
    def n_var(self):
        """Columns of x: the free gains."""
        return len(self.free)

    def constants(self):
        """(n_gains,) float array: each fixed gain's value (lo = hi), NaN where free."""
        return np.array([float(lo) if lo == hi else np.nan for lo, hi in self.bounds])

    def limits(self):
        """(xl, xu): float arrays (n_var,) of the design-variable bounds."""
        free = self.free
        xl, xu = np.empty(len(free)), np.empty(len(free))
        for k, i in enumerate(free):
            lo, hi = self.bounds[i]
            if self.linear[i]:
                xl[k], xu[k] = lo, hi
            else:
                xl[k], xu[k] = math.log10(lo) - 1.0, math.log10(hi)
        return xl, xu

    def _check_width(self, X):
        if X.shape[1] != self.n_var:
            fixed = self.n_gains - self.n_var
            raise ValueError(f"design vectors have {X.shape[1]} columns; this gain space "
                             f"has {self.n_var} design variables ({self.n_gains} gains, "
                             f"{fixed} of them fixed by collapsed bounds)")

    def to_gains(self, X):
        """X (n, n_var) -> gains (n, n_gains) [natural units], the fixed gains filled in."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        self._check_width(X)
        gains = np.tile(self.constants(), (len(X), 1))
        for k, i in enumerate(self.free):
            lo, hi = self.bounds[i]
            if self.linear[i]:
                gains[:, i] = np.clip(X[:, k], lo, hi)
            else:
                v = X[:, k]
                gains[:, i] = np.where(v < math.log10(lo), 0.0, 10.0 ** np.minimum(v, math.log10(hi)))
        return gains

    def to_x(self, gains):
        """Inverse of ``to_gains``: gains (n, n_gains) -> X (n, n_var) (a zero gain maps
        to the bottom of its off decade; the fixed gains have no column)."""
        gains = np.atleast_2d(np.asarray(gains, dtype=float))
        if gains.shape[1] != self.n_gains:
            raise ValueError(f"gains have {gains.shape[1]} columns; this gain space has "
                             f"{self.n_gains} gains")
        xl, _ = self.limits()
        X = np.empty((len(gains), self.n_var))
        for k, i in enumerate(self.free):
            if self.linear[i]:
                X[:, k] = gains[:, i]
            else:
                with np.errstate(divide="ignore"):
                    X[:, k] = np.where(gains[:, i] > 0, np.log10(np.maximum(gains[:, i], 1e-300)), xl[k])
        return X


def vessel_fingerprint(vessel):
    """sha256 of the vessel's JSON description: a checkpoint must match the model."""
    text = json.dumps(vessel.describe(), sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()


def load_problem_vessel(vessel_file):
    """The default calibrated ferry, or the vessel in ``vessel_file`` (TOML/JSON)."""
    from optiride.vessel import default_vessel, load_vessel

    if vessel_file is None:
        return default_vessel()
    try:
        return load_vessel(Path(vessel_file))
    except ValueError as exc:   # say which file, whatever part of it was wrong
        text = str(exc)
        raise ValueError(text if str(vessel_file) in text
                         else f"vessel file {vessel_file}: {text}") from None


def _strip_hull_name(hull):
    """A built-in hull's name as given, a hull file's path resolved (``ValueError``
    naming the field if it is neither)."""
    from optiride.hydro.hull import BUILTIN_HULLS

    name = str(hull)
    if name in BUILTIN_HULLS:
        return name
    path = Path(name)
    if not path.is_file():
        raise ValueError(f"strip_hull: {name!r} is neither a built-in hull "
                         f"({', '.join(sorted(BUILTIN_HULLS))}) nor a hull file")
    return str(path.resolve())


def _strip_theory_vessel(vessel, hull, groups, heading_deg, spectrum):
    """The problem's vessel with its hull from strip theory on ``hull`` at the problem's
    one condition group (strip theory gives a hull per speed; the frozen frequency is
    the sea's peak encounter frequency, so one sea state too)."""
    from optiride.conditions import SeaCondition
    from optiride.hydro.ferry import strip_theory_ferry

    distinct = sorted({(float(s), n) for s, n in groups}, key=str)
    if len(distinct) != 1:
        raise ValueError(f"strip_hull: strip theory gives the hull at one speed and sea "
                         f"state; this problem has {len(distinct)} condition groups "
                         f"({', '.join(f'{s:g} kn SSN {n}' for s, n in distinct)})")
    speed, ssn = distinct[0]
    cond = SeaCondition(speed_kn=speed, ssn=ssn, heading_deg=float(heading_deg),
                        spectrum=spectrum)
    return strip_theory_ferry(vessel, cond, hull=hull)


#: The constraint a sensitivity-peak limit adds (``max_sensitivity_peak``).
MS_CONSTRAINT = "sensitivity_peak_excess"


def _check_ms(value):
    """``max_sensitivity_peak``: None, or a finite number > 1 (Ms >= 1 for any loop whose
    gain falls off at high frequency, so a limit at or below 1 admits no feedback)."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value) or value <= 1.0:
        raise ValueError(f"max_sensitivity_peak {value!r}: give a number > 1 (e.g. 2)")
    return float(value)


class RideControlProblem(Problem):
    """A vectorised pymoo problem over a list of condition groups.

    groups: sequence of (speed_kn, ssn) pairs; every group is simulated on ``n_seeds``
    wave realisations (seeds wave_seed, wave_seed + 1, ...), duration_s [s] with the
    first transient_s [s] discarded, heading_deg [deg] (180 = head seas), time step
    dt_s [s], sea_period as ``SeaCondition.period`` (each None: the value of
    ``optiride.sea_settings.SETTINGS["default"]``, the cheapest setting as accurate as the
    legacy one), spectrum and sea_method as ``optiride.conditions.SeaCondition``'s
    ``spectrum`` and ``method``. The PID structure (derivative filter Tf, anti-windup
    Tt) is the simulator's default ``optiride.controllers.PIDStructure()`` and is
    recorded in ``config["pid"]``. objectives: ``ObjectiveSettings`` or its dict; bounds: {name: (lo, hi)}
    overriding ``DEFAULT_BOUNDS``; hv_reference: reference point of the hypervolume in
    objective units (default: 100 % MSI or 2 x the fixed-actuator MSDV, cavitation 1,
    effort 1); vessel_file: None for the default ferry; strip_hull: None, or a hull (a
    built-in name such as ``ferry110``, or a hull file) whose strip theory replaces the
    vessel's hull coefficients and wave forces at the problem's one speed, sea state and
    heading (``optiride.hydro.ferry.strip_theory_ferry``, radiation frozen at the peak
    encounter frequency; recorded in ``config``); precision: the arithmetic of the
    generations' kernel, "f64" (default) or "f32" (recorded in ``config`` when not f64:
    it steers the search; the front is always re-scored in f64, ``f64_objectives``). n_jobs (threads of the batch
    simulator) and ``backend`` (an ``optiride.parallel`` back-end, set as an attribute)
    are run-time settings, not part of ``config``: results do not depend on them.
    """

    problem_name = "base"

    def __init__(self, groups, *, n_seeds=1, wave_seed=0, duration_s=None,
                 transient_s=None, heading_deg=180.0, dt_s=None, spectrum="bretschneider",
                 sea_method="spectrum", objectives=None, bounds=None, hv_reference=None,
                 vessel_file=None, n_jobs=1, controllers="wva-pid", precision="f64",
                 design=(), strip_hull=None, max_sensitivity_peak=None, sea_period=None):
        from optiride.conditions import SEA_PERIODS
        from optiride.kernel import PRECISIONS
        from optiride.sea_settings import SETTINGS

        chosen = SETTINGS["default"]
        duration_s = chosen.duration_s if duration_s is None else duration_s
        transient_s = chosen.transient_s if transient_s is None else transient_s
        sea_period = chosen.sea_period if sea_period is None else sea_period
        if precision not in PRECISIONS:
            raise ValueError(f"precision {precision!r}: choose one of {', '.join(PRECISIONS)}")
        self.precision = precision
        if sea_period not in SEA_PERIODS:
            raise ValueError(f"sea_period {sea_period!r}: choose one of {', '.join(SEA_PERIODS)}")
        self.sea_period = sea_period
        settings = objectives if isinstance(objectives, obj.ObjectiveSettings) \
            else obj.ObjectiveSettings(**dict(objectives or {}))
        dt_s = chosen.dt_s if dt_s is None else dt_s
        for name, v, low in (("n_seeds", n_seeds, 1), ("wave_seed", wave_seed, 0)):
            if isinstance(v, bool) or not isinstance(v, int) or v < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {v!r}")
        for name, v in (("duration_s", duration_s), ("dt_s", dt_s)):
            if not _finite(v) or v <= 0:
                raise ValueError(f"{name} must be a positive number of seconds, got {v!r}")
        if not _finite(transient_s) or transient_s < 0:
            raise ValueError(f"transient_s must be a number of seconds >= 0, got {transient_s!r}")
        if dt_s * 10 > duration_s:   # duration_s is the scored record, after the transient
            raise ValueError(f"dt_s={dt_s} is too coarse for {duration_s} s of record")
        self.vessel = load_problem_vessel(vessel_file)
        if strip_hull is not None:
            strip_hull = _strip_hull_name(strip_hull)
            self.vessel = _strip_theory_vessel(self.vessel, strip_hull, groups, heading_deg,
                                               spectrum)
        from optiride.heave_pitch import vessel_layout

        self.controllers = controllers
        if callable(design):               # the sizes of this vessel's actuators
            design = design(self.vessel)
        self.design = tuple((str(a), str(q)) for a, q in design)
        layout = vessel_layout(self.vessel, controllers, design=self.design)
        self.gain_names = layout.gain_names
        strokes = {a.prefix: (a.angle_min, a.angle_max) if a.active else (0.0, rad(15.0))
                   for a in layout.actuators}
        n_ctrl = len(layout.gain_slots())
        sizes = dict(zip(self.gain_names[n_ctrl:], layout.design_defaults()))
        merged = check_bounds(bounds, gain_names=self.gain_names, strokes=strokes, sizes=sizes)
        self.space = GainSpace.from_dict(merged, self.gain_names)
        self.settings = settings
        if isinstance(n_jobs, bool) or not isinstance(n_jobs, int) or n_jobs == 0:
            raise ValueError(f"n_jobs must be a non-zero integer (-1 for all cores), got {n_jobs!r}")
        self.n_jobs = int(n_jobs)
        self.backend = None  # an optiride.parallel back-end (run-time, not in config)
        #: generations simulate only the objectives' metrics (run-time, not in config:
        #: F and G are the same bits either way; ``complete_diagnostics``)
        self.search_mode = True
        self.groups = [(float(s), None if n is None else int(n)) for s, n in groups]
        self.conditions, self.group_index = self._conditions(
            n_seeds, wave_seed, duration_s, transient_s, heading_deg, spectrum, sea_method)
        self.dt_s = float(dt_s)
        from optiride.controllers import PIDStructure

        self.pid = PIDStructure()
        self.simulator = self._build_simulator()
        if hv_reference is None:
            hv_reference = self._default_hv_reference()
        hv_reference = [float(v) for v in hv_reference]
        n_obj = settings.n_obj
        if len(hv_reference) != n_obj or not all(math.isfinite(v) and v > 0 for v in hv_reference):
            raise ValueError(f"hv_reference must be {n_obj} positive numbers (one per "
                             f"objective), got {hv_reference!r}")
        self.config = {
            "format": CONFIG_FORMAT, "problem": self.problem_name,
            "groups": [{"speed_kn": s, "ssn": n} for s, n in self.groups],
            "n_seeds": n_seeds, "wave_seed": wave_seed, "duration_s": float(duration_s),
            "transient_s": float(transient_s), "heading_deg": float(heading_deg),
            "dt_s": self.dt_s, "spectrum": spectrum, "sea_method": sea_method,
            "pid": dataclasses.asdict(self.pid), "objectives": settings.to_dict(),
            "bounds": {k: list(v) for k, v in merged.items()},
            "hv_reference": hv_reference,
            "vessel_file": None if vessel_file is None else str(Path(vessel_file).resolve()),
            "vessel_sha256": vessel_fingerprint(self.vessel),
        }
        if controllers != "wva-pid":       # recorded only when not the seed's structure
            self.config["controllers"] = controllers
        if self.design:                    # recorded only when sizes are searched
            self.config["design"] = [list(d) for d in self.design]
        if precision != "f64":             # the generations' arithmetic: it steers the search
            self.config["precision"] = precision
        if strip_hull is not None:         # recorded only when strip theory gives the hull
            self.config["strip_hull"] = strip_hull
        if sea_period != "simulation":     # absent in runs made before it could be chosen
            self.config["sea_period"] = sea_period
        self.max_sensitivity_peak = _check_ms(max_sensitivity_peak)
        if self.max_sensitivity_peak is not None and self.design:
            raise ValueError("max_sensitivity_peak: the sensitivity peak is computed on the "
                             "vessel's own actuator sizes, so it does not go with searched "
                             "sizes (design)")
        if self.max_sensitivity_peak is not None:   # recorded only when constrained
            self.config["max_sensitivity_peak"] = self.max_sensitivity_peak
            self.constraint_names = obj.CONSTRAINT_NAMES + (MS_CONSTRAINT,)
        xl, xu = self.space.limits()
        super().__init__(n_var=self.space.n_var, n_obj=n_obj,
                         n_ieq_constr=3 + (self.max_sensitivity_peak is not None), xl=xl, xu=xu,
                         elementwise=False)

    # -- construction helpers ------------------------------------------------------
    def _conditions(self, n_seeds, wave_seed, duration_s, transient_s, heading_deg,
                    spectrum, sea_method):
        from optiride.conditions import SeaCondition

        conds, index = [], []
        for g, (speed, ssn) in enumerate(self.groups):
            for k in range(n_seeds):
                conds.append(SeaCondition(speed_kn=speed, ssn=ssn, seed=wave_seed + k,
                                          duration_s=float(duration_s),
                                          transient_s=float(transient_s),
                                          heading_deg=float(heading_deg),
                                          spectrum=spectrum, method=sea_method,
                                          period=self.sea_period))
                index.append(g)
        return tuple(conds), np.array(index)

    def _build_simulator(self, vessel=None):
        from optiride.heave_pitch import vessel_layout
        from optiride.simulate import BatchSimulator

        controllers = getattr(self, "controllers", "wva-pid")
        # a baseline vessel (the bare hull) reports the problem's metrics, so that its
        # scores line up with the front's (an absent actuator's metrics are 0)
        metrics = None if vessel is None else vessel_layout(self.vessel, controllers).metrics
        # sizes are design variables of the problem's own vessel only
        design = getattr(self, "design", ()) if vessel is None else ()
        return BatchSimulator(self.vessel if vessel is None else vessel,
                              list(self.conditions), dt=self.dt_s, pid=self.pid,
                              controllers=controllers, metrics=metrics, design=design)

    def _default_hv_reference(self):
        ref = {"cavitation": 1.0, "effort": 1.0}
        if "cost" in self.settings.objectives:
            # ten times the fixed-actuator ship's cost at the vessel's sizes
            from optiride.baseline import problem_fixed_gains

            F, _, _ = self.score(self.simulate(problem_fixed_gains(self)[None, :]))
            ref["cost"] = 10.0 * float(F[0, self.settings.objectives.index("cost")]) or 1.0
        if self.settings.sickness == "msi":
            ref["sickness"] = 100.0
        else:
            from optiride.baseline import problem_fixed_gains

            fixed = self.simulate(problem_fixed_gains(self)[None, :])
            ref["sickness"] = 2.0 * float(np.max(fixed.metrics["msdv_ms15"]))
        return [ref[o] for o in self.settings.objectives]

    @classmethod
    def from_config(cls, config, n_jobs=1):
        """Rebuild a problem from its ``config``; raises ``ValueError`` if it differs."""
        kwargs = {k: config[k] for k in ("n_seeds", "wave_seed", "duration_s", "transient_s",
                                         "heading_deg", "dt_s", "spectrum", "sea_method",
                                         "objectives", "hv_reference",
                                         "vessel_file")}
        for key in ("controllers", "precision", "strip_hull", "max_sensitivity_peak"):
            if key in config:
                kwargs[key] = config[key]
        # a run made before the sea's period could be chosen synthesised it on the whole
        # simulated time
        kwargs["sea_period"] = config.get("sea_period", "simulation")
        if "design" in config:
            kwargs["design"] = [tuple(d) for d in config["design"]]
        kwargs["bounds"] = {k: tuple(v) for k, v in config["bounds"].items()}
        problem = cls._from_kwargs(config, kwargs, n_jobs)
        if problem.config != config:
            diff = sorted(k for k in set(config) | set(problem.config)
                          if config.get(k) != problem.config.get(k))
            raise ValueError(f"the problem rebuilt from its configuration differs in {diff} "
                             f"(was the vessel model or the code changed?)")
        return problem

    @classmethod
    def _from_kwargs(cls, config, kwargs, n_jobs):
        return cls(**kwargs, n_jobs=n_jobs)

    # -- pickling: the simulator is rebuilt, not stored -----------------------------
    def __getstate__(self):
        state = self.__dict__.copy()
        state["simulator"] = None
        state.pop("_f64_scores", None)
        state.pop("_layouts", None)
        state["backend"] = None
        state.pop("last_approximations", None)
        return state

    def __setstate__(self, state):
        self.__dict__.update(state)  # the simulator is rebuilt on first use
        self.__setstate_defaults__()   # pickles of problems made before these existed


    # -- evaluation ----------------------------------------------------------------
    def simulate(self, gains, histories=None, vessel=None, search=False, precision=None):
        """Run the batch simulator on gains (n, n_gains) [natural units]; returns its result.
        ``vessel`` other than the problem's builds a one-off simulator (baselines);
        ``search``: only the metrics the objectives and constraints read
        (``search_metric_names``), by the faster kernel that accumulates only those, in
        ``precision`` ("f64" or "f32"; None: the problem's setting)."""
        if vessel is None and self.simulator is None:
            self.simulator = self._build_simulator()
        sim = self.simulator if vessel is None else self._build_simulator(vessel)
        if vessel is not None and getattr(self, "design", ()):
            gains = np.asarray(gains, dtype=float)[:, :len(sim.gain_names)]   # no sizes
        extra = {} if getattr(self, "backend", None) is None else {"backend": self.backend}
        if search and vessel is None:
            extra["metrics"] = self.search_metric_names()
            precision = precision or self.__dict__.get("precision", "f64")
            if precision != "f64":
                extra["precision"] = precision
        res = sim.run(np.asarray(gains, dtype=float), histories=histories, n_jobs=self.n_jobs,
                      **extra)
        return dataclasses.replace(res, gains=np.asarray(gains, dtype=float))

    @property
    def metric_names(self):
        """Names of the simulator's per-condition metrics (units in the names), sorted."""
        return tuple(sorted(self._cached_layout(with_design=False).metric_names))

    def _cached_layout(self, with_design=True):
        """The layout of the problem's vessel and controllers (with its design variables
        or not), built once per vessel object: ``score`` runs every generation, and the
        layout took a third of its time. Not pickled (``__getstate__``)."""
        from optiride.heave_pitch import vessel_layout

        design = tuple(getattr(self, "design", ())) if with_design else ()
        key = (id(self.vessel), self.controllers, design)
        cache = self.__dict__.setdefault("_layouts", {})
        if key not in cache:
            cache[key] = (self.vessel, vessel_layout(self.vessel, self.controllers,
                                                     design=design))
        return cache[key][1]

    def __setstate_defaults__(self):
        self.__dict__.setdefault("controllers", "wva-pid")
        self.__dict__.setdefault("precision", "f64")
        self.__dict__.setdefault("gain_names", __getattr__("GAIN_NAMES"))
        self.__dict__.setdefault("design", ())
        self.__dict__.setdefault("sea_period", "simulation")

    def score(self, result, vessel=None):
        """(F, G, M): objectives (n, n_obj), constraints (n, 3), aggregated metrics
        (n, m, columns ``metric_names``; NaN for a metric the result does not hold, as
        in search mode); ``vessel``: the one simulated, if not the problem's
        (baselines)."""
        from optiride.heave_pitch import vessel_layout

        layout = (self._cached_layout() if vessel is None
                  else vessel_layout(vessel, self.controllers))
        weights = getattr(self, "group_weights", None)   # an operating profile's shares
        F, G = obj.evaluate(result.metrics, result.diverged, layout, self.settings,
                            self.group_index, weights)
        if self.__dict__.get("max_sensitivity_peak") is not None:
            G = np.column_stack([G, self._sensitivity_excess(result, layout)])
        names = self.metric_names
        M = np.full((len(F), len(names)), np.nan)
        held = [i for i, n in enumerate(names) if n in result.metrics]
        if held:
            M[:, held] = obj.aggregate_metrics(result.metrics, [names[i] for i in held],
                                               self.group_index, self.settings.aggregation,
                                               weights)
        return F, G, M

    def _sensitivity_excess(self, result, layout):
        """The constraint ``sensitivity_peak_excess`` [-]: the largest sensitivity peak
        Ms over the fitted actuators' loops (``optiride.study.margins.sensitivity_peaks``:
        each loop broken at its command, the others closed, linear at the first
        group's speed) less ``max_sensitivity_peak``; met when <= 0."""
        from optiride.constants import knots_to_ms
        from optiride.study.margins import sensitivity_peaks

        if result.gains is None:
            raise ValueError("the sensitivity-peak constraint needs the gains simulated "
                             "(RideControlProblem.simulate records them)")
        ms = sensitivity_peaks(layout, knots_to_ms(self.groups[0][0]), result.gains)
        return (ms.max(axis=1) if ms.shape[1] else np.ones(len(ms))) - self.max_sensitivity_peak

    # -- search mode: the generations compute only what the objectives read --------
    def search_metric_names(self):
        """The metrics ``score`` needs for F and G (``objectives.metrics_needed``); the
        generations simulate only these (``_evaluate``), and the diagnostics (M) of the
        solutions that reach the front are computed by ``complete_diagnostics``. A
        subclass that scores other metrics names them here."""
        return obj.metrics_needed(self.simulator.layout if self.simulator is not None
                                  else self._layout(), self.settings)

    def _layout(self):
        from optiride.heave_pitch import vessel_layout

        return vessel_layout(self.vessel, self.controllers, design=getattr(self, "design", ()))

    def complete_diagnostics(self, pop):
        """Fill in, by the full-metric simulator, the diagnostics M of the members of the
        pymoo Population ``pop`` evaluated in search mode (their M is NaN); F and G are
        kept (the search kernel's, the same bits). Deterministic: a member's M depends
        on its gains alone. Returns the number of members completed."""
        if pop is None or len(pop) == 0:
            return 0
        # a member whose M has another length (a checkpoint made when the layout had
        # other metrics) is completed like one evaluated in search mode
        n = len(self.metric_names)
        rows = [np.atleast_1d(np.asarray(ind.get("M"), dtype=float)) for ind in pop]
        todo = np.array([i for i, m in enumerate(rows) if m.size != n or np.isnan(m).any()],
                        dtype=int)
        if len(todo) == 0:
            return 0
        X = np.atleast_2d(pop.get("X"))[todo]
        F, G, full = self.score(self.simulate(self.space.to_gains(X)))
        for k, i in enumerate(todo):
            pop[int(i)].set("M", full[k])
        if self.__dict__.get("precision", "f64") != "f64":
            cache = self.__dict__.setdefault("_f64_scores", {})
            for k in range(len(X)):
                cache[X[k].tobytes()] = (F[k], G[k])
        return len(todo)

    def f64_objectives(self, X, F, G):
        """(F, G) of the design vectors X (n, n_var) in double precision: those given
        when the generations ran in f64, else re-scored by the f64 kernel (the front of
        an f32 search is always reported in f64)."""
        if self.__dict__.get("precision", "f64") == "f64" or len(X) == 0:
            return F, G
        cache = self.__dict__.setdefault("_f64_scores", {})
        todo = [k for k in range(len(X)) if X[k].tobytes() not in cache]
        if todo:
            Fn, Gn, _ = self.score(self.simulate(self.space.to_gains(X[todo])))
            for j, k in enumerate(todo):
                cache[X[k].tobytes()] = (Fn[j], Gn[j])
        F = np.array([cache[X[k].tobytes()][0] for k in range(len(X))])
        G = np.array([cache[X[k].tobytes()][1] for k in range(len(X))])
        return F, G

    # -- the study's interface (optiride.study.interface.StudyProblem) --------------
    #: The loop is a layout (``optiride.layout``) that the study rebuilds from run.json.
    loop_is_layout = True
    #: The report's own history panels and the WVA's spectrum.
    report_signals = None
    spectrum_signal = None

    def fixed_gains(self):
        """The layout's fixed-actuator gains (``optiride.baseline.fixed_gains``)."""
        from optiride.baseline import layout_fixed_gains

        return layout_fixed_gains(self)

    def fixed_description(self):
        """What the fixed-actuator ship is (``optiride.baseline.description``)."""
        from optiride.baseline import description, problem_layout

        return description(problem_layout(self))

    def condition_rows(self, metrics, diverged=None):
        """Rows per condition group (``optiride.study.condition_table.condition_rows``)."""
        from optiride.study.condition_table import condition_rows

        return condition_rows(self, metrics, diverged)

    def settings_warnings(self):
        """The time step and the records' MSI criteria (``optiride.study.advice``)."""
        from optiride.study.advice import layout_warnings

        return layout_warnings(self)

    def inspect_run(self, folder, solution="knee", stream=None, condition=0):
        """The study's inspect of a layout's run (``optiride.study.inspect.inspect``)."""
        from optiride.study.inspect import inspect

        return inspect(folder, solution, stream, condition)

    @classmethod
    def controller_export(cls, folder, gains, record, sample_rate_hz, method=None,
                          layout=None):
        """The controller read from the run's layout (``optiride.study.export``); its
        discrete form is the simulator's own (``method`` is only named there)."""
        from optiride.study.export import controller_record
        from optiride.study.plc import run_layout

        return controller_record(layout or run_layout(folder), gains, sample_rate_hz)

    @classmethod
    def fixed_filter_column(cls, config):
        """The sickness score (``optiride.study.export.sickness_column``)."""
        from optiride.study.export import sickness_column

        return sickness_column(config)

    @classmethod
    def write_plc(cls, run_dir, export_record, folder):
        """The layout's PLC files (``optiride.study.plc.export_plc``)."""
        from optiride.study.plc import export_plc

        return export_plc(run_dir, export_record, folder)

    def _evaluate(self, X, out, *args, **kwargs):
        search = self.__dict__.get("search_mode", True)
        result = self.simulate(self.space.to_gains(X), search=search)
        self.last_approximations = tuple(result.approximations)
        F, G, M = self.score(result)
        out["F"], out["G"], out["M"] = F, G, M
