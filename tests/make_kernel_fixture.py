"""Write tests/data/ferry_kernel_fixture.npz: the ferry's metrics from the kernel as it
stood before the closed loop became a layout (commit 382ee25), kept so that every later
kernel is held to them (tests/test_layout_fixture.py). Re-running this script on a later
kernel would only compare that kernel with itself: it is kept to show how the fixture
was made, not to be re-run.
"""

import numpy as np

from optiride import BatchSimulator, SeaCondition
from optiride.vessel import seed_vessel
from optiride.simulate import GAIN_COLUMNS

# the seas as synthesised then: periodic on the whole simulated time
CONDITIONS = [SeaCondition(40, 5, seed=11, duration_s=120, transient_s=30, period="simulation"),
              SeaCondition(30, 6, seed=12, duration_s=120, transient_s=30, heading_deg=150,
                           period="simulation"),
              SeaCondition(20, 4, seed=13, duration_s=120, transient_s=30,
                           method="shaping_filter", period="simulation")]


def fixture_gains():
    """Zero gains, the reference run's typical gains, and random ones on a log scale up to
    saturating values (seeded), 200 candidates x 7 (GAIN_COLUMNS)."""
    rng = np.random.default_rng(2026)
    g = 10.0 ** rng.uniform(-4, 0.5, size=(200, 7))
    g[rng.random((200, 7)) < 0.2] = 0.0
    g[:, 6] = rng.uniform(0, np.radians(15), 200)
    g[0] = 0.0
    return g


def main():
    g = fixture_gains()
    out = {"gains": g, "gain_columns": np.array(GAIN_COLUMNS)}
    for name, vessel in (("ferry", seed_vessel()), ("alone", seed_vessel().without_actuators())):
        res = BatchSimulator(vessel, CONDITIONS).run(g, histories=[0, 5], n_jobs=-1)
        for k, v in res.metrics.items():
            out[f"{name}/{k}"] = v
        out[f"{name}/diverged"] = res.diverged
        for i in (0, 5):
            for s in ("wva_ms2", "tf_angle_rad", "fl_angle_rad", "heave_m"):
                out[f"{name}/hist{i}/{s}"] = res.histories[i][0][s]
    np.savez_compressed("tests/data/ferry_kernel_fixture.npz", **out)


if __name__ == "__main__":
    main()
