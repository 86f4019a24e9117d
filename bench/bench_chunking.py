"""Chunk widths and vector padding of the kernel, side by side, on the grid's generation.

One generation of the ``grid`` problem (100 candidates on its 18 sea records, the
search-mode loops, all cores) is stepped with several chunkings of the population, in
f64 and in f32, rounds interleaved, best time of each kept: the default
(``optiride.kernel.chunk_bounds`` with the host's vectors, ``kernel.vector_lanes``),
the AVX-512 widths (8 doubles, 16 floats) and narrower chunks. Every chunking gives the
same accumulators (checked: results do not depend on the chunking), so the ratios are
the cost of the padding and of the chunk widths alone.

    python bench/bench_chunking.py [--rounds 4] [--json] [--save PATH]
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

#: (label, chunk width limit, vector lanes or None for the host's) per precision.
CASES = {
    "f64": [("host", 64, None), ("avx512", 64, 8), ("w32", 32, None), ("w24v8", 24, 8)],
    "f32": [("host", 64, None), ("avx512", 64, 16), ("w32", 32, None)],
}


def _load():
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else None


def measure(rounds=4, n=100):
    """{precision: {label: {"bounds", "lanes", "best_s", "over_host"}}} and the machine."""
    from optiride import kernel
    from optiride.problems import make_problem
    from optiride.simulate import numba_threads, run_stack

    problem = make_problem("grid", n_seeds=2, n_jobs=-1)
    stack = problem.simulator._loops_for(problem.search_metric_names()).stacks[0]
    rng = np.random.default_rng(0)
    gains = problem.space.to_gains(rng.uniform(problem.xl, problem.xu, size=(n, problem.n_var)))
    out = {"candidates": n, "records": stack.n_records, "register_bits": kernel.register_bits(),
           "rounds": rounds, "load_average_1min_start": _load()}
    with numba_threads(-1):
        import numba

        threads = numba.get_num_threads()
        for precision, cases in CASES.items():
            bounds = {}
            for label, width, vector in cases:
                v = kernel.vector_lanes(precision) if vector is None else vector
                bounds[label] = kernel.chunk_bounds(n, threads, width, v)
            ref = run_stack(stack, gains, precision=precision)[0]      # also compiles
            best = dict.fromkeys(bounds, float("inf"))
            for _ in range(rounds):
                for label, b in bounds.items():
                    t0 = time.perf_counter()
                    acc = run_stack(stack, gains, bounds=b, precision=precision)[0]
                    best[label] = min(best[label], time.perf_counter() - t0)
                    if not np.array_equal(acc, ref):
                        raise AssertionError(f"{precision} {label}: accumulators differ")
            out[precision] = {label: {"chunk_widths": np.diff(b).tolist(), "lanes": int(b[-1]),
                                      "best_s": best[label],
                                      "over_host": best["host"] / best[label]}
                              for label, b in bounds.items()}
    out["load_average_1min_end"] = _load()
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=4)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--save", metavar="PATH")
    a = ap.parse_args(argv)
    from optiride.provenance import git_revision, now_iso

    result = {"date_utc": now_iso(), "git_revision": git_revision(), **measure(a.rounds)}
    if a.save:
        with open(a.save, "w") as fh:
            json.dump(result, fh, indent=2)
    if a.json:
        print(json.dumps(result, indent=2))
        return
    print(f"grid generation: {result['candidates']} candidates x {result['records']} records, "
          f"{result['register_bits']}-bit vectors, load {result['load_average_1min_start']:.1f}"
          f" -> {result['load_average_1min_end']:.1f}")
    for precision in CASES:
        for label, r in result[precision].items():
            print(f"  {precision} {label:7s} lanes {r['lanes']:4d} chunks {r['chunk_widths']}: "
                  f"{r['best_s']:.3f} s  (host / this {r['over_host']:.3f})")


if __name__ == "__main__":
    main()
