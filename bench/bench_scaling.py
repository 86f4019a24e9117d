"""How the batch simulator's throughput scales from 1 to 2 cores, per back-end.

In one process, interleaved over rounds (best wall time kept), for a population of
candidates over one 40 kn SSN5 record:

  threads     numba threads inside the kernel (n_jobs 1, 2)
  processes   joblib (loky) worker processes over chunks, one thread each (1, 2)
  dask        a LocalCluster on 127.0.0.1 with 1 and 2 single-threaded workers

    python bench/bench_scaling.py [--json] [--candidates N] [--duration S]

Results are bit-identical across back-ends (checked here before timing).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from optiride.conditions import SeaCondition
from optiride.parallel import DaskBackend, ProcessBackend
from optiride.simulate import BatchSimulator
from optiride.vessel import default_vessel


def population(n, seed=1):
    rng = np.random.default_rng(seed)
    scale = np.array([0.05, 0.1, 0.005, 0.05, 0.1, 0.005, 0.0])
    g = np.abs(rng.normal(size=(n, 7))) * scale
    g[:, 6] = np.radians(7.5)
    return g


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--candidates", type=int, default=1024)
    ap.add_argument("--duration", type=float, default=300.0, help="record [s]")
    ap.add_argument("--rounds", type=int, default=4)
    args = ap.parse_args(argv)

    sim = BatchSimulator(default_vessel(), SeaCondition(40, 5, seed=0, duration_s=args.duration,
                                                        transient_s=50.0))
    gains = population(args.candidates)
    steps = args.candidates * sim.prepared[0].n_steps
    reference = sim.run(gains)
    setups = {
        "threads_1": (None, 1), "threads_2": (None, 2),
        "processes_1": (ProcessBackend(1), 1), "processes_2": (ProcessBackend(2), 1),
        "dask_1": (DaskBackend(n_workers=1, chunks_per_worker=2), 1),
        "dask_2": (DaskBackend(n_workers=2, chunks_per_worker=2), 1),
    }
    try:
        for name, (backend, n_jobs) in setups.items():      # warm up, check equality
            res = sim.run(gains, n_jobs=n_jobs, backend=backend)
            same = all(np.array_equal(res.metrics[k], reference.metrics[k]) for k in res.metrics)
            if not same:
                raise SystemExit(f"{name}: results differ from the threads back-end")
        best = {name: float("inf") for name in setups}
        for _ in range(args.rounds):
            for name, (backend, n_jobs) in setups.items():
                t0 = time.perf_counter()
                sim.run(gains, n_jobs=n_jobs, backend=backend)
                best[name] = min(best[name], time.perf_counter() - t0)
    finally:
        for backend, _ in setups.values():
            if backend is not None:
                backend.close()
    rate = {name: steps / t for name, t in best.items()}
    out = {"unit": "candidate-steps/s", "candidates": args.candidates,
           "steps_per_candidate": sim.prepared[0].n_steps, "dt_s": sim.dt, **rate}
    for b in ("threads", "processes", "dask"):
        out[f"{b}_scaling_2_over_1"] = rate[f"{b}_2"] / rate[f"{b}_1"]
    if args.json:
        print(json.dumps(out))
    else:
        for b in ("threads", "processes", "dask"):
            print(f"{b:10s} 1 core {rate[f'{b}_1']:.3g}  2 cores {rate[f'{b}_2']:.3g} "
                  f"candidate-steps/s   x{out[f'{b}_scaling_2_over_1']:.2f}")


if __name__ == "__main__":
    main()
