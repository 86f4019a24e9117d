"""The ferry's generated kernel of this checkout against that of an earlier revision,
side by side in one process (the machine is shared: compare the ratios).

The earlier revision's ``optiride`` and ``problems`` are taken from this checkout's git
history (``git archive REV``), renamed ``optiride_old`` / ``problems_old`` and imported
beside today's package, so both generators and both kernels run in one process on the
same inputs:

* the old kernel on its own prepared loop (default vessel, one SSN 5 sea at 40 kn);
* today's kernel with the physics the old one had (the T-foil's cavity lift of
  ``optiride.cavitation`` switched off): on the old loop's exact inputs (sea arrays,
  and every run-time parameter taken from the old loop by name), so that its
  accumulators must be the old ones, bit for bit (``same_bits``), and the time ratio
  is that of the emitted code alone (``new_over_old``; ``same_source``: the two
  generators' sources are the same text, the package's name aside);
* today's kernel as it runs by default (cavity lift on, its own parameters, the same
  sea arrays): ``default_over_old`` and ``cavity_lift_cost`` (its time over the
  cavity-lift-off kernel's, minus one).

Every kernel is compiled in this process (empty numba and kernel caches: a kernel
loaded from numba's on-disk cache ran up to about 6 % slower than the same source
compiled in the process, which a cached side against a compiled one would time instead
of the code).
Rounds are interleaved and the best wall time of each kernel is kept. Two controls show,
in the same run, what the ratio of identical code is: the old kernel timed twice under
two labels (``old_over_old_again``: the machine's noise) and today's source compiled a
second time as a module of another name (``new_over_new_twin``: two compilations of one
text, whose machine code lands at other addresses, differ by a few per cent).

    python bench/bench_kernel_revision.py [--revision REV] [--rounds N] [--search]
                                          [--threads N] [--json]

``--search``: every layout keeps only the metrics the paper problem's search mode
reduces (``optiride.metrics.needed`` of its ``search_metric_names``), the kernel of a
generation; ``--threads``: numba's threads (default: all); ``--cpu-time``: each call
timed by the process's CPU time instead of the wall clock (on a machine that others
load, with ``--threads 1``: the kernel's own time).

The default revision, 5140628, is main as it was before the actuators became one list
and the calibration an effective area.
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import importlib
import io
import json
import os
import re
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REVISION = "5140628"
_RENAME = re.compile(r"\b(from|import) (optiride|problems)(\.|\b)")


def import_revision(revision, folder):
    """Import ``revision``'s ``optiride`` and ``problems`` as ``optiride_old`` and
    ``problems_old`` (unpacked under ``folder``); returns ``optiride_old``."""
    blob = subprocess.run(["git", "archive", "--format=tar", revision, "optiride", "problems"],
                          cwd=HERE.parent, capture_output=True, check=True).stdout
    with tarfile.open(fileobj=io.BytesIO(blob)) as tar:
        tar.extractall(folder, filter="data")
    for name in ("optiride", "problems"):
        (Path(folder) / name).rename(Path(folder) / f"{name}_old")
        for py in (Path(folder) / f"{name}_old").rglob("*.py"):
            py.write_text(_RENAME.sub(lambda m: f"{m[1]} {m[2]}_old{m[3]}", py.read_text()))
    sys.path.insert(0, str(folder))
    return importlib.import_module("optiride_old")


def _without_cavity_lift(vessel):
    """The vessel with every actuator's cavity lift switched off (the physics before
    ``optiride.cavitation``)."""
    return dataclasses.replace(vessel, actuators=tuple(
        dataclasses.replace(a, physics=dataclasses.replace(a.physics, cavity_lift=False))
        for a in vessel.actuators))


class _Kernel:
    """One generated kernel called on fixed inputs: ``call()`` -> accumulators."""

    def __init__(self, kernel_module, layout, metrics_module, arrays, n_transient, gains,
                 threads):
        n_acc = len(metrics_module.accumulators(layout.metrics))
        self.names = metrics_module.accumulators(layout.metrics)
        self.layout = layout
        self.fn = kernel_module.get_kernel(layout, False)
        lanes = kernel_module.vector_lanes("f64")
        n = gains.shape[0]
        n_pad = -(-n // lanes) * lanes
        self.gains = np.zeros((n_pad, gains.shape[1]))
        self.gains[:n] = gains
        self.arrays, self.n_transient = arrays, n_transient
        self.tasks = kernel_module.task_table(n, 1, threads, vector=lanes)
        self.shape = (1, n_pad, n_acc)
        self.n = n

    def call(self):
        acc = np.zeros(self.shape)
        div = np.zeros(self.shape[:2], dtype=np.bool_)
        self.fn(self.gains, *self.arrays, self.n_transient, acc, div, np.zeros((1, 1, 1, 1)),
                self.tasks)
        return {k: acc[0, :self.n, i] for i, k in enumerate(self.names)}


def _search_subset(layout, metrics_module):
    """``layout`` with only the paper problem's search-mode metrics."""
    if str(HERE.parent) not in sys.path:        # the checkout's ``problems``
        sys.path.insert(0, str(HERE.parent))
    from problems import make_problem

    names = make_problem("paper").search_metric_names()
    return dataclasses.replace(layout, metrics=metrics_module.needed(layout.metrics, names))


