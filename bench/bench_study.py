"""End-to-end study throughput: the README's commands, timed in this process, beside
the kernel's burst figures and the search mode's speed-up, in one run.

    default   ``optiride run`` (the ``paper`` problem, 1000 generations of 64)
    grid      ``optiride run --problem grid --pop 100 --gens 100 --n-jobs -1``
    grid-f32  the same with ``--precision f32`` (the search in single precision; the
              validation and the front's scores in f64)

Each command runs once per sea setting of ``--settings`` (``optiride.sea_settings``:
the default, and ``--settings legacy``, the settings before the accuracy was measured,
in the same process; ``<case>_legacy_over_default`` is their wall-time ratio), into a
temporary folder, after a short warm-up run of the same problem (so numba's compile or
cache load is not timed): its wall seconds, evaluations/s and generations/s. Then each problem runs again with a wall-clock budget
of ``--sustain`` seconds (default 60, ``--time``) with the README command's population:
the sustained evaluations/s and generations/s, checkpoints and all.

The kernel (``kernel``): candidate-steps/s of the full-metric kernel and of the search
mode's (only the metrics the paper problem's objectives and constraints read), on the
same 1024 candidates drawn in the problem's gain box, one 650 s record of the 40 kn SSN5
sea, all cores; rounds interleaved, the best of each kept; ``search_over_full`` is
their ratio, and ``objectives_max_rel_diff`` the largest relative difference between
the objectives the two give (0: the same bits). In the same rounds, the search mode in
single precision (``precision="f32"``, vectors of 16 lanes): ``f32_over_f64`` is its
rate over the f64 search mode's, and ``f32_objectives_max_rel_diff`` the largest
relative difference of its objectives from f64's.

Lanes (``lanes``): for each population the chunks ``optiride.kernel.chunk_bounds``
makes on this machine's cores: padded lanes (computed and thrown away: the population
is padded to whole vectors of the host's width, ``vector``: 8 doubles with AVX-512, 4
with AVX2; the chunks have run-time widths) over lanes
(``lane_waste``), the chunk widths, and how much more the busiest thread steps than an
even share (``thread_imbalance`` for one record, ``thread_imbalance_18_records`` for
the grid's 18 in one call; numba's prange gives each thread a block of tasks).
``lane_waste_max_16_10000`` is the worst over populations 16..10 000, and
``lane_waste_max_133_10000`` from 133 up (below 133 one 8-lane vector's padding, at
most 7 lanes, is more than 5 %).

Records (``stacking``): the grid problem's 18 sea records (9 conditions x 2
realisations) of a generation of 100 candidates in one kernel call (the tasks of
``optiride.loopset``: each record's chunks, shared by the threads) against one call per
record, on the search-mode loops; ``stacked_over_per_record`` is the ratio of their
best times (rounds interleaved).

Each command's ``phases_s``: the generations, the validation on unseen seas and the
rest (the problem's construction and the final save with the front's diagnostics).

The load average (1 min) is recorded before and after each timing, and each run's CPU
seconds (``cpu_s``, all threads of this process): on a shared machine compare ratios,
and re-measure absolute figures when it is quiet (load under 1 on 2 cores).

The optimiser's own time (``optimiser``): ``optiride run`` on the default problem
(``paper``, ``--optimiser-gens`` generations of 64, no validation) with each phase of
its loop timed, exclusive of the phases it calls (``PHASES``): pymoo's mating, survival,
optimum and evaluator bookkeeping, the kernel (the batch simulator), the objectives'
scoring, the archive, the history row and its hypervolume, the restore point, progress,
the checks, the checkpoints; ms per generation of each (``optimiser_<phase>_ms``) and
``optimiser_outside_kernel_ms``, everything but the kernel. It runs twice, first with
the plain archive update and history row (``optiride.study.archive_reference``) and
pymoo's own NSGA-II operators (before ``optiride.study.nsga2_columns``), then
with the incremental ones, and the two archives (with the history's hypervolume) are
replayed on the offspring the second run recorded, interleaved
(``archive_plain_over_incremental``, and whether they gave the same bits). Each phase
is timed in wall time and in the main thread's CPU time (``cpu_phases_...``,
``time.thread_time``: the kernel's other threads are not in it), which the other work
of a shared machine inflates far less. ``--optimiser-sides current``: the current code
alone. ``--baseline-tree PATH``: instead, the current code beside another revision's
checkout at PATH (its optiride first on the path of a process of its own, timed by
this script), alternating ``--rounds`` times; each run's front.csv and history.csv
digests say whether they gave the same bits (``optimiser_same_bits``).

    python bench/bench_study.py [--json] [--only default|grid|kernel|optimiser]
        [--sustain S] [--optimiser-gens N] [--optimiser-sides both|current]
        [--baseline-tree PATH [--rounds R]] [--save PATH]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

CASES = {
    "default": [],
    "grid": ["--problem", "grid", "--pop", "100", "--gens", "100", "--n-jobs", "-1"],
    "grid-f32": ["--problem", "grid", "--pop", "100", "--gens", "100", "--n-jobs", "-1",
                 "--precision", "f32"],
}
WARM = ["--gens", "1", "--pop", "8", "--duration", "20", "--transient", "5", "--seeds", "1"]
POPULATIONS = (16, 17, 64, 100, 1000, 10000)


def _load():
    return os.getloadavg()[0] if hasattr(os, "getloadavg") else None


def _cpu():
    """CPU seconds (user + system) this process has used, all its threads."""
    t = os.times()
    return t.user + t.system


def lanes(pop, threads=None):
    """How ``pop`` candidates are laid on the kernel's lanes with ``threads`` threads
    (default: all of numba's)."""
    import numba

    from optiride.kernel import chunk_bounds, vector_lanes

    threads = numba.config.NUMBA_NUM_THREADS if threads is None else threads
    b = chunk_bounds(pop, threads)
    widths = np.diff(b)
    lanes_ = int(b[-1])
    per_thread = [int(w.sum()) for w in np.array_split(widths, threads)]   # prange's blocks
    return {"population": pop, "threads": threads, "chunks": len(widths),
            "chunk_widths": sorted({int(w) for w in widths}), "vector": vector_lanes("f64"),
            "lanes": lanes_, "padded_lanes": lanes_ - pop, "lane_waste": (lanes_ - pop) / lanes_,
            "busiest_thread_lanes": max(per_thread),
            "thread_imbalance": max(per_thread) / (lanes_ / threads) - 1.0,
            "thread_imbalance_18_records": _imbalance(pop, threads, 18)}


def _imbalance(pop, threads, records):
    """How much more the busiest thread steps than an even share, for ``pop`` candidates
    on ``records`` sea records in one call (``optiride.kernel.task_table``; numba gives
    each thread a contiguous block of tasks)."""
    from optiride.kernel import task_table

    t = task_table(pop, records, threads)
    per = [int((b[:, 2] - b[:, 1]).sum()) for b in np.array_split(t, threads)]
    return max(per) / (sum(per) / threads) - 1.0


def _run(argv):
    from optiride.cli import main

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["run", *argv, "--quiet"])
    if code != 0:
        raise RuntimeError(f"optiride run {' '.join(argv)} exited {code}: "
                           f"{err.getvalue().strip()[-2000:]}")


