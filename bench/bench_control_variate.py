"""The linear closed loop as a control variate: its variance reduction and its cost.

For members of the paper reference front (``results/paper-reference/front.csv``) at a
named sea setting (``optiride.sea_settings.SETTINGS``, default and legacy), over
``--seeds`` realisations of the paper's condition (40 kn, SSN5, head seas), this
script runs the kernel (full metrics, one thread) and ``optiride.control_variate``
(the linear loop's time-domain statistics L_td on the same force series, and L_fd on
the sea's own frequency grid), and reports per member and statistic:

* the mean and standard error of the plain estimate Y and of Y_cv = Y - (L_td - L_fd);
* the variance reduction var(Y) / var(Y_cv) (beta = 1, unbiased), and that with the
  sample's optimal beta = cov(Y, L_td) / var(L_td) (biased O(1/n): for comparison only);
* the correction's mean, mean(L_td - L_fd), in its standard errors (0 in expectation:
  the check that the correction adds no bias);
* the grid's L_fd against the continuous-spectrum prediction ``freqdomain.predict``
  (the spectrum's discretisation on the record's grid);

and the seconds of the kernel (full metrics and search mode) and of L_td and L_fd for
the same candidates and seas, with the load average (the machine may be shared).

    python bench/bench_control_variate.py --json          # one JSON object on stdout
    python bench/bench_control_variate.py --seeds 32 --members 4 --save out.json
"""

import argparse
import csv
import json
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

STATS = ("msi_pct", "wva_mean_abs_ms2", "wva_rms_ms2", "wva_freq_rad_s", "tf_angle_rms_rad",
         "tf_rate_rms_rad_s", "tf_lift_rms_kn", "tf_aoa_rms_rad", "fl_angle_rms_rad",
         "fl_rate_rms_rad_s", "fl_lift_rms_kn")


def front_members(n):
    """n members of the paper front spread evenly along its MSI (rows of front.csv)."""
    rows = list(csv.DictReader(open(ROOT / "results" / "paper-reference" / "front.csv")))
    rows.sort(key=lambda r: float(r["obj_msi_pct"]))
    pick = np.unique(np.linspace(0, len(rows) - 1, n).round().astype(int))
    return [rows[i] for i in pick]


def _se(x):
    return float(x.std(ddof=1) / np.sqrt(len(x)))


