"""Observed order in dt of the ferry's closed-loop metrics: the time fractions (rate
and amplitude limits, cavitating, emerged) beside the loop's own (MSI, WVA RMS, the
actuators' angle and rate RMS), on the same sea realisations at every step.

Each metric is the mean over ``--seeds`` realisations (40 kn, SSN 5, 300 s after 50 s
of transient: the record length, and so the realisation, is the same at every step,
``tests/test_core_convergence.py``), for three controllers of that test (small,
moderate, saturating gains). The error at a step is the difference from the finest
step's value (self-convergence), and the observed order the least-squares slope of
log(error) over log(dt).

    python bench/bench_fraction_orders.py [--dts 0.05,0.025,...] [--seeds 4] [--json]
"""

from __future__ import annotations

import argparse
import json
import math
import os

import numpy as np

#: Controllers of tests/test_core_convergence.py (T-foil Kp, Ki, Kd, flaps Kp, Ki, Kd,
#: flaps' mean [rad]).
GAIN_SETS = {
    "small": (0.02, 0.05, 0.002, 0.02, 0.05, 0.002, math.radians(7.5)),
    "moderate": (0.1, 0.2, 0.01, 0.1, 0.2, 0.01, math.radians(7.5)),
    "saturating": (0.2, 1.0, 0.01, 0.3, 1.0, 0.01, math.radians(5.0)),
}
METRICS = ("tf_frac_rate_limit", "fl_frac_rate_limit", "tf_frac_amp_limit",
           "fl_frac_amp_limit", "tf_frac_cavitating", "tf_frac_emerged", "fl_frac_emerged",
           "msi_pct", "wva_rms_ms2", "tf_angle_rms_rad", "fl_angle_rms_rad",
           "tf_rate_rms_rad_s")
DTS = (0.05, 0.025, 0.0125, 0.00625, 0.003125)


def run(dts=DTS, seeds=4):
    """{metric: {controller: {values, errors, order}}} (see the module doc)."""
    from optiride import BatchSimulator, SeaCondition, default_vessel

    g = np.array(list(GAIN_SETS.values()))
    values = {}
    for dt in dts:
        conds = [SeaCondition(40.0, 5, seed=s, duration_s=300.0, transient_s=50.0)
                 for s in range(seeds)]
        r = BatchSimulator(default_vessel(), conds, dt=dt).run(g, n_jobs=1)
        values[dt] = {k: r.metrics[k].mean(axis=1) for k in METRICS}
    out = {}
    for k in METRICS:
        out[k] = {}
        for i, name in enumerate(GAIN_SETS):
            vals = [float(values[dt][k][i]) for dt in dts]
            err = [abs(v - vals[-1]) for v in vals[:-1]]
            order = (float(np.polyfit(np.log(dts[:-1]), np.log(err), 1)[0])
                     if min(err) > 0 else None)
            out[k][name] = {"values": vals, "errors": err, "order": order}
    return {"dts_s": list(dts), "seeds": seeds, "metrics": out,
            "load_average_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else None}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dts", default=",".join(str(d) for d in DTS),
                    help="the steps [s], coarse to fine (the last is the truth)")
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    r = run(tuple(float(x) for x in a.dts.split(",")), a.seeds)
    if a.json:
        print(json.dumps(r, indent=2))
        return
    for k, per in r["metrics"].items():
        for name, v in per.items():
            order = "-" if v["order"] is None else f"{v['order']:.2f}"
            print(f"{k:20s} {name:10s} errors {' '.join(f'{e:.1e}' for e in v['errors'])}"
                  f"  order {order}")


if __name__ == "__main__":
    main()