def _problem_and_pop(argv):
    problem = argv[argv.index("--problem") + 1] if "--problem" in argv else "paper"
    from optiride.cli import DEFAULT_POP

    pop = int(argv[argv.index("--pop") + 1]) if "--pop" in argv else DEFAULT_POP
    return problem, pop


def bench(name, sustain_s=60.0, settings="default"):
    """The README command ``name`` timed once, then its problem for ``sustain_s``, with
    the sea settings ``settings`` (``optiride.sea_settings``; "default" adds nothing to
    the command)."""
    argv = CASES[name] + ([] if settings == "default" else ["--settings", settings])
    problem, pop = _problem_and_pop(argv)
    with tempfile.TemporaryDirectory() as tmp:
        _run(["--problem", problem, *WARM, "--out", str(Path(tmp) / "warm")])
        load0 = _load()
        t0, c0 = time.perf_counter(), _cpu()
        _run([*argv, "--out", str(Path(tmp) / "run")])
        wall, cpu = time.perf_counter() - t0, _cpu() - c0
        load1 = _load()
        record = json.loads((Path(tmp) / "run" / "run.json").read_text())
        out = {"command": "optiride run " + " ".join(argv), "settings": settings,
               "wall_s": wall, "cpu_s": cpu,
               "evaluations": record["n_eval"], "generations": record["n_gen"],
               "evaluations_per_s": record["n_eval"] / wall,
               "generations_per_s": record["n_gen"] / wall, "population": pop,
               "lane_waste": lanes(pop)["lane_waste"], "load_average_1min_start": load0,
               "load_average_1min_end": load1}
        # where the wall time went: the generations (run.json's elapsed_s, to the last
        # generation), the validation on unseen seas (its own elapsed_s), and the rest
        # (the problem's construction, the final save with the front's diagnostics)
        gens = float(record["elapsed_s"])
        val = float((record.get("validation") or {}).get("elapsed_s", 0.0))
        out["phases_s"] = {"generations": gens, "validation": val,
                           "start_and_final_save": wall - gens - val}
        if sustain_s:
            timed = [a for i, a in enumerate(argv)
                     if a != "--gens" and (i == 0 or argv[i - 1] != "--gens")]
            clock = time.strftime("%H:%M:%S", time.gmtime(round(sustain_s)))
            load0 = _load()
            t0, c0 = time.perf_counter(), _cpu()
            _run([*timed, "--time", clock, "--out", str(Path(tmp) / "sustained")])
            wall, cpu = time.perf_counter() - t0, _cpu() - c0
            rec = json.loads((Path(tmp) / "sustained" / "run.json").read_text())
            out["sustained"] = {"command": "optiride run " + " ".join(timed + ["--time", clock]),
                                "wall_s": wall, "cpu_s": cpu, "evaluations": rec["n_eval"],
                                "generations": rec["n_gen"],
                                "evaluations_per_s": rec["n_eval"] / wall,
                                "generations_per_s": rec["n_gen"] / wall,
                                "load_average_1min_start": load0,
                                "load_average_1min_end": _load()}
    return out


