"""How much memory a run needs, estimated from its sizes before anything is allocated.

A run's memory grows with four sizes: the conditions (sea states x wave realisations),
the steps per condition ((transient + duration) / dt), the population, and the number
of worker copies. The figures below were measured with ``tracemalloc`` on this
package (the paper problem's condition, 28 000 and 100 000 steps: 129 B per step at the
peak of the preparation; kept, with the search mode's loops and the stacked inputs of
``optiride.loopset``, 154 B per step, re-measured after the stacking) and on pymoo 0.6.2 (a population of
100 000 asked 74.5 GiB = 8 pop^2 bytes for one distance matrix of its duplicate
elimination); each is rounded up by about half again:

    per condition and step, kept       PER_STEP_KEPT_B = 240 B  (wave forces, elevations)
    per step, while one is prepared    PER_STEP_PEAK_B = 256 B  (FFT spectra, temporaries)
    per candidate and condition        PER_CANDIDATE_CONDITION_B = 1 kB (metrics, state)
    per candidate                      PER_CANDIDATE_B = 8 kB   (pymoo individuals)
    quadratic in the population        QUADRATIC_B = 96 pop^2 B (three (2 pop)^2 float64
                                       matrices: duplicate elimination, non-dominated
                                       sorting, crowding / survival)
    the interpreter with numpy, numba, scipy and pymoo loaded: BASE_B = 400 MB

Worker copies: the ``processes`` back-end memory-maps the condition arrays once (one
more copy, in shared memory); each Dask worker holds its own copy.
"""

from __future__ import annotations

import math
import os

PER_STEP_KEPT_B = 240
PER_STEP_PEAK_B = 256
PER_CANDIDATE_CONDITION_B = 1024
PER_CANDIDATE_B = 8192
QUADRATIC_B = 96
BASE_B = 400e6


def run_memory_bytes(pop_size, n_conditions, n_steps, condition_copies=1):
    """Estimated peak memory [bytes] of a run (see the module docstring): pop_size
    candidates, n_conditions sea records of n_steps steps each, the condition arrays
    held ``condition_copies`` times (1 + worker copies). Returns a dict of the parts
    and their ``total``."""
    pop, nc, ns = float(pop_size), float(n_conditions), float(n_steps)
    parts = {
        "conditions": PER_STEP_KEPT_B * nc * ns * max(1, condition_copies) + PER_STEP_PEAK_B * ns,
        "population": (PER_CANDIDATE_B + PER_CANDIDATE_CONDITION_B * nc) * 2 * pop,
        "population_quadratic": QUADRATIC_B * pop * pop,
        "interpreter": BASE_B,
    }
    parts["total"] = sum(parts.values())
    return parts


def available_bytes():
    """Memory the machine can give a new process now [bytes] (Linux ``MemAvailable``;
    else free physical pages), or None if it cannot be read."""
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    try:
        return float(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return None


def _gib(b):
    return f"{b / 2 ** 30:.3g} GiB"


def check_memory(pop_size, n_conditions, n_steps, condition_copies=1, available=None):
    """``ValueError`` (one line: the estimate, its largest part and the machine's
    available memory) if the run would not fit; returns the estimate dict."""
    est = run_memory_bytes(pop_size, n_conditions, n_steps, condition_copies)
    avail = available_bytes() if available is None else available
    if avail is not None and est["total"] > avail:
        parts = {k: v for k, v in est.items() if k not in ("total", "interpreter")}
        big = max(parts, key=parts.get)
        what = {"conditions": f"{int(n_conditions)} sea records x {n_steps:.3g} steps",
                "population": f"a population of {int(pop_size)}",
                "population_quadratic": f"a population of {int(pop_size)} (pymoo's "
                                        f"pairwise matrices grow as its square)"}[big]
        raise ValueError(f"the run needs about {_gib(est['total'])} of memory, mostly for "
                         f"{what} ({_gib(est[big])}), but this machine has "
                         f"{_gib(avail)} available: reduce --pop, --seeds, --duration, "
                         f"--transient or raise --dt")
    return est


def n_steps_of(duration_s, transient_s, dt_s):
    """Steps of one sea record, (transient + duration) / dt, as a float (inf if it
    overflows), counted as ``optiride.conditions.prepare_condition`` does."""
    try:
        v = float(transient_s) / float(dt_s) + float(duration_s) / float(dt_s)
    except (OverflowError, ZeroDivisionError):
        return math.inf
    return v if math.isfinite(v) else math.inf
