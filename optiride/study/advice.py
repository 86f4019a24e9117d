"""Warnings (not errors) about a problem's settings that make its scores less
trustworthy: a time step coarser than the converged one, a record too short for a
stable MSI.

* **Time step.** ``optiride.simulate.DEFAULT_DT`` = 0.025 s is the converged step:
  halving it changes no metric by more than 1 % (tests/test_core_convergence.py); at
  0.05 s a rate-limit fraction already moves by 0.013 and the largest T-foil incidence
  by 1.7 %. A coarser ``dt_s`` is allowed (a quick look) but warned about.
* **Record length.** A condition's objectives are means over its realisations of
  statistics of finite records; their scatter falls as 1/sqrt(N), N the number of
  encounter periods at the spectral peak in all its scored records (n_seeds x
  duration_s x omega_e / 2 pi). Measured on the default ferry with its actuators held
  (all gains 0) at 40 kn in SSN5, 12 realisations each: the seed-to-seed standard
  deviation of MSI is 6.5, 4.5, 1.5, 1.1 and 0.6 percentage points for records of 60,
  120, 300, 600 and 1200 s (14, 28, 69, 139 and 278 periods), i.e. about 10-13 /
  sqrt(N) points once N exceeds about 50 (30 kn SSN6: 8-12 / sqrt(N));
  ``MSI_SPREAD_PCT`` takes 14, the upper end of that. Below ``MIN_ENCOUNTER_PERIODS`` = 100 periods the standard error of a
  condition's MSI exceeds about 1.4 percentage points, more than many differences
  between neighbouring controllers on a front. (The default 2 x 600 s spans 148-278
  periods over the grid's conditions.)
"""

from __future__ import annotations

import math

#: Fewest encounter periods (at the spectral peak) over a condition's scored records
#: for an MSI standard error below about 1.4 percentage points (module docstring).
MIN_ENCOUNTER_PERIODS = 100
#: Seed-to-seed spread of MSI times sqrt(periods), measured (module docstring) [%].
MSI_SPREAD_PCT = 14.0


def dt_warning(dt_s):
    """A warning line if ``dt_s`` [s] is coarser than the converged step, else None."""
    from optiride.simulate import DEFAULT_DT

    if dt_s <= DEFAULT_DT * (1.0 + 1e-12):
        return None
    return (f"dt {dt_s:g} s is coarser than the converged step {DEFAULT_DT:g} s (halving "
            f"{DEFAULT_DT:g} s changes no metric by more than 1 %; at 0.05 s a rate-limit "
            f"fraction moves by 0.013): the scores carry time-step error")


def record_warnings(conditions, groups):
    """A one-line warning (in a list) if any condition group's scored records span
    fewer than ``MIN_ENCOUNTER_PERIODS`` encounter periods at the spectral peak, naming
    the shortest and the record it would need; else [].

    conditions: the problem's SeaConditions; groups: (n_conditions,) group index of
    each (its realisations share a group)."""
    short = []
    for g in sorted(set(int(i) for i in groups)):
        members = [c for c, i in zip(conditions, groups) if int(i) == g]
        c = members[0]
        periods = sum(m.duration_s for m in members) * c.peak_encounter_frequency / (2 * math.pi)
        if periods < MIN_ENCOUNTER_PERIODS:
            short.append((periods, c, len(members)))
    if not short:
        return []
    periods, c, n = min(short, key=lambda t: t[0])
    need = MIN_ENCOUNTER_PERIODS * 2 * math.pi / max(c.peak_encounter_frequency, 1e-6)
    sea = f"SSN{c.ssn}" if c.ssn is not None else f"Hs {c.hs:g} m Tp {c.tp:g} s"
    n_groups = len(set(int(i) for i in groups))
    where = (f"{len(short)} of the {n_groups} condition groups; the shortest, " if n_groups > 1
             else "")
    return [f"record too short for a stable MSI in {where}{c.speed_kn:g} kn {sea} "
            f"{c.heading_deg:g} deg: {n} x {c.duration_s:g} s span {periods:.0f} encounter "
            f"periods (fewer than {MIN_ENCOUNTER_PERIODS}), so its MSI has a standard error "
            f"of about {MSI_SPREAD_PCT / math.sqrt(max(periods, 1e-9)):.1f} percentage "
            f"points; about {need:.0f} s of record in all (--duration x --seeds) is enough"]


def problem_warnings(problem):
    """Every warning line about a ride-control problem's settings (may be empty): the
    problem's own ``settings_warnings()`` (``optiride.study.interface.StudyProblem``; the
    ferry's: :func:`layout_warnings`; the roll problem's: its step, checked by its own
    tests, not by the ferry's MSI criteria)."""
    return list(problem.settings_warnings())


def layout_warnings(problem):
    """The ferry problems' warnings: the time step and the records' MSI criteria."""
    lines = [w for w in (dt_warning(problem.dt_s),) if w]
    return lines + record_warnings(problem.conditions, problem.group_index)