def kernel_modes(rounds=4, n=1024):
    """Full-metric against search-mode kernel, side by side (see the module doc)."""
    from optiride.problems import make_problem

    # one 650 s record at dt 0.025 s, the sea as before the settings could be chosen
    problem = make_problem("paper", n_seeds=1, n_jobs=-1, dt_s=0.025, transient_s=50.0,
                           duration_s=600.0, sea_period="simulation")
    sim = problem.simulator
    names = problem.search_metric_names()
    rng = np.random.default_rng(0)
    X = rng.uniform(problem.xl, problem.xu, size=(n, problem.n_var))
    gains = problem.space.to_gains(X)
    kwargs = {"full": {}, "search": {"metrics": names},
              "search_f32": {"metrics": names, "precision": "f32"}}
    FG = {}
    for label, kw in kwargs.items():
        F, G, _ = problem.score(sim.run(gains, n_jobs=-1, **kw))
        FG[label] = np.concatenate([F, G], axis=1)
    scale = np.maximum(np.abs(FG["full"]), 1e-300)
    rel = float(np.max(np.abs(FG["full"] - FG["search"]) / scale))
    F_full = FG["full"][:, :problem.n_obj]
    rel32 = float(np.max(np.abs(FG["search_f32"][:, :problem.n_obj] - F_full)
                         / np.maximum(np.abs(F_full), 1e-300)))
    best = dict.fromkeys(kwargs, float("inf"))
    load0 = _load()
    # the two f64 modes in rounds of their own, then f32 against the f64 search mode
    for order in (("full", "search", "search", "full"),
                  ("search", "search_f32", "search_f32", "search")):
        for _ in range(rounds):
            for label in order:
                time.sleep(0.05)
                t0 = time.perf_counter()
                sim.run(gains, n_jobs=-1, **kwargs[label])
                best[label] = min(best[label], time.perf_counter() - t0)
    steps = sim.loops[0].n_steps
    rate = {k: n * steps / v for k, v in best.items()}
    return {"unit": "candidate-steps/s", "candidates": n, "steps": steps,
            "full_candidate_steps_per_s": rate["full"],
            "search_candidate_steps_per_s": rate["search"],
            "search_over_full": rate["search"] / rate["full"],
            "search_f32_candidate_steps_per_s": rate["search_f32"],
            "f32_over_f64": rate["search_f32"] / rate["search"],
            "search_metrics": list(names), "objectives_max_rel_diff": rel,
            "f32_objectives_max_rel_diff": rel32,
            "rounds": rounds, "load_average_1min_start": load0,
            "load_average_1min_end": _load()}


def stacking(rounds=4, n=100):
    """One kernel call over a generation's 18 sea records of the grid problem (the
    stacked tasks of ``optiride.loopset``) against one call per record, side by side, on
    the grid's search-mode loops (see the module doc): seconds of each (best of
    ``rounds``), ``stacked_over_per_record`` their ratio, and the accumulators' largest
    difference (0: the same bits)."""
    from optiride.loopset import single_stack
    from optiride.problems import make_problem
    from optiride.simulate import numba_threads, run_kernel, run_stack

    problem = make_problem("grid", n_seeds=2, n_jobs=-1)
    loops = problem.simulator._loops_for(problem.search_metric_names())
    rng = np.random.default_rng(0)
    gains = problem.space.to_gains(rng.uniform(problem.xl, problem.xu, size=(n, problem.n_var)))
    singles = [single_stack(lp) for lp in loops]
    best = {"per_record": float("inf"), "stacked": float("inf")}
    load0 = _load()
    with numba_threads(-1):
        per = np.stack([run_kernel(lp, gains)[0] for lp in loops])
        stacked = run_stack(loops.stacks[0], gains)[0]
        for _ in range(rounds):
            for label in ("per_record", "stacked", "stacked", "per_record"):
                time.sleep(0.05)
                t0 = time.perf_counter()
                if label == "stacked":
                    run_stack(loops.stacks[0], gains)
                else:
                    for st in singles:
                        run_stack(st, gains)
                best[label] = min(best[label], time.perf_counter() - t0)
    steps = loops[0].n_steps
    return {"candidates": n, "records": len(loops), "steps": steps,
            "per_record_s": best["per_record"], "stacked_s": best["stacked"],
            "stacked_over_per_record": best["per_record"] / best["stacked"],
            "stacked_candidate_steps_per_s": n * len(loops) * steps / best["stacked"],
            "accumulators_max_abs_diff": float(np.max(np.abs(per - stacked))),
            "rounds": rounds, "load_average_1min_start": load0,
            "load_average_1min_end": _load()}