def measure(setting_name, members, n_seeds, log):
    import problems
    from optiride import control_variate as cvm
    from optiride import freqdomain as fd
    from optiride.sea_settings import SETTINGS

    s = SETTINGS[setting_name]
    p = problems.make_problem("paper", n_seeds=n_seeds, dt_s=s.dt_s, transient_s=s.transient_s,
                              duration_s=s.duration_s, sea_period=s.sea_period)
    gains = np.array([[float(r[k]) for k in p.gain_names] for r in members])
    p.simulate(gains[:1, :])                               # compile / load the kernels
    p.simulate(gains[:1, :], search=True)
    t = time.perf_counter()
    res = p.simulate(gains)
    t_kernel = time.perf_counter() - t
    t = time.perf_counter()
    p.simulate(gains, search=True)
    t_search = time.perf_counter() - t
    sim = p.simulator
    layout = sim.layout
    t = time.perf_counter()
    td = cvm.time_domain(layout, sim.prepared, gains)
    t_td = time.perf_counter() - t
    t = time.perf_counter()
    fq = cvm.frequency_domain(layout, sim.prepared, gains, sim.vessel)
    t_fd = time.perf_counter() - t
    t = time.perf_counter()
    ss = cvm.steady_state_time_domain(layout, sim.prepared, gains, sim.vessel)
    t_ss = time.perf_counter() - t
    t = time.perf_counter()
    cvm.frequency_domain(layout, sim.prepared, gains, sim.vessel, mean_abs="gaussian")
    t_fd_gauss = time.perf_counter() - t
    n_steps = sim.prepared[0].n_steps
    log(f"{setting_name}: kernel {t_kernel:.3f} s (search {t_search:.3f} s), "
        f"L_td {t_td:.3f} s (steady state by FFT {t_ss:.3f} s), L_fd {t_fd:.3f} s "
        f"(Gaussian mean |WVA| {t_fd_gauss:.3f} s) for {len(gains)} x {n_seeds} x {n_steps} steps")
    out = {"setting": setting_name, "dt_s": s.dt_s, "transient_s": s.transient_s,
           "duration_s": s.duration_s, "sea_period": s.sea_period, "n_seeds": n_seeds,
           "n_candidates": len(gains), "n_steps": n_steps,
           "candidate_steps": len(gains) * n_seeds * n_steps,
           "seconds": {"kernel_full": t_kernel, "kernel_search": t_search,
                       "l_td": t_td, "l_td_steady_state_fft": t_ss, "l_fd": t_fd,
                       "l_fd_gaussian_mean_abs": t_fd_gauss},
           "cost_l_td_over_kernel_full": t_td / t_kernel,
           "cost_l_td_plus_l_fd_over_kernel_search": (t_td + t_fd) / t_search,
           "cost_fft_l_td_plus_l_fd_over_kernel_search": (t_ss + t_fd) / t_search,
           "steady_state_l_td_max_relative_difference": {
               k: float(np.max(np.abs(ss[k] - td[k]) / np.maximum(np.abs(td[k]), 1e-300)))
               for k in td.values if k in ss.values},
           "members": []}
    for i, r in enumerate(members):
        pred = fd.predict(p.vessel, p.conditions[0], gains[i], dt=s.dt_s)
        row = {"solution": int(r["solution"]), "obj_msi_pct": float(r["obj_msi_pct"]),
               "gains": dict(zip(p.gain_names, gains[i].tolist())),
               "continuous_prediction": {"msi_pct": pred["msi_pct"],
                                         "wva_rms_ms2": pred["wva_rms_ms2"]},
               "stats": {}}
        for name in STATS:
            if name not in td.values or name not in res.metrics:
                continue
            y = np.asarray(res.metrics[name][i], dtype=float)
            lt, lf = td[name][i], fq[name][i]
            d = lt - lf
            ycv = y - d
            beta = float(cvm.optimal_beta(y, lt))
            yb = y - beta * d
            var_y, var_cv = float(y.var(ddof=1)), float(ycv.var(ddof=1))
            row["stats"][name] = {
                "y_mean": float(y.mean()), "y_se": _se(y),
                "y_cv_mean": float(ycv.mean()), "y_cv_se": _se(ycv),
                "variance_reduction": var_y / var_cv if var_cv > 0 else None,
                "optimal_beta": beta,
                "variance_reduction_optimal_beta": (var_y / float(yb.var(ddof=1))
                                                    if yb.var() > 0 else None),
                "correlation_y_l_td": (float(np.corrcoef(y, lt)[0, 1])
                                       if lt.std() > 0 and y.std() > 0 else None),
                "correction_mean": float(d.mean()), "correction_se": _se(d),
                "l_fd_grid": float(lf[0]),
                "l_fd_spread": float(lf.max() - lf.min()),
            }
        out["members"].append(row)
        msi = row["stats"]["msi_pct"]
        log(f"  #{row['solution']}: MSI {msi['y_mean']:.3f}+-{msi['y_se']:.3f} -> "
            f"{msi['y_cv_mean']:.3f}+-{msi['y_cv_se']:.3f} (x{msi['variance_reduction']:.2f}); "
            + ", ".join(f"{k} x{v['variance_reduction']:.2f}" for k, v in row["stats"].items()
                        if k != "msi_pct" and v["variance_reduction"]))
    return out


def run(opts, log):
    load0 = os.getloadavg()
    t0 = time.perf_counter()
    members = front_members(opts.members)
    results = [measure(name, members, opts.seeds, log) for name in opts.settings]
    return {"bench": "control_variate", "date": time.strftime("%Y-%m-%d"),
            "machine": {"python": platform.python_version(), "cpus": os.cpu_count()},
            "load_before": list(load0), "load_after": list(os.getloadavg()),
            "elapsed_s": time.perf_counter() - t0, "settings": results}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", action="store_true", help="one JSON object on stdout")
    ap.add_argument("--save", help="write the JSON here too")
    ap.add_argument("--seeds", type=int, default=32, help="realisations (default 32)")
    ap.add_argument("--members", type=int, default=4, help="front members (default 4)")
    ap.add_argument("--settings", nargs="+", default=["default", "legacy"],
                    help="named sea settings (default: default legacy)")
    opts = ap.parse_args(argv)
    os.environ.setdefault("NUMBA_NUM_THREADS", "1")
    log = (lambda s: print(s, file=sys.stderr)) if opts.json else print
    out = run(opts, log)
    text = json.dumps(out, indent=1)
    if opts.save:
        Path(opts.save).write_text(text + "\n")
    if opts.json:
        print(text)


if __name__ == "__main__":
    main()
