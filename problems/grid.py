"""The operating grid: SSN 4, 5, 6 x 20, 30, 40 kn, head seas, aggregated.

The seed paper prints waves-to-forces models at 40 kn only; at 20 and 30 kn the
simulator remaps them and says so in ``BatchSimulator.run(...).approximations``,
which every run records in run.json.
"""

from __future__ import annotations

from .base import RideControlProblem

GRID_SSN = (4, 5, 6)
GRID_SPEEDS_KN = (20.0, 30.0, 40.0)


class GridProblem(RideControlProblem):
    """Nine condition groups (every SSN x speed), each on ``n_seeds`` realisations,
    aggregated by ``objectives["aggregation"]``: ``"mean"`` (default) or ``"worst"``.

    ssn, speeds_kn: override the grid (sequences of sea state numbers and speeds [kn]).
    Other keyword settings as :class:`problems.base.RideControlProblem`.
    """

    problem_name = "grid"

    def __init__(self, ssn=GRID_SSN, speeds_kn=GRID_SPEEDS_KN, **settings):
        settings.setdefault("heading_deg", 180.0)
        if not ssn or not speeds_kn:
            raise ValueError("grid: give at least one sea state and one speed")
        groups = [(float(v), int(n)) for n in ssn for v in speeds_kn]
        super().__init__(groups, **settings)
        self.config["ssn"] = [int(n) for n in ssn]
        self.config["speeds_kn"] = [float(v) for v in speeds_kn]

    @classmethod
    def _from_kwargs(cls, config, kwargs, n_jobs):
        return cls(ssn=config.get("ssn", GRID_SSN), speeds_kn=config.get("speeds_kn", GRID_SPEEDS_KN),
                   **kwargs, n_jobs=n_jobs)