# -- the optimiser's own time ------------------------------------------------------------

#: (owner's import path, attribute, phase) timed in the study loop, exclusive of the
#: phases they call: ask is pymoo's mating (selection, crossover, mutation, duplicate
#: elimination), ``_advance`` its survival, ``_set_optimum`` its optimum, ``notify`` the
#: archive; the problem's ``simulate`` is the kernel (the batch simulator), ``score`` the
#: objectives; the rest of pymoo's evaluator and ``tell`` is their bookkeeping.
PHASES = (
    ("pymoo.core.algorithm:Algorithm", "ask", "mating"),
    ("optiride.study.generation", "ask", "mating"),
    ("optiride.study.generation", "evaluate", "evaluator_bookkeeping"),
    ("optiride.study.generation", "tell", "tell_bookkeeping"),
    ("optiride.study.generation", "_set_optimum", "set_optimum"),
    ("pymoo.core.algorithm:Algorithm", "tell", "tell_bookkeeping"),
    ("pymoo.algorithms.base.genetic:GeneticAlgorithm", "_advance", "survival"),
    ("pymoo.core.algorithm:Algorithm", "_set_optimum", "set_optimum"),
    ("pymoo.algorithms.moo.nsga2:NSGA2", "_set_optimum", "set_optimum"),
    ("pymoo.core.evaluator:Evaluator", "eval", "evaluator_bookkeeping"),
    ("optiride.problems.base:RideControlProblem", "simulate", "kernel"),
    ("optiride.problems.base:RideControlProblem", "score", "scoring"),
    ("optiride.study.archive:ArchiveCallback", "notify", "archive"),
    ("optiride.study.archive_reference:ReferenceArchiveCallback", "notify", "archive"),
    ("optiride.study.run", "history_row", "history"),
    ("optiride.study.results", "hypervolume", "hypervolume"),
    ("optiride.study.run", "RestorePoint", "restore_point"),
    ("optiride.study.run:RunLog", "__call__", "progress"),
    ("optiride.study.run", "_progress", "progress"),
    ("optiride.study.run", "_live_fields", "progress"),
    ("optiride.study.run", "all_diverged_warning", "checks"),
    ("optiride.study.run", "stall_reason", "checks"),
    ("optiride.study.run", "snapshot", "checkpoint"),
    ("optiride.study.run", "tables_text", "checkpoint"),
    ("optiride.study.run", "write_checkpoint", "checkpoint"),
    ("optiride.study.run", "write_texts", "checkpoint"),
    ("optiride.study.run", "write_run_json", "checkpoint"),
    ("optiride.study.run", "_generations", "loop"),
)


@contextlib.contextmanager
def _phase_timers(seconds, cpu=None):
    """Time ``PHASES`` into ``seconds`` {phase: s} (wall clock) and ``cpu`` {phase: s}
    (the CPU time of the calling thread, ``time.thread_time``: what the loop's own
    work costs whatever else the machine runs; the kernel's other threads are not in
    it), each exclusive of the phases it calls (a stack of open phases); the
    originals are put back on exit. Yields ``timed(fn, phase)``, which times more
    functions the same way."""
    import importlib

    stack, undo = [], []
    cpu = {} if cpu is None else cpu

    def timed(fn, phase):
        def wrapper(*args, **kwargs):
            stack.append(phase)
            t0, c0 = time.perf_counter(), time.thread_time()
            try:
                return fn(*args, **kwargs)
            finally:
                dt, dc = time.perf_counter() - t0, time.thread_time() - c0
                stack.pop()
                seconds[phase] = seconds.get(phase, 0.0) + dt
                cpu[phase] = cpu.get(phase, 0.0) + dc
                if stack:
                    seconds[stack[-1]] = seconds.get(stack[-1], 0.0) - dt
                    cpu[stack[-1]] = cpu.get(stack[-1], 0.0) - dc
        return wrapper

    for where, name, phase in PHASES:
        module, _, cls = where.partition(":")
        try:
            owner = importlib.import_module(module)
        except ImportError:               # (a revision without that module)
            continue
        owner = getattr(owner, cls) if cls else owner
        if name not in vars(owner):
            continue                      # inherited: timed where it is defined
        undo.append((owner, name, vars(owner)[name]))
        setattr(owner, name, timed(getattr(owner, name), phase))
    try:
        yield timed
    finally:
        for owner, name, fn in reversed(undo):
            setattr(owner, name, fn)


