"""Calibration of the uncertain hull damping and T-foil lift to the paper's Fig. 22.

Run ``python -m optiride.calibrate [--vessel FILE] [--seeds N] [--duration S] [--dt DT]
-o PATH``: it calibrates the ferry or the vessel in FILE and writes the record to PATH
(never into the installed package); a vessel file uses it by naming it
(``calibration = "PATH"``) or by carrying its two scales in a ``[calibration]`` table.

Two published operating points (seed 000, Fig. 22: 40 kn, SSN5, towing tank) fix the
two least certain model parameters (MODEL_REFERENCE s3, s7), one after the other:

1. ``hull.damping_scale`` (multiplies every b_ij) so that the simulated mean |WVA| of
   the ship alone (``vessel.without_actuators()``) is 1.62 m/s^2;
2. with that damping, the T-foil's effective area, ``area_scale`` times the area its
   vessel file states, chord and span x sqrt(area_scale) (``optiride.vessel.
   calibrated_foil``: the area the tool reports is the area that produces the lift, and
   stall, cavitation, drag, cost and sizing read it), so that with
   the actuators held fixed (all PID gains zero: T-foil at 0 deg, flaps at a fixed
   mean deflection of ``FLAPS_FIXED_DEG`` = 7.5 deg, mid-travel of eq. 16's 0-15 deg)
   the mean |WVA| is 1.37 m/s^2. A fixed T-foil acts through eq. 17's flow terms (and
   loses lift when it emerges); fixed flaps add only a constant force (eq. 16 has no
   flow terms) apart from the rare moments when they emerge.

Each target is met by ``scipy.optimize.brentq`` on the mean over ``n_seeds`` wave
realisations (seeds 0..n-1) of the time-domain batch simulator, saturations and all.
The same realisations are used at every trial value (common random numbers), so the
objective is a smooth function of the parameter and brentq converges to it. The
seed-to-seed standard error of each achieved mean, and the parameter uncertainty it
implies (SE / |slope|), are stored with the result in ``data/calibration.json``, which
``vessel.default_vessel()`` applies.
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from . import __version__
from .provenance import git_revision
from .conditions import SeaCondition
from .simulate import DEFAULT_DT, BatchSimulator
from .hull_speed import calibrated_foils, with_area_scale
from .vessel import default_vessel, load_vessel

#: Targets: mean |WVA| [m/s^2], seed 000 Fig. 22 (40 kn, SSN5).
TARGET_NO_ACTUATORS = 1.62
TARGET_FIXED_ACTUATORS = 1.37
#: The flaps' fixed deflection for the fixed-actuator point [deg].
FLAPS_FIXED_DEG = 7.5
SPEED_KN = 40.0
SSN = 5
DAMPING_BRACKET = (0.3, 2.5)
LIFT_BRACKET = (0.05, 6.0)
XTOL = 1e-6

METHOD = (
    "Sequential root finding (scipy.optimize.brentq, xtol 1e-6) on the time-domain batch "
    "simulator (optiride.simulate, saturations, emergence and all) at 40 kn, SSN5 "
    "(Bretschneider Hs 3.25 m, Tp 10.0 s, head seas, random-phase synthesis periodic on "
    "the whole simulated time), mean over "
    "seeds 0..n-1 with common random numbers. Step 1: hull.damping_scale (all b_ij) so "
    "that the ship alone (no actuators) has mean |WVA| = 1.62 m/s^2. Step 2: with that "
    "damping, the T-foil's effective area (area_scale x its stated area, chord and span x "
    "sqrt(area_scale)) so that with zero PID gains (T-foil at 0 deg, flaps "
    "fixed at 7.5 deg) mean |WVA| = 1.37 m/s^2. Standard errors: seed-to-seed standard "
    "deviation / sqrt(n); parameter SE = metric SE / |d metric / d parameter|.")


def conditions(n_seeds, duration_s, first_seed=0):
    """The calibration seas: 40 kn, SSN5, seeds first_seed .. first_seed + n - 1, the
    sea periodic on the whole simulated time (``SeaCondition.period`` "simulation"), as
    the stored calibrations were made: a rerun reproduces them, and an expectation over
    seeds does not depend on the period but for the frequency grid's spacing."""
    return [SeaCondition(SPEED_KN, SSN, seed=s, duration_s=float(duration_s),
                         period="simulation")
            for s in range(first_seed, first_seed + int(n_seeds))]


def fixed_gains(vessel=None):
    """Gains [1, n_gains] of the fixed-actuator point of ``vessel`` (default: the
    ferry): ``optiride.baseline.fixed_gains`` (zero PID, each actuator at mid-travel;
    the ferry's flaps at FLAPS_FIXED_DEG)."""
    from .baseline import fixed_gains as baseline_gains
    from .heave_pitch import vessel_layout

    return baseline_gains(vessel_layout(default_vessel() if vessel is None else vessel))[None, :]


