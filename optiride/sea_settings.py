"""How finely an optimisation scores each candidate: the time step, the transient, the
scored record, the realisations per condition and what the sea is periodic on.

A named setting is data: ``SETTINGS["default"]`` is the cheapest setting whose error
against a fine, long truth is at most that of the setting used before the accuracy was
measured (``SETTINGS["legacy"]``), on every objective of the paper and grid reference
fronts (``bench/bench_accuracy.py``; the measurement is
``bench/results/2026-12-22_accuracy_period.json``, docs/accuracy.md). ``optiride run
--settings legacy`` scores as runs did before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .conditions import SEA_PERIODS


@dataclass(frozen=True)
class SeaSettings:
    """How each candidate is scored.

    Attributes
    ----------
    dt_s : float
        Time step [s].
    transient_s : float
        Simulated first and discarded [s].
    duration_s : float
        The scored record per realisation [s].
    n_seeds : int
        Wave realisations per condition.
    sea_period : {"record", "simulation"}
        What the synthesised sea is periodic on (``SeaCondition.period``).
    source : str
        Where the setting comes from.
    """

    dt_s: float
    transient_s: float
    duration_s: float
    n_seeds: int
    sea_period: str
    source: str

    def __post_init__(self):
        for name in ("dt_s", "duration_s"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"SeaSettings.{name} must be a positive number of seconds, got {v!r}")
        if not (isinstance(self.transient_s, (int, float)) and math.isfinite(self.transient_s)
                and self.transient_s >= 0):
            raise ValueError(f"SeaSettings.transient_s must be >= 0 s, got {self.transient_s!r}")
        if isinstance(self.n_seeds, bool) or not isinstance(self.n_seeds, int) or self.n_seeds < 1:
            raise ValueError(f"SeaSettings.n_seeds must be an integer >= 1, got {self.n_seeds!r}")
        if self.sea_period not in SEA_PERIODS:
            raise ValueError(f"SeaSettings.sea_period must be one of {SEA_PERIODS}, "
                             f"got {self.sea_period!r}")


SETTINGS = {
    "default": SeaSettings(
        dt_s=0.05, transient_s=25.0, duration_s=300.0, n_seeds=2, sea_period="record",
        source="bench/bench_accuracy.py: the cheapest setting at the legacy setting's error "
               "or less on every objective of the paper and grid reference fronts "
               "(bench/results/2026-12-22_accuracy_period.json)"),
    "legacy": SeaSettings(
        dt_s=0.025, transient_s=100.0, duration_s=600.0, n_seeds=2, sea_period="simulation",
        source="the settings of the runs made before the accuracy was measured "
               "(optiride.simulate.DEFAULT_DT, 100 s + 600 s, 2 realisations)"),
}


def sea_settings(name):
    """The named setting.

    Parameters
    ----------
    name : str
        A key of ``SETTINGS``.

    Returns
    -------
    SeaSettings

    Raises
    ------
    ValueError
        An unknown name, with the known ones.
    """
    try:
        return SETTINGS[name]
    except (KeyError, TypeError):
        raise ValueError(f"settings {name!r}: choose one of {', '.join(SETTINGS)}") from None