@contextlib.contextmanager
def _plain_bookkeeping():
    """The run with the plain archive update and history row
    (``optiride.study.archive_reference``: the code before the incremental archive and
    the cached hypervolume) and pymoo's own NSGA-II operators (before
    ``optiride.study.nsga2_columns``)."""
    from optiride.study import archive, archive_reference, generation, nsga2_columns, run

    saved = (archive.ArchiveCallback, run.history_row, nsga2_columns.operators,
             generation.ask, generation.evaluate, generation.tell)
    archive.ArchiveCallback = archive_reference.ReferenceArchiveCallback
    run.history_row = archive_reference.reference_history_row
    nsga2_columns.operators = dict                  # NSGA2's own operators
    generation.ask = lambda algo: algo.ask()        # pymoo's ask and evaluator
    generation.evaluate = lambda algo, problem, pop: algo.evaluator.eval(
        problem, pop, algorithm=algo)
    generation.tell = lambda algo, pop: algo.tell(infills=pop)
    try:
        yield
    finally:
        (archive.ArchiveCallback, run.history_row, nsga2_columns.operators,
         generation.ask, generation.evaluate, generation.tell) = saved


def _recording_offspring(notify, copy):
    """``ArchiveCallback.notify`` that first hands each generation's evaluated offspring
    to ``copy``."""
    def recording(self, algorithm):
        off = getattr(algorithm, "off", None)
        if off is not None and len(off):
            copy(off)
        return notify(self, algorithm)

    return recording


def optimiser_phases(n_gen=1000, pop=64, plain=False, record=None):
    """``optiride run`` on the default ``paper`` problem (``n_gen`` generations of
    ``pop``, no validation) with every phase of its loop timed: ms per generation of
    each, ``kernel`` the simulator's, ``outside_kernel`` the loop's time less the
    kernel's. ``plain``: with the plain archive and history row. ``record``: a list
    that receives each generation's offspring (X, F, G)."""
    from optiride.study.archive import ArchiveCallback

    seconds, cpu = {}, {}

    def copy(off):                  # timed as "recording", left out of the totals
        record.append(tuple(np.array(a) for a in off.get("X", "F", "G")))

    with tempfile.TemporaryDirectory() as tmp:
        _run(["--problem", "paper", *WARM, "--out", str(Path(tmp) / "warm")])
        plain_ctx = _plain_bookkeeping() if plain else contextlib.nullcontext()
        load0 = _load()
        with plain_ctx, _phase_timers(seconds, cpu) as timed:
            notify = ArchiveCallback.notify
            if record is not None:
                ArchiveCallback.notify = _recording_offspring(notify, timed(copy, "recording"))
            try:
                t0 = time.perf_counter()
                _run(["--gens", str(n_gen), "--pop", str(pop), "--validation-seeds", "0",
                      "--out", str(Path(tmp) / "run")])
                wall = time.perf_counter() - t0
            finally:
                ArchiveCallback.notify = notify
        digests = _digests(Path(tmp) / "run")
    import optiride

    out = {"generations": n_gen, "population": pop, "plain_bookkeeping": plain,
           "wall_s": wall, "optiride_source": str(Path(optiride.__file__).parent),
           **digests}
    for label, acc in (("", seconds), ("cpu_", cpu)):
        acc.pop("recording", None)
        ms = {k: 1e3 * v / n_gen for k, v in sorted(acc.items())}
        loop = ms.pop("loop")           # what the loop itself did between the phases
        total = loop + sum(ms.values())
        ms["loop_other"] = loop
        out[f"{label}phases_ms_per_generation"] = ms
        if label:                       # (the kernel's main-thread share: not its cost)
            out["cpu_outside_kernel_ms_per_generation"] = total - ms.get("kernel", 0.0)
        else:
            out.update(generation_ms=total, kernel_ms_per_generation=ms.get("kernel", 0.0),
                       outside_kernel_ms_per_generation=total - ms.get("kernel", 0.0))
    out.update(load_average_1min_start=load0, load_average_1min_end=_load())
    return out


