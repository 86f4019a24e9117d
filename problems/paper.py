"""The paper's case: 40 kn, SSN5, head seas (Esteban et al. 2005, Fig. 22).

Fig. 22 compares the ship alone (mean WVA 1.62 m/s^2, MSI 47.67 %), with fixed
actuators (1.37 m/s^2, 40.29 %) and with control (0.60 m/s^2, 12.86 %), towing tank.
"""

from __future__ import annotations

from .base import RideControlProblem

#: (speed_kn, ssn) of the paper's Fig. 22 condition; head seas (heading 180 deg).
PAPER_CONDITION = (40.0, 5)


class PaperProblem(RideControlProblem):
    """One condition group, 40 kn SSN5 head seas, on ``n_seeds`` wave realisations.

    Keyword settings as :class:`problems.base.RideControlProblem` (duration_s [s],
    transient_s [s], dt_s [s], n_seeds, wave_seed, objectives, bounds, hv_reference,
    vessel_file, n_jobs).
    """

    problem_name = "paper"

    def __init__(self, **settings):
        settings.setdefault("heading_deg", 180.0)
        super().__init__([PAPER_CONDITION], **settings)
