"""First-call cost of a layout's kernel: numba's compile of the generated step loop as
optiride runs it (the serial ``step_tasks``, on numba's threads through a function
pointer from the one parallel wrapper of ``optiride.kernel_threads``, shared by every
layout) beside the two forms it replaced, in one process: the same loop under a
``parallel=True`` wrapper generated beside it and calling it directly (numba then
compiles the loop again inside the wrapper's parallel region), and the loop compiled
whole with ``parallel=True``, its ``prange`` over the tasks.

For the ``paper`` and ``grid`` problems, the full-metric kernel and the search mode's
(the problem's objective metrics), in f64: each variant is written to a module of its
own in a fresh temporary folder (so neither numba's on-disk cache nor optiride's is
used), compiled and called once on 100 candidates x 2 s of the problem's first sea
record (``compile_s``: generation excluded, the one call included; the shared wrapper
is compiled once per process and argument types, outside the cache too, and reported
apart as ``threads_wrapper_compile_s``); then all are timed on the problem's full
records for a generation of 100 candidates, rounds interleaved (``run_s``, best of
``--rounds``), and their accumulators compared (``max_abs_diff``: 0 means the same
bits).

    python bench/bench_compile.py [--json] [--rounds 3] [--save PATH]
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


_ARGS = ("gains, P, force_out, force_mid, eta, wvel, head, n_transient, acc_out, "
         "diverged_out, hist")


def _generated_wrapper_source(source):
    """The step loop with a parallel wrapper generated beside it (the form before
    ``optiride.kernel_threads``): ``run_batch`` calls ``step_tasks`` directly."""
    return source + (
        "\n\n@numba.njit(parallel=True, cache=True)\n"
        f"def run_batch({_ARGS}, tasks):\n"
        "    for c in numba.prange(tasks.shape[0]):\n"
        f"        step_tasks({_ARGS}, tasks[c:c + 1])\n")


def _parallel_source(source):
    """The same step loop compiled whole by numba's parallel back-end (no wrapper)."""
    out = source.replace("@numba.njit(nogil=True, cache=True,", "@numba.njit(parallel=True, cache=True,")
    out = out.replace("def step_tasks(", "def run_batch(")
    out = out.replace("for c in range(n_tasks):", "for c in numba.prange(n_tasks):")
    if "prange" not in out or "def run_batch(" not in out:
        raise RuntimeError("the generated source no longer has the expected decorator/loop")
    return out


def _module(source, folder, name):
    path = Path(folder) / f"{name}.py"
    path.write_text(source.replace("cache=True", "cache=False"))
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def _load(source, folder, name):
    return _module(source, folder, name).run_batch


class _Threaded:
    """optiride's form (``optiride.kernel_threads``) with the shared wrapper compiled
    here, outside numba's cache (``wrappers["fn"]``, the time of its first call in
    ``wrappers["compile_s"]``)."""

    def __init__(self, step, wrappers):
        import numba

        from optiride import kernel_threads

        self.step, self.wrappers, self.ptr = step, wrappers, None
        if "fn" not in wrappers:
            wrappers["fn"] = numba.njit(parallel=True)(kernel_threads._over_tasks)  # noqa: SLF001

    def __call__(self, *args):
        import numba

        from optiride import kernel_threads

        if self.ptr is None:
            self.ptr = kernel_threads._StepPointer(  # noqa: SLF001
                self.step, numba.void(*(numba.typeof(a) for a in args)))
        t0 = time.perf_counter()
        self.wrappers["fn"](self.ptr, *args)
        if "compile_s" not in self.wrappers:
            self.wrappers["compile_s"] = time.perf_counter() - t0