def archive_replay(offspring, pop=64, rounds=3):
    """The plain and the incremental archive with the history's summary (front size,
    best values, hypervolume) on the same recorded offspring, side by side: ms per
    generation of each (best of ``rounds``, the two interleaved), their ratio, whether
    every generation's archive and hypervolume were the same bits, in how many
    generations the archive changed and when it first reached its largest size."""
    from types import SimpleNamespace

    from pymoo.core.population import Population

    from optiride.study.archive import ArchiveCallback, archive_objectives
    from optiride.study.archive_reference import (ReferenceArchiveCallback,
                                                  reference_hypervolume)
    from optiride.study.results import _archive_summary

    reference = (1.0,) * offspring[0][1].shape[1]
    pops = [Population.new("X", X, "F", F, "G", G) for X, F, G in offspring]

    def plain(cb, algo):
        cb.notify(algo)
        Ff = archive_objectives(algo)
        Fs = Ff[np.lexsort(Ff.T[::-1])]
        return len(Fs), [float(v) for v in Fs.min(axis=0)], \
            reference_hypervolume(Ff, reference)

    def incremental(cb, algo):
        cb.notify(algo)
        return _archive_summary(algo, reference)

    sides = {"plain": (ReferenceArchiveCallback, plain),
             "incremental": (ArchiveCallback, incremental)}
    best = dict.fromkeys(sides, float("inf"))
    outputs = {}
    load0 = _load()
    for _ in range(rounds):
        for name in ("plain", "incremental", "incremental", "plain"):
            cls, step = sides[name]
            cb = cls()
            algo = SimpleNamespace(off=None, pop_size=pop, callback=cb)
            out = []
            t0 = time.perf_counter()
            for p in pops:
                algo.off = p
                out.append(step(cb, algo))
                out.append(archive_objectives(algo))
            best[name] = min(best[name], time.perf_counter() - t0)
            outputs[name] = out
    sizes = [len(a) for a in outputs["incremental"][1::2]]
    changed = sum(a is not b for a, b in zip(outputs["incremental"][1::2],
                                             [None] + outputs["incremental"][1::2][:-1]))
    same = all((a == b) if not isinstance(a, np.ndarray) else
               (a.shape == b.shape and bool(np.all(a == b)))
               for a, b in zip(outputs["plain"], outputs["incremental"]))
    n = len(pops)
    return {"generations": n, "population": pop, "rounds": rounds,
            "plain_ms_per_generation": 1e3 * best["plain"] / n,
            "incremental_ms_per_generation": 1e3 * best["incremental"] / n,
            "plain_over_incremental": best["plain"] / best["incremental"],
            "archive_final_size": int(len(outputs["plain"][-1])),
            "archive_changed_generations": int(changed),
            "archive_cap_reached_at_generation": next(
                (g + 1 for g, k in enumerate(sizes) if k >= max(sizes)), None),
            "same_bits": bool(same),
            "load_average_1min_start": load0, "load_average_1min_end": _load()}


def _digests(folder):
    """sha256 of a run's front.csv and of its history.csv without the wall-clock
    column (``elapsed_s``), which no two runs share."""
    import csv
    import hashlib

    rows = list(csv.reader(io.StringIO((folder / "history.csv").read_text())))
    j = rows[0].index("elapsed_s")
    history = "\n".join(",".join(r[:j] + r[j + 1:]) for r in rows)
    return {"front_sha256": hashlib.sha256((folder / "front.csv").read_bytes()).hexdigest(),
            "history_sha256": hashlib.sha256(history.encode()).hexdigest()}


def _phases_of_tree(tree, n_gen, pop):
    """``optimiser_phases`` of the optiride in the source tree ``tree`` (another
    revision: a ``git worktree``), timed by this script's phase timers in a process of
    its own with ``tree`` first on its path (phases the other revision lacks are
    not timed; their time stays in the phase that calls them)."""
    import subprocess
    import sys

    env = dict(os.environ, PYTHONPATH=str(Path(tree).resolve()))
    done = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--only", "optimiser",
                           "--optimiser-sides", "current", "--optimiser-gens", str(n_gen),
                           "--json"], env=env, capture_output=True, text=True, check=True)
    r = json.loads(done.stdout)["optimiser"]["incremental"]
    if not r["optiride_source"].startswith(str(Path(tree).resolve())):
        raise RuntimeError(f"the baseline ran {r['optiride_source']}, not {tree}")
    return r


def optimiser_against(tree, n_gen=1000, pop=64, rounds=2):
    """This revision's optimiser phases beside those of the source tree ``tree``,
    alternating (baseline, current) ``rounds`` times at the same load: each round's
    figures, the best (smallest outside-the-kernel time) of each side, their ratio,
    and whether every run wrote the same front.csv and history.csv."""
    from optiride.provenance import git_revision

    runs = {"baseline": [], "current": []}
    for _ in range(rounds):
        runs["baseline"].append(_phases_of_tree(tree, n_gen, pop))
        runs["current"].append(optimiser_phases(n_gen, pop))
    best = {k: min(v, key=lambda r: r["outside_kernel_ms_per_generation"])
            for k, v in runs.items()}
    every = runs["baseline"] + runs["current"]
    return {"baseline_tree": str(tree), "baseline_revision": _tree_revision(tree),
            "current_revision": git_revision(), "rounds": rounds, "runs": runs,
            "baseline_outside_kernel_ms": best["baseline"]["outside_kernel_ms_per_generation"],
            "current_outside_kernel_ms": best["current"]["outside_kernel_ms_per_generation"],
            "baseline_outside_kernel_cpu_ms":
                min(r["cpu_outside_kernel_ms_per_generation"] for r in runs["baseline"]),
            "current_outside_kernel_cpu_ms":
                min(r["cpu_outside_kernel_ms_per_generation"] for r in runs["current"]),
            "baseline_over_current": best["baseline"]["outside_kernel_ms_per_generation"]
            / best["current"]["outside_kernel_ms_per_generation"],
            "same_bits": len({(r["front_sha256"], r["history_sha256"]) for r in every}) == 1}


