"""An operating profile: the conditions a ship meets, each with its share of time at sea.

Each entry of ``profile`` is one condition group::

    {"speed_kn": 35.0, "ssn": 5, "heading_deg": 180.0, "weight": 0.4}
    {"speed_kn": 30.0, "hs": 2.5, "tp": 8.0, "heading_deg": 150.0, "weight": 0.1}

speed_kn [kn]; the sea as a sea state number ``ssn`` (4, 5, 6) or a significant height
``hs`` [m] with a modal period ``tp`` [s]; heading_deg [deg] (0-360: 180 head seas,
0 following, 90 and 270 beam seas); weight: the share of time at sea in that condition (any non-negative numbers:
they are normalised to sum to 1). Every group is simulated on the problem's
``n_seeds`` wave realisations, and the objectives and constraints aggregate the groups
by their weights (``optiride.objectives.aggregate``: the weighted mean is the expected
value over the profile; ``"worst"`` takes the worst group of non-zero weight).
"""

from __future__ import annotations

import math

import numpy as np

from optiride.objectives import check_weights

from .base import RideControlProblem

FIELDS = ("speed_kn", "ssn", "hs", "tp", "heading_deg", "weight")


def _number(entry, key, where, low=None, high=None, positive=False):
    v = entry.get(key)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ValueError(f"{where}.{key} must be a finite number, got {v!r}")
    if (positive and v <= 0) or (low is not None and v < low) or (high is not None and v > high):
        rng = ("> 0" if positive else f"in [{low:g}, {high:g}]" if high is not None
               else f">= {low:g}")
        raise ValueError(f"{where}.{key} must be {rng}, got {v!r}")
    return float(v)


def check_profile(profile):
    """The profile as a list of complete entries (module docstring), checked;
    ``ValueError`` names the entry and field."""
    if isinstance(profile, dict) or not isinstance(profile, (list, tuple)) or not profile:
        raise ValueError("profile: give a non-empty list of conditions ([[profile]] tables "
                         "with speed_kn, ssn or hs and tp, heading_deg, weight)")
    out = []
    for k, e in enumerate(profile):
        where = f"profile[{k}]"
        if not isinstance(e, dict):
            raise ValueError(f"{where} must be a table, got {e!r}")
        e = {k: v for k, v in e.items() if v is not None}   # a recorded entry's unset fields
        unknown = sorted(set(e) - set(FIELDS))
        if unknown:
            raise ValueError(f"{where}: unknown field(s) {unknown}; expected "
                             f"{', '.join(FIELDS)}")
        entry = {"speed_kn": _number(e, "speed_kn", where, positive=True)}
        if "ssn" in e:
            if "hs" in e or "tp" in e:
                raise ValueError(f"{where}: give ssn, or hs and tp, not both")
            ssn = e["ssn"]
            if isinstance(ssn, bool) or not isinstance(ssn, int):
                raise ValueError(f"{where}.ssn must be an integer sea state number, got {ssn!r}")
            entry.update(ssn=ssn, hs=None, tp=None)
        elif "hs" in e and "tp" in e:
            entry.update(ssn=None, hs=_number(e, "hs", where, low=0.0),
                         tp=_number(e, "tp", where, positive=True))
        else:
            raise ValueError(f"{where}: give the sea as ssn, or as hs [m] and tp [s]")
        entry["heading_deg"] = _number(dict(e, heading_deg=e.get("heading_deg", 180.0)),
                                       "heading_deg", where, low=0.0, high=360.0)
        if "weight" not in e:
            raise ValueError(f"{where}: give its weight (share of time at sea)")
        entry["weight"] = _number(e, "weight", where, low=0.0)
        out.append(entry)
    check_weights([e["weight"] for e in out], len(out))
    return out


class ProfileProblem(RideControlProblem):
    """The condition groups of an operating ``profile`` (module docstring), aggregated
    by their weights. Other keyword settings as :class:`problems.base.RideControlProblem`
    (its single ``heading_deg`` is not used: each entry has its own)."""

    problem_name = "profile"

    def __init__(self, profile=None, **settings):
        if profile is None:
            raise ValueError("the profile problem needs an operating profile: write it as "
                             "[[profile]] tables in a study file (optiride run --config)")
        self.profile = check_profile(profile)
        super().__init__([(e["speed_kn"], e["ssn"]) for e in self.profile], **settings)
        self.group_weights = check_weights([e["weight"] for e in self.profile],
                                           len(self.profile))
        self.config["profile"] = [dict(e) for e in self.profile]
        self.config["groups"] = [{k: e[k] for k in FIELDS if k != "weight"}
                                 for e in self.profile]

    def _conditions(self, n_seeds, wave_seed, duration_s, transient_s, heading_deg,
                    spectrum, sea_method):
        from optiride.conditions import SeaCondition

        conds, index = [], []
        for g, e in enumerate(self.profile):
            for k in range(n_seeds):
                conds.append(SeaCondition(speed_kn=e["speed_kn"], ssn=e["ssn"],
                                          hs=e["hs"], tp=e["tp"], seed=wave_seed + k,
                                          duration_s=float(duration_s),
                                          transient_s=float(transient_s),
                                          heading_deg=e["heading_deg"],
                                          spectrum=spectrum, method=sea_method,
                                          period=self.sea_period))
                index.append(g)
        return tuple(conds), np.array(index)

    @classmethod
    def _from_kwargs(cls, config, kwargs, n_jobs):
        return cls(profile=config["profile"], **kwargs, n_jobs=n_jobs)

    def __setstate_defaults__(self):
        super().__setstate_defaults__()
        self.__dict__.setdefault("group_weights", None)