def run(revision=REVISION, rounds=20, n=512, duration_s=600.0, search=False, threads=None,
        cpu_time=False):
    """The three kernels timed (see the module's doc); a dict of figures."""
    sys.path.insert(0, str(HERE))
    from bench_simulator import population

    import numba

    if threads:
        numba.set_num_threads(int(threads))

    from optiride import BatchSimulator, SeaCondition, default_vessel, kernel, metrics
    from optiride.kernel_threads import ThreadedKernel
    from optiride.loopset import single_stack

    old = import_revision(revision, tempfile.mkdtemp(prefix="optiride-revision-"))
    from optiride_old import kernel as old_kernel
    from optiride_old import metrics as old_metrics
    from optiride_old.loopset import single_stack as old_single_stack

    sea = dict(duration_s=duration_s, transient_s=50.0)
    old_loop = old.BatchSimulator(old.default_vessel(),
                                  old.SeaCondition(40, 5, seed=0, **sea)).loops[0]
    old_stack = old_single_stack(old_loop)
    arrays = old_stack.inputs("f64")
    old_params = dict(zip(old_kernel.parameter_names(old_loop.layout), arrays[0][0]))
    g = np.ascontiguousarray(population(n))
    threads = numba.get_num_threads()

    old_layout = _search_subset(old_loop.layout, old_metrics) if search else old_loop.layout
    kernels = {"old": _Kernel(old_kernel, old_layout, old_metrics, arrays,
                              old_stack.n_transient, g, threads)}
    for label, vessel in (("new", _without_cavity_lift(default_vessel())),
                          ("default", default_vessel())):
        loop = BatchSimulator(vessel, SeaCondition(40, 5, seed=0, **sea)).loops[0]
        stack = single_stack(loop)
        names = kernel.parameter_names(loop.layout)
        params = stack.params.copy()
        if label == "new":      # the old loop's parameters, by name; none may be missing
            missing = [k for k in names if k not in old_params]
            if missing:
                raise SystemExit(f"bench_kernel_revision: parameters new since {revision} "
                                 f"with the cavity lift off: {missing}")
            params[0] = [old_params[k] for k in names]
            if np.array_equal(params, arrays[0]):     # the same run-time vector: share it
                params = arrays[0]
        layout = _search_subset(loop.layout, metrics) if search else loop.layout
        kernels[label] = _Kernel(kernel, layout, metrics, (params, *arrays[1:]),
                                 old_stack.n_transient, g, threads)
        if kernels[label].gains.shape == kernels["old"].gains.shape:
            kernels[label].gains = kernels["old"].gains   # the same memory for every kernel

    # the emitted source, the package's name aside
    sources = {"old": old_kernel.generate_source(old_layout, False).replace(
        "optiride_old", "optiride"), "new": kernel.generate_source(kernels["new"].layout, False)}
    # the noise floor: the old kernel timed a second time under another label, and
    # today's source compiled a second time as a module of another name (a separate
    # compilation of the same text: what code placement alone does)
    kernels["old_again"] = kernels["old"]
    twin = copy.copy(kernels["new"])
    twin.fn = ThreadedKernel(kernel.import_generated(
        kernel.generate_source(twin.layout, False), "optiride_kernel_revision_twin").step_tasks)
    kernels["new_twin"] = twin
    first = {k: kern.call() for k, kern in kernels.items() if k != "old_again"}
    common = [k for k in first["old"] if k in first["new"]]
    same = all(np.array_equal(first["old"][k], first[t][k]) for k in common
               for t in ("new", "new_twin"))
    best = dict.fromkeys(kernels, float("inf"))
    order = ("old", "new", "default", "new_twin", "old_again", "old_again", "new_twin",
             "default", "new", "old")
    clock = time.process_time if cpu_time else time.perf_counter
    for _ in range(rounds):
        for label in order:
            time.sleep(0.03)
            t0 = clock()
            kernels[label].call()
            best[label] = min(best[label], clock() - t0)
    work = n * old_loop.n_steps
    rate = {k: work / v for k, v in best.items()}
    return {"unit": "candidate-steps/s", "candidates": n, "steps": int(old_loop.n_steps),
            "threads": threads, "revision": revision, "search": bool(search),
            "clock": "process CPU time" if cpu_time else "wall",
            "old": rate["old"], "new": rate["new"], "default": rate["default"],
            "new_over_old": rate["new"] / rate["old"],
            "default_over_old": rate["default"] / rate["old"],
            "cavity_lift_cost": best["default"] / best["new"] - 1.0,
            "old_over_old_again": rate["old"] / rate["old_again"],
            "new_over_new_twin": rate["new"] / rate["new_twin"],
            "same_bits": bool(same), "same_source": sources["old"] == sources["new"], "accumulators_compared": len(common),
            "accumulators_new_only": [k for k in first["new"] if k not in first["old"]],
            "rounds": rounds,
            "load_average_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else None}


def main(argv=None):
    # every kernel compiled in this process: a kernel loaded from numba's on-disk cache
    # ran up to ~6 % slower than the same source compiled here, so a cached side against
    # a compiled one would time that, not the code (numba reads this before its import)
    for var, prefix in (("NUMBA_CACHE_DIR", "numba-"), ("OPTIRIDE_KERNEL_CACHE", "kernels-")):
        os.environ[var] = tempfile.mkdtemp(prefix=f"optiride-revision-{prefix}")
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--revision", default=REVISION, help="the earlier revision (git)")
    ap.add_argument("--rounds", type=int, default=20)
    ap.add_argument("--candidates", type=int, default=512)
    ap.add_argument("--search", action="store_true",
                    help="only the paper problem's search-mode metrics")
    ap.add_argument("--threads", type=int, default=None, help="numba threads (default all)")
    ap.add_argument("--cpu-time", action="store_true",
                    help="time the process's CPU time, not the wall (a loaded machine)")
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args(argv)
    r = run(a.revision, a.rounds, a.candidates, search=a.search, threads=a.threads,
            cpu_time=a.cpu_time)
    if a.json:
        print(json.dumps(r, indent=2))
        return
    print(f"kernel of {r['revision']:<9}           {r['old']:.4g} {r['unit']}\n"
          f"today's, cavity lift off      {r['new']:.4g}  ratio {r['new_over_old']:.3f}  "
          f"same bits: {r['same_bits']} ({r['accumulators_compared']} accumulators), "
          f"same source: {r['same_source']}\n"
          f"today's default (cavity lift) {r['default']:.4g}  ratio "
          f"{r['default_over_old']:.3f}  (cavity lift costs {100 * r['cavity_lift_cost']:.1f} %)\n"
          f"the old kernel against itself: {r['old_over_old_again']:.3f}; today's against "
          f"its second compilation: {r['new_over_new_twin']:.3f}; "
          f"{r['threads']} threads, load {r['load_average_1min']:.1f}")


if __name__ == "__main__":
    main()
