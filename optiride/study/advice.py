"""Warnings (not errors) about a problem's settings that make its scores less
trustworthy: a time step coarser than the default settings', a record too short for a
stable MSI.

* **Time step.** ``optiride.sea_settings.SETTINGS["default"]``'s step is the coarsest
  whose error (bias and sampling together) was measured against a fine, long truth on
  the reference fronts (``bench/bench_accuracy.py``, docs/accuracy.md). A coarser
  ``dt_s`` is allowed (a quick look) but warned about.
* **Record length.** A condition's objectives are means over its realisations of
  statistics of finite records; their scatter falls as 1/sqrt(N), N the number of
  encounter periods at the spectral peak in all its scored records (n_seeds x
  duration_s x omega_e / 2 pi). With the sea periodic on the whole simulated time
  (``SeaCondition.period`` "simulation"), measured on the default ferry with its
  actuators held (all gains 0) at 40 kn in SSN5, 12 realisations each: the
  seed-to-seed standard deviation of MSI is 6.5, 4.5, 1.5, 1.1 and 0.6 percentage
  points for records of 60, 120, 300, 600 and 1200 s (14, 28, 69, 139 and 278
  periods), i.e. about 10-13 / sqrt(N) points once N exceeds about 50 (30 kn SSN6:
  8-12 / sqrt(N)); ``MSI_SPREAD_PCT`` takes 14, the upper end of that. With the sea
  periodic on the record ("record", the default), the spread of one realisation's MSI
  on the paper front's five members at 40 kn SSN5 is 6.3-7.2 / sqrt(N) points for
  every transient of 25-100 s and record of 150-600 s (bench_accuracy's
  ``sd_single_realisation``, 128 realisations each); 7.5 is taken. A condition whose
  MSI standard error, spread / sqrt(N), exceeds ``MAX_MSI_SE_PCT`` = 1.4 percentage
  points (more than many differences between neighbouring controllers on a front) is
  warned about: below 100 periods periodic on the simulation, 29 on the record.
"""

from __future__ import annotations

import math

#: Largest standard error of a condition's MSI not warned about [percentage points].
MAX_MSI_SE_PCT = 1.4
#: Seed-to-seed spread of MSI times sqrt(periods), measured (module docstring) [%], by
#: what the sea is periodic on.
MSI_SPREAD_PCT = {"simulation": 14.0, "record": 7.5}
#: Fewest encounter periods (at the spectral peak) over a condition's scored records
#: for an MSI standard error below ``MAX_MSI_SE_PCT``, the sea periodic on the whole
#: simulated time (module docstring).
MIN_ENCOUNTER_PERIODS = 100


def periods_needed(period):
    """Fewest encounter periods for an MSI standard error of at most
    ``MAX_MSI_SE_PCT``, with the sea periodic on ``period`` (``SeaCondition.period``)."""
    return (MSI_SPREAD_PCT[period] / MAX_MSI_SE_PCT) ** 2


def dt_warning(dt_s):
    """A warning line if ``dt_s`` [s] is coarser than the default settings' step, else
    None."""
    from optiride.sea_settings import SETTINGS

    step = SETTINGS["default"].dt_s
    if dt_s <= step * (1.0 + 1e-12):
        return None
    return (f"dt {dt_s:g} s is coarser than the default settings' step {step:g} s, the "
            f"coarsest whose error was measured (docs/accuracy.md): the scores carry more "
            f"time-step error")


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
        if periods < periods_needed(c.period):
            short.append((periods / periods_needed(c.period), periods, c, len(members)))
    if not short:
        return []
    _, periods, c, n = min(short, key=lambda t: t[0])
    need = periods_needed(c.period) * 2 * math.pi / max(c.peak_encounter_frequency, 1e-6)
    sea = f"SSN{c.ssn}" if c.ssn is not None else f"Hs {c.hs:g} m Tp {c.tp:g} s"
    n_groups = len(set(int(i) for i in groups))
    where = (f"{len(short)} of the {n_groups} condition groups; the shortest, " if n_groups > 1
             else "")
    return [f"record too short for a stable MSI in {where}{c.speed_kn:g} kn {sea} "
            f"{c.heading_deg:g} deg: {n} x {c.duration_s:g} s span {periods:.0f} encounter "
            f"periods (fewer than {periods_needed(c.period):.0f}), so its MSI has a standard error "
            f"of about {MSI_SPREAD_PCT[c.period] / math.sqrt(max(periods, 1e-9)):.1f} percentage "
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