def _held_degrees(vessel):
    """{"<actuator>_deg": angle [deg]} of the fixed-actuator point (optiride.baseline)."""
    from .baseline import held_angles
    from .heave_pitch import vessel_layout

    return {f"{name}_deg": math.degrees(angle)
            for name, (angle, _) in held_angles(vessel_layout(vessel)).items()}


def mean_abs_wva(vessel, conds, dt=DEFAULT_DT, gains=None):
    """(mean over conditions, its standard error, per-condition values) of the
    simulated mean |WVA| [m/s^2] with ``gains`` (zero gains if None)."""
    sim = BatchSimulator(vessel, conds, dt)
    g = np.zeros((1, len(sim.gain_names))) if gains is None else gains
    res = sim.run(g)
    if res.diverged.any():
        raise RuntimeError("calibration: a simulation diverged")
    v = res.metrics["wva_mean_abs_ms2"][0]
    se = float(np.std(v, ddof=1) / math.sqrt(len(v))) if len(v) > 1 else float("nan")
    return float(np.mean(v)), se, v


def _solve(fun, bracket, target, name):
    lo, hi = bracket
    f_lo, f_hi = fun(lo) - target, fun(hi) - target
    if f_lo * f_hi > 0:
        raise RuntimeError(f"calibration of {name}: target {target} not bracketed by "
                           f"{bracket} (values {f_lo + target:.4f}, {f_hi + target:.4f})")
    return brentq(lambda p: fun(p) - target, lo, hi, xtol=XTOL)


def _slope(fun, p, rel=0.01):
    h = p * rel
    return (fun(p + h) - fun(p - h)) / (2 * h)


def stable_damping_bracket(vessel, bracket=DAMPING_BRACKET, margin=1.2):
    """The damping-scale bracket [-] with its lower end raised, where needed, to
    ``margin`` times the smallest scale at which the bare hull is stable (every pole of
    eqs 1-2 in the left half-plane): forward-speed cross terms (a negative b53) make a
    lightly damped hull unstable, and a simulation there diverges."""
    from .heave_pitch import hull_plant

    def growth(scale):
        a, _ = hull_plant(vessel.with_hull(damping_scale=scale).hull).state_space()
        return float(np.linalg.eigvals(a).real.max())

    lo, hi = bracket
    if growth(lo) < 0.0:
        return bracket
    if growth(hi) >= 0.0:
        raise RuntimeError(f"calibration: the bare hull is unstable at every damping scale "
                           f"of {bracket}")
    limit = brentq(growth, lo, hi, xtol=1e-9)
    return (min(margin * limit, 0.5 * (limit + hi)), hi)


def calibrate(n_seeds=64, duration_s=600.0, dt=DEFAULT_DT, vessel=None):
    """Run the calibration; returns the record written to ``calibration.json``.

    vessel: the uncalibrated starting point (``default_vessel(calibrated=False)``)."""
    v0 = default_vessel(calibrated=False) if vessel is None else vessel
    conds = conditions(n_seeds, duration_s)

    def bare(scale):
        return mean_abs_wva(v0.with_hull(damping_scale=scale).without_actuators(), conds, dt)[0]

    damping = _solve(bare, stable_damping_bracket(v0), TARGET_NO_ACTUATORS, "hull.damping_scale")
    v1 = v0.with_hull(damping_scale=damping)

    foils = calibrated_foils(v1)
    if not foils:
        raise ValueError("calibration: the vessel has no foil in the free stream (an actuator "
                         "with flow_terms) whose lift the fixed-actuator point measures")

    def fixed(scale):
        return mean_abs_wva(with_area_scale(v1, scale), conds, dt, fixed_gains(v1))[0]

    lift = _solve(fixed, LIFT_BRACKET, TARGET_FIXED_ACTUATORS, f"{foils[0]}.area_scale")
    v2 = with_area_scale(v1, lift)
    m1, se1, _ = mean_abs_wva(v2.without_actuators(), conds, dt)
    m2, se2, _ = mean_abs_wva(v2, conds, dt, fixed_gains(v2))
    s1, s2 = _slope(bare, damping), _slope(fixed, lift)
    return {
        "damping_scale": damping,
        **{f"{n}_area_scale": lift for n in foils},
        **{f"{n}_area_m2": v2.actuator(n).area for n in foils},
        **{f"{n}_chord_m": v2.actuator(n).chord for n in foils if v2.actuator(n).chord},
        **{f"{n}_lift_effectiveness_m2_per_rad": v2.actuator(n).lift_effectiveness
           for n in foils},
        "damping_scale_se": se1 / abs(s1),
        **{f"{n}_area_scale_se": se2 / abs(s2) for n in foils},
        "achieved": {
            "wva_mean_abs_no_actuators_ms2": m1, "wva_mean_abs_no_actuators_se_ms2": se1,
            "wva_mean_abs_fixed_actuators_ms2": m2, "wva_mean_abs_fixed_actuators_se_ms2": se2,
        },
        "targets": {"wva_mean_abs_no_actuators_ms2": TARGET_NO_ACTUATORS,
                    "wva_mean_abs_fixed_actuators_ms2": TARGET_FIXED_ACTUATORS},
        "fixed_actuators": _held_degrees(v2),
        "condition": {"speed_kn": SPEED_KN, "ssn": SSN, "spectrum": conds[0].spectrum,
                      "method": conds[0].method, "heading_deg": conds[0].heading_deg,
                      "transient_s": conds[0].transient_s},
        "seeds": [c.seed for c in conds],
        "duration_s": float(duration_s),
        "dt_s": float(dt),
        "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "optiride_version": __version__,
        "git_revision": git_revision(),
        "method": METHOD,
        "source": "seed 000 Fig. 22 (40 kn, SSN5, towing tank): 1.62 m/s^2 ship alone, "
                  "1.37 m/s^2 with actuators fixed",
    }