def _inputs(stack, n, steps=None):
    """Kernel arguments after the gains and before the task table (params, the five
    open-loop inputs, n_transient, acc, diverged, hist) for ``n`` (padded) candidates on
    ``stack``, or on the first ``steps`` steps of its first record."""
    from optiride.metrics import accumulators

    arrays = list(stack.inputs("f64"))
    n_tr = stack.n_transient
    if steps is not None:
        arrays = [np.ascontiguousarray(arrays[0][:1])] + [
            np.ascontiguousarray(a[:1, :steps]) for a in arrays[1:]]
        n_tr = np.minimum(stack.n_transient[:1], steps // 2)
    n_rec = arrays[1].shape[0]
    acc = np.zeros((n_rec, n, len(accumulators(stack.layout.metrics))))
    div = np.zeros((n_rec, n), dtype=np.bool_)
    return arrays + [n_tr, acc, div, np.zeros((1, 1, 1, 1))]


def _call(fn, gains, inputs, tasks):
    """One kernel call on fresh outputs: (seconds, accumulators)."""
    args = [gains] + list(inputs)
    args[-3] = np.zeros_like(inputs[-3])
    args[-2] = np.zeros_like(inputs[-2])
    t0 = time.perf_counter()
    fn(*args, tasks)
    return time.perf_counter() - t0, args[-3]


def _call_overhead(fns, gains, inputs, calls=2000):
    """Microseconds a kernel call costs with no tasks (Python and numba's dispatch),
    best of 3 batches of ``calls``: optiride's ``ThreadedKernel`` (its cached wrapper)
    against the generated wrapper."""
    from optiride.kernel_threads import ThreadedKernel

    empty = np.zeros((0, 3), dtype=np.int64)
    args = [gains] + list(inputs) + [empty]
    out = {}
    for name, fn in (("threaded", ThreadedKernel(fns["threaded"].step)),
                     ("generated_wrapper", fns["generated_wrapper"])):
        fn(*args)
        best = np.inf
        for _ in range(3):
            t0 = time.perf_counter()
            for _ in range(calls):
                fn(*args)
            best = min(best, (time.perf_counter() - t0) / calls)
        out[name] = round(best * 1e6, 2)
    return out


def measure(problem_name, rounds=3):
    import numba

    from optiride import kernel
    from optiride.problems import make_problem

    kernel._prefer_512_bit_vectors()
    threads = numba.get_num_threads()
    p = make_problem(problem_name, n_jobs=-1, **({"n_seeds": 2} if problem_name == "grid" else {}))
    X = np.random.default_rng(0).uniform(p.xl, p.xu, (100, p.n_var))
    gains_raw = p.space.to_gains(X)
    sets = {"full": p.simulator.loops,
            "search": p.simulator._loops_for(tuple(p.search_metric_names()))}  # noqa: SLF001
    out = {"problem": problem_name, "threads": threads, "kernels": {}}
    wrappers = {}
    with tempfile.TemporaryDirectory() as folder:
        for mode, loops in sets.items():
            stack = loops.stacks[0]
            source = kernel.generate_source(stack.layout, False, kernel.CHUNK, "f64")
            n_pad = int(kernel.chunk_bounds(100, threads)[-1])
            gains = np.zeros((n_pad, gains_raw.shape[1]))
            gains[:100] = gains_raw
            small = _inputs(stack, n_pad, steps=80)
            small_tasks = kernel.task_table(100, 1, threads)
            full = _inputs(stack, n_pad)
            tasks = kernel.task_table(100, stack.n_records, threads)
            row = {}
            fns = {}
            for variant in ("threaded", "generated_wrapper", "whole_parallel"):
                name = f"bench_kernel_{problem_name}_{mode}_{variant}"
                t0 = time.perf_counter()
                if variant == "threaded":
                    fn = _Threaded(_module(source, folder, name).step_tasks, wrappers)
                elif variant == "generated_wrapper":
                    fn = _load(_generated_wrapper_source(source), folder, name)
                else:
                    fn = _load(_parallel_source(source), folder, name)
                _call(fn, gains, small, small_tasks)
                row[variant] = {"compile_s": round(time.perf_counter() - t0, 3)}
                fns[variant] = fn
            runs = {v: [] for v in fns}
            accs = {}
            for _ in range(rounds):
                for v, fn in fns.items():
                    t, acc = _call(fn, gains, full, tasks)
                    runs[v].append(t)
                    accs[v] = acc
            for v in fns:
                row[v]["run_s"] = round(min(runs[v]), 4)
            if "threads_wrapper_compile_s" not in out:   # the first kernel paid it
                out["threads_wrapper_compile_s"] = round(wrappers["compile_s"], 3)
                row["threaded"]["note"] = "compile_s includes the shared wrapper's compile"
            for v in ("generated_wrapper", "whole_parallel"):
                row[f"compile_ratio_{v}"] = round(row[v]["compile_s"]
                                                  / row["threaded"]["compile_s"], 3)
                row[f"run_ratio_{v}"] = round(row[v]["run_s"] / row["threaded"]["run_s"], 3)
            row["max_abs_diff"] = float(max(np.max(np.abs(accs["threaded"] - accs[v]))
                                            for v in ("generated_wrapper", "whole_parallel")))
            row["records"] = int(stack.n_records)
            row["call_overhead_us"] = _call_overhead(fns, gains, full)
            out["kernels"][mode] = row
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--save", metavar="PATH")
    a = ap.parse_args(argv)
    res = {"date_utc": time.strftime("%Y-%m-%dT%H:%M:%S+00:00", time.gmtime()),
           "load_average_1min_start": os.getloadavg()[0],
           "problems": [measure(name, a.rounds) for name in ("paper", "grid")],
           "load_average_1min_end": os.getloadavg()[0]}
    text = json.dumps(res, indent=2)
    if a.save:
        Path(a.save).write_text(text + "\n")
    if a.json:
        print(text)
    else:
        for pr in res["problems"]:
            print(f"{pr['problem']}: shared threads wrapper compiled in "
                  f"{pr['threads_wrapper_compile_s']:.2f} s (once per process)")
            for mode, row in pr["kernels"].items():
                c = {v: row[v]["compile_s"] for v in ("threaded", "generated_wrapper", "whole_parallel")}
                r = {v: row[v]["run_s"] for v in c}
                print(f"{pr['problem']:6s} {mode:6s} compile {c['threaded']:6.2f} s "
                      f"(generated wrapper {c['generated_wrapper']:6.2f} s, "
                      f"{row['compile_ratio_generated_wrapper']:.2f}x; whole loop parallel "
                      f"{c['whole_parallel']:6.2f} s, {row['compile_ratio_whole_parallel']:.2f}x)  "
                      f"run {r['threaded']:.3f} s ({r['generated_wrapper']:.3f}, "
                      f"{r['whole_parallel']:.3f})  max_abs_diff {row['max_abs_diff']:.1e}  "
                      f"call overhead {row['call_overhead_us']['threaded']:.1f} us "
                      f"({row['call_overhead_us']['generated_wrapper']:.1f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