def _tree_revision(tree):
    import subprocess

    try:
        return subprocess.run(["git", "-C", str(tree), "rev-parse", "HEAD"], check=True,
                              capture_output=True, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def optimiser(n_gen=1000, pop=64):
    """The optimiser's own time (module doc): the loop's phases with the plain and with
    the incremental archive and history, one run each in this process, and the two
    archives replayed on the offspring the second run recorded."""
    plain = optimiser_phases(n_gen, pop, plain=True)
    offspring = []
    new = optimiser_phases(n_gen, pop, record=offspring)
    replay = archive_replay(offspring, pop)
    return {"plain": plain, "incremental": new, "archive_replay": replay,
            "outside_kernel_plain_over_incremental":
                plain["outside_kernel_ms_per_generation"]
                / new["outside_kernel_ms_per_generation"]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--only", choices=sorted(CASES) + ["kernel", "optimiser"])
    ap.add_argument("--optimiser-gens", type=int, default=1000, metavar="N",
                    help="generations of the optimiser's timed runs (default 1000)")
    ap.add_argument("--optimiser-sides", choices=("both", "current"), default="both",
                    help="the optimiser's runs: the plain and the current code with the "
                         "archive replay (both), or the current code alone")
    ap.add_argument("--baseline-tree", metavar="PATH",
                    help="the optimiser's runs: this code's beside those of the source "
                         "tree PATH (another revision's checkout), alternating (in place "
                         "of the plain side and the archive replay)")
    ap.add_argument("--rounds", type=int, default=2, metavar="R",
                    help="rounds of the --baseline-tree comparison (default 2)")
    ap.add_argument("--sustain", type=float, default=60.0, metavar="S",
                    help="seconds of the sustained runs (0: none)")
    ap.add_argument("--save", metavar="PATH")
    ap.add_argument("--settings", nargs="+", default=["default", "legacy"],
                    help="the sea settings each command runs with, in this order "
                         "(optiride.sea_settings; default: default and legacy, side by side)")
    a = ap.parse_args(argv)
    import numba

    from optiride.provenance import git_revision, now_iso, versions

    result = {"date_utc": now_iso(), "git_revision": git_revision(), "versions": versions(),
              "cores": os.cpu_count(), "numba_threads": numba.config.NUMBA_NUM_THREADS,
              "load_average_1min_start": _load()}
    if a.only in (None, "kernel"):
        result["kernel"] = kernel_modes()
        result["search_over_full"] = result["kernel"]["search_over_full"]
        result["f32_over_f64"] = result["kernel"]["f32_over_f64"]
        result["stacking"] = stacking()
        result["stacked_over_per_record"] = result["stacking"]["stacked_over_per_record"]
    result["lanes"] = [lanes(p) for p in POPULATIONS]
    result["lane_waste_pop100"] = lanes(100)["lane_waste"]
    result["lane_waste_max_16_10000"] = max(lanes(p)["lane_waste"] for p in range(16, 10001))
    result["lane_waste_max_133_10000"] = max(lanes(p)["lane_waste"] for p in range(133, 10001))
    if a.only in (None, "optimiser") and a.optimiser_sides == "current":
        opt = result["optimiser"] = {"incremental": optimiser_phases(a.optimiser_gens)}
    elif a.only in (None, "optimiser") and a.baseline_tree:
        against = result["optimiser_against_baseline"] = optimiser_against(
            a.baseline_tree, a.optimiser_gens, rounds=a.rounds)
        for key in ("baseline_outside_kernel_ms", "current_outside_kernel_ms",
                    "baseline_outside_kernel_cpu_ms", "current_outside_kernel_cpu_ms",
                    "baseline_over_current", "same_bits"):
            result[f"optimiser_{key}"] = against[key]
    elif a.only in (None, "optimiser"):
        opt = result["optimiser"] = optimiser(a.optimiser_gens)
        new = opt["incremental"]
        for phase, ms in new["phases_ms_per_generation"].items():
            result[f"optimiser_{phase}_ms"] = ms
        result["optimiser_outside_kernel_ms"] = new["outside_kernel_ms_per_generation"]
        result["optimiser_outside_kernel_plain_ms"] = \
            opt["plain"]["outside_kernel_ms_per_generation"]
        result["optimiser_outside_kernel_cpu_ms"] = new["cpu_outside_kernel_ms_per_generation"]
        result["optimiser_outside_kernel_plain_cpu_ms"] = \
            opt["plain"]["cpu_outside_kernel_ms_per_generation"]
        result["archive_plain_over_incremental"] = \
            opt["archive_replay"]["plain_over_incremental"]
    names = [a.only] if a.only in CASES else ([] if a.only in ("kernel", "optimiser")
                                              else list(CASES))
    result["cases"] = {}
    for n in names:
        for settings in a.settings:
            key = n if settings == "default" else f"{n}@{settings}"
            result["cases"][key] = bench(n, a.sustain, settings)
        if "default" in a.settings and "legacy" in a.settings:
            result[f"{n}_legacy_over_default"] = (result["cases"][f"{n}@legacy"]["wall_s"]
                                                  / result["cases"][n]["wall_s"])
    result["load_average_1min_end"] = _load()
    text = json.dumps(result, indent=2)
    if a.save:
        Path(a.save).write_text(text + "\n")
    if a.json:
        print(text)
        return
    if "kernel" in result:
        k = result["kernel"]
        print(f"kernel   full {k['full_candidate_steps_per_s']:.3g}  search "
              f"{k['search_candidate_steps_per_s']:.3g} {k['unit']}  search_over_full "
              f"{k['search_over_full']:.3f}  objectives max rel diff "
              f"{k['objectives_max_rel_diff']:.1e}")
        print(f"{'':8s} search f32 {k['search_f32_candidate_steps_per_s']:.3g}  f32_over_f64 "
              f"{k['f32_over_f64']:.3f}  objectives max rel diff from f64 "
              f"{k['f32_objectives_max_rel_diff']:.1e}")
    if "stacking" in result:
        st = result["stacking"]
        print(f"records  {st['records']} records x {st['candidates']} candidates: one call "
              f"{st['stacked_s']:.3f} s, one per record {st['per_record_s']:.3f} s, "
              f"stacked_over_per_record {st['stacked_over_per_record']:.3f}")
    print(f"lanes    lane_waste_pop100 {result['lane_waste_pop100']:.3f}  max over 16..10000 "
          f"{result['lane_waste_max_16_10000']:.3f}, over 133..10000 "
          f"{result['lane_waste_max_133_10000']:.3f}")
    if "optimiser" in result:
        opt = result["optimiser"]
        for side in [k for k in ("plain", "incremental") if k in opt]:
            r = opt[side]
            ph = "  ".join(f"{k} {v:.2f}" for k, v in r["phases_ms_per_generation"].items())
            print(f"optimiser ({side} archive and history), {r['generations']} generations of "
                  f"{r['population']}: outside the kernel "
                  f"{r['outside_kernel_ms_per_generation']:.2f} ms a generation "
                  f"({r['cpu_outside_kernel_ms_per_generation']:.2f} ms of CPU; kernel "
                  f"{r['kernel_ms_per_generation']:.2f}), load "
                  f"{r['load_average_1min_start']:.1f} -> {r['load_average_1min_end']:.1f}")
            print(f"{'':8s} ms a generation: {ph}")
        rp = opt.get("archive_replay")
        if rp:
            print(f"{'':8s} archive and hypervolume replayed on the same offspring: plain "
                  f"{rp['plain_ms_per_generation']:.3f}, incremental "
                  f"{rp['incremental_ms_per_generation']:.3f} ms a generation, ratio "
                  f"{rp['plain_over_incremental']:.2f}, same bits {rp['same_bits']}")
    if "optimiser_against_baseline" in result:
        ag = result["optimiser_against_baseline"]
        for side in ("baseline", "current"):
            for r in ag["runs"][side]:
                print(f"optimiser ({side}, {r['optiride_source']}): outside the kernel "
                      f"{r['outside_kernel_ms_per_generation']:.2f} ms a generation "
                      f"({r['cpu_outside_kernel_ms_per_generation']:.2f} ms of CPU), load "
                      f"{r['load_average_1min_start']:.1f} -> {r['load_average_1min_end']:.1f}")
        print(f"{'':8s} baseline_over_current {ag['baseline_over_current']:.2f}, same bits "
              f"{ag['same_bits']}")
    for n, r in result["cases"].items():
        print(f"{n:8s} {r['wall_s']:7.1f} s ({r['cpu_s']:.0f} CPU s)  "
              f"{r['evaluations_per_s']:7.1f} evaluations/s  "
              f"{r['generations_per_s']:6.2f} generations/s  "
              f"load {r['load_average_1min_start']:.1f} -> {r['load_average_1min_end']:.1f}")
        ph = r["phases_s"]
        print(f"{'':8s} generations {ph['generations']:.1f} s, validation "
              f"{ph['validation']:.1f} s, start and final save {ph['start_and_final_save']:.1f} s")
        s = r.get("sustained")
        if s:
            print(f"{'':8s} sustained {s['wall_s']:.0f} s: {s['evaluations_per_s']:7.1f} "
                  f"evaluations/s  {s['generations_per_s']:6.2f} generations/s  "
                  f"load {s['load_average_1min_start']:.1f} -> {s['load_average_1min_end']:.1f}")


if __name__ == "__main__":
    main()