def dumps(record):
    """The record as indented JSON, the seed list on one line."""
    seeds = record["seeds"]
    text = json.dumps(dict(record, seeds="@SEEDS@"), indent=2)
    return text.replace('"@SEEDS@"', json.dumps(seeds)) + "\n"


def check_output(path):
    """``path`` as a Path, refused (``ValueError``) inside the installed optiride package
    (its data are read-only to the user: to refresh the packaged calibration, write
    elsewhere and copy the file into a checkout) or in a missing folder."""
    path = Path(path).resolve()
    package = Path(__file__).resolve().parent
    if path == package or package in path.parents:
        raise ValueError(f"-o {path}: refusing to write into the optiride package "
                         f"({package}); give a file of your own")
    if not path.parent.is_dir():
        raise ValueError(f"-o {path}: no such folder {path.parent}")
    return path


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m optiride.calibrate", description=__doc__.split("\n")[0])
    ap.add_argument("--vessel", type=Path, help="vessel TOML/JSON to calibrate (default: the "
                    "ferry, data/ferry110.toml); its own calibration, if any, is ignored")
    ap.add_argument("--seeds", type=int, default=64, help="number of wave realisations (default 64)")
    ap.add_argument("--duration", type=float, default=600.0, help="scored record per seed [s] (default 600)")
    ap.add_argument("--dt", type=float, default=DEFAULT_DT, help=f"time step [s] (default {DEFAULT_DT})")
    ap.add_argument("-o", "--out", type=Path, required=True,
                    help="output calibration JSON (never inside the optiride package); name "
                         "it in the vessel file as: calibration = \"FILE\"")
    args = ap.parse_args(argv)
    if args.seeds < 2:
        ap.error("--seeds must be >= 2 (the standard error needs two)")
    try:
        out = check_output(args.out)
        vessel = None if args.vessel is None else load_vessel(args.vessel, calibrated=False)
        if vessel is not None and not calibrated_foils(vessel):
            raise ValueError(f"{args.vessel}: the calibration needs a foil in the free "
                             f"stream (an actuator with flow_terms: it fits the "
                             f"fixed-actuator point of Fig. 22)")
    except ValueError as exc:
        print(f"optiride.calibrate: error: {exc}", file=sys.stderr)
        return 2
    try:
        rec = calibrate(args.seeds, args.duration, args.dt, vessel=vessel)
    except RuntimeError as exc:   # a target outside the brackets: this vessel cannot meet it
        print(f"optiride.calibrate: error: {exc}", file=sys.stderr)
        return 2
    rec["vessel_file"] = None if args.vessel is None else str(args.vessel.resolve())
    out.write_text(dumps(rec))
    a = rec["achieved"]
    print(f"damping_scale    = {rec['damping_scale']:.5f} +- {rec['damping_scale_se']:.5f}")
    for n in calibrated_foils(default_vessel(calibrated=False) if vessel is None else vessel):
        print(f"{n}_area_scale = {rec[f'{n}_area_scale']:.5f} +- {rec[f'{n}_area_scale_se']:.5f}"
              f"  (effective area {rec[f'{n}_area_m2']:.3f} m^2, "
              f"A C_La = {rec[f'{n}_lift_effectiveness_m2_per_rad']:.2f} m^2/rad)")
    print(f"mean |WVA| ship alone     = {a['wva_mean_abs_no_actuators_ms2']:.4f} +- "
          f"{a['wva_mean_abs_no_actuators_se_ms2']:.4f} m/s^2 (target {TARGET_NO_ACTUATORS})")
    print(f"mean |WVA| fixed actuators = {a['wva_mean_abs_fixed_actuators_ms2']:.4f} +- "
          f"{a['wva_mean_abs_fixed_actuators_se_ms2']:.4f} m/s^2 (target {TARGET_FIXED_ACTUATORS})")
    print(f"written to {out}; use it with calibration = \"{out}\" in the vessel file")
    return 0


if __name__ == "__main__":
    sys.exit(main())
