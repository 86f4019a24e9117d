"""The optimisation run: our own ask / evaluate / tell loop with checkpoints and resume.

pymoo's ``minimize`` is not used: the loop here owns termination (by generations or by
wall-clock time), progress, checkpoints and signals::

    algorithm.setup(problem, seed=seed, termination=NoTermination())
    while budget left:
        pop = algorithm.ask()
        algorithm.evaluator.eval(problem, pop, algorithm=algorithm)   # ONE simulator call
        algorithm.tell(infills=pop)

(``ask``, the evaluation and ``tell`` through ``optiride.study.generation``: pymoo's steps on
arrays, the same states.)

After every generation a restore point of the algorithm is kept (``restore``); at every
``checkpoint_every``-th generation at least ``checkpoint_s`` seconds after the last save
its pickled state goes to ``checkpoint.pkl`` (atomically) with front.csv, history.csv
and run.json, so a crash or ``kill -9`` loses at most that much work (the command's
default: every 30 s; an explicit ``--checkpoint-every K`` saves every K generations
whatever the time). Ctrl-C (SIGINT),
SIGTERM and SIGHUP write the state of the last completed generation and return with status
``"interrupted"`` (``run.json``'s ``stopped_by`` names the signal; ``signals``), and a
console that goes away (a closed pipe or terminal) only stops the console output; an exception writes it with status ``"crashed"`` and propagates. Resuming unpickles the algorithm (``checkpoint.read_checkpoint``: an allow-list of what a run holds; population, evaluation counter and
random Generator included) and continues: the front after N generations is
bit-identical whether the run was interrupted, resumed or extended on the way.

Budgets: ``n_gen`` counts generations from the start of the run (resume with a larger
``n_gen`` extends a finished run); ``time_s`` [s] is wall-clock time for this session.
"""

from __future__ import annotations

import dataclasses
import math
import os
import shutil
import tempfile
import time
import uuid
from pathlib import Path

from .checkpoint import (CHECKPOINT_FILE, read_checkpoint, remove_leftovers, snapshot,
                         write_checkpoint)
from .memory import check_memory, n_steps_of
from .lock import RunLock
from .record import ALGORITHMS, check_against_checkpoint, rebuild_record
from .restore import RestorePoint
from .signals import Console, RunStopped, StopSignals
from .stall import stall_reason
from .results import (LOG_FILE, RUN_FILE, estimate_run_bytes, git_revision, history_row,
                      now_iso, read_run_json, tables_text, versions, write_run_json,
                      write_texts)

@dataclasses.dataclass(frozen=True)
class RunSummary:
    """What a session did: folder, status ("finished" or "interrupted"), generations
    completed in total, evaluations, final hypervolume [-], session time [s]."""

    folder: Path
    status: str
    n_gen: int
    n_eval: int
    hypervolume: float
    session_s: float


def make_algorithm(name, pop_size, n_obj=3, sampling=None):
    """A pymoo algorithm by name: nsga2, nsga3 (Das-Dennis directions, as many as fit in
    the population) or smsemoa; ``ValueError`` on an unknown name or pop_size < 4.
    sampling: pymoo's initial sampling (None: its default, uniform random)."""
    if isinstance(pop_size, bool) or not isinstance(pop_size, int) or pop_size < 4:
        raise ValueError(f"population size must be an integer >= 4, got {pop_size!r}")
    from .archive import ArchiveCallback

    extra = {"callback": ArchiveCallback()}   # front.csv: every non-dominated solution found
    if sampling is not None:
        extra["sampling"] = sampling
    if name == "nsga2":
        from pymoo.algorithms.moo.nsga2 import NSGA2

        from . import nsga2_columns    # pymoo's operators, each member read once

        return NSGA2(pop_size=pop_size, **nsga2_columns.operators(), **extra)
    if name == "nsga3":
        from pymoo.algorithms.moo.nsga3 import NSGA3
        from pymoo.util.ref_dirs import get_reference_directions

        p = 1
        while math.comb(p + 1 + n_obj - 1, n_obj - 1) <= pop_size:
            p += 1
        from pymoo.operators.selection.tournament import TournamentSelection

        from .tournament import comp_by_cv_then_random

        ref = get_reference_directions("das-dennis", n_obj, n_partitions=p)
        # pymoo's own tournament draws its ties from fresh entropy (``tournament``)
        return NSGA3(ref_dirs=ref, pop_size=pop_size,
                     selection=TournamentSelection(func_comp=comp_by_cv_then_random),
                     **extra)
    if name == "smsemoa":
        from pymoo.algorithms.moo.sms import SMSEMOA

        return SMSEMOA(pop_size=pop_size, **extra)
    raise ValueError(f"unknown algorithm {name!r}: choose one of {', '.join(ALGORITHMS)}")


class RunLog:
    """Progress lines to a stream and to run.log (rewritten atomically: at every event
    line, and for the generations' progress lines at most every ``PROGRESS_WRITE_S``).

    The stream is a ``signals.Console``: if it breaks (a closed pipe or terminal) the
    run carries on and the lines go to run.log only. A failing run.log write is a real
    disk failure and raises ``OSError``."""

    #: Seconds between run.log rewrites for progress lines alone: the file is rewritten
    #: whole, and once per generation that grew to a tenth of a fast run's time.
    PROGRESS_WRITE_S = 1.0

    def __init__(self, folder, stream=None):
        self.path = Path(folder) / LOG_FILE
        self.console = None if stream is False else Console(stream)
        self.text = self.path.read_text() if self.path.is_file() else ""
        self.written_at = -math.inf

    def __call__(self, line, generation=None, n_gen=None, fields=None):
        """Log ``line``; a progress line (``generation`` given) goes through the stream's
        own ``show`` when it has one (``optiride.study.progress.ProgressStream``), with
        ``fields`` for its live line on a terminal (a string, or a function that makes
        it, called only when the line is shown)."""
        from .checkpoint import atomic_write_text

        self.text += f"{now_iso()} {line}\n"
        # a generation's progress line is not fsync'ed, nor written at once (a kill may
        # cost the progress lines of the last second, a power loss those since the last
        # event line, never more than the checkpoint keeps); the other lines are
        if generation is None or time.monotonic() - self.written_at >= self.PROGRESS_WRITE_S:
            atomic_write_text(self.path, self.text, durable=generation is None)
            self.written_at = time.monotonic()
        if self.console is None:
            return
        stream = self.console.stream
        if generation is not None and self.console.alive and hasattr(stream, "show"):
            try:
                stream.show(line, generation, n_gen, fields)
            except (OSError, ValueError):   # a broken pipe or closed terminal: run.log only
                self.console.alive = False
        else:
            self.console.print(line)


def _is_run_folder(folder):
    return (folder / RUN_FILE).is_file() or (folder / CHECKPOINT_FILE).is_file()


def check_out_dir(out_dir, need_bytes=0):
    """The run folder ``out_dir`` as a Path, checked before any work is done.

    ``ValueError`` (one line) if it exists and is not an empty folder (the hint to
    ``--resume`` only if it is a run), if it lies inside an existing run folder, if it
    cannot be created or written (``check_writable``), or if its disk has fewer than
    ``need_bytes`` free (see ``results.estimate_run_bytes``). Nothing is created.
    """
    if isinstance(out_dir, str) and not out_dir.strip():
        raise ValueError("the run folder name is empty")
    out = Path(out_dir)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        hint = (f" (use --resume {out} to continue the run there)"
                if out.is_dir() and _is_run_folder(out) else "")
        raise ValueError(f"{out}: exists and is not an empty folder; refusing to overwrite"
                         f"{hint}")
    for parent in out.absolute().parents:
        if parent.is_dir() and _is_run_folder(parent):
            raise ValueError(f"{out}: is inside the run folder {parent}; choose a folder "
                             f"outside it")
    check_writable(out, need_bytes)
    return out


def check_searchable(problem):
    """``ValueError`` if every design variable of ``problem`` is fixed (lower bound =
    upper bound): there is nothing for a genetic algorithm to search."""
    import numpy as np

    xl, xu = np.asarray(problem.xl, float), np.asarray(problem.xu, float)
    if xl.size == 0 or np.all(xu <= xl):     # (collapsed bounds are no variables at all)
        n = len(getattr(problem, "gain_names", ())) or xl.size
        raise ValueError(f"nothing to search: every one of the {n} gain bounds is "
                         f"fixed (LO = HI, or off); widen at least one --bound")


def check_writable(folder, need_bytes=0):
    """``ValueError`` unless files can be written in ``folder`` (or, if it does not
    exist yet, created under its nearest existing parent) and its disk has at least
    ``need_bytes`` free. A real probe file is written and removed: permission bits
    alone say nothing for root, read-only mounts or quotas."""
    folder = Path(folder)
    base = folder
    while not base.exists() and base != base.parent:
        base = base.parent
    if not base.is_dir():
        raise ValueError(f"{folder}: cannot create the folder: {base} is a file, not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".optiride-probe-", dir=base)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ValueError(f"{folder}: cannot write in {base} ({exc.strerror or exc})") from None
    free = shutil.disk_usage(base).free
    if free < need_bytes:
        raise ValueError(f"{folder}: only {free / 1e6:.1f} MB free on its disk; the run needs "
                         f"about {need_bytes / 1e6:.1f} MB (free some space or choose --out "
                         f"elsewhere)")


def start(out_dir, problem, algorithm="nsga2", pop_size=40, n_gen=None, time_s=None,
          seed=1, checkpoint_every=5, stream=None, command=None, initial=None,
          stop_when_stalled=None, validation=None, checkpoint_s=0.0):
    """Start a new run of ``problem`` in the new or empty folder ``out_dir``.

    algorithm: name (``ALGORITHMS``); pop_size: population; n_gen: total generations
    and/or time_s [s] wall-clock budget (one is required); seed: the optimiser's seed
    (the wave realisations are fixed by the problem's config); checkpoint_every: K
    generations and checkpoint_s [s] of wall time, both at least, between checkpoints
    (each save computes the new front members' full diagnostics and pickles the state,
    so saving every few generations of a fast run costs a good part of its time);
    stream: where progress goes (None: stdout, False: only run.log); command: the command line, recorded; initial: design vectors
    (k, n_var) that open the first population (``optiride.study.initial``);
    stop_when_stalled: None or {"window", "tol"} (``optiride.study.stall``);
    validation: {"n_seeds", "duration_s"} of the scores on unseen seas computed when the
    run finishes (``optiride.study.validation``; None: 8 x 600 s, n_seeds 0: off).
    Returns a ``RunSummary``.
    """
    from .validation import check_settings
    from pymoo.core.termination import NoTermination

    _check_budget(n_gen, time_s)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if isinstance(checkpoint_every, bool) or not isinstance(checkpoint_every, int) \
            or checkpoint_every < 1:
        raise ValueError(f"checkpoint_every must be an integer >= 1, got {checkpoint_every!r}")
    if isinstance(checkpoint_s, bool) or not isinstance(checkpoint_s, (int, float)) \
            or not math.isfinite(checkpoint_s) or checkpoint_s < 0:
        raise ValueError(f"checkpoint_s must be a number of seconds >= 0, got {checkpoint_s!r}")
    from .initial import SeededSampling
    from .stall import check_rule

    rule = None if stop_when_stalled is None else check_rule(stop_when_stalled)
    validation = check_settings(**(validation or {}))
    algo = make_algorithm(algorithm, pop_size, problem.n_obj,
                          sampling=None if initial is None else SeededSampling(initial))
    check_searchable(problem)
    check_memory(pop_size, len(problem.conditions), _record_steps(problem.config))
    out = check_out_dir(out_dir, estimate_run_bytes(pop_size, n_gen, time_s))
    out.mkdir(parents=True, exist_ok=True)
    algo.setup(problem, seed=seed, termination=NoTermination())
    record = {
        "run_id": uuid.uuid4().hex, "status": "running", "problem": problem.config["problem"], "config": problem.config,
        "algorithm": {"name": algorithm, "pop_size": pop_size, "seed": seed},
        "budget": {"n_gen": n_gen, "time_s": time_s}, "checkpoint_every": checkpoint_every,
        "checkpoint_s": float(checkpoint_s),
        "n_gen": 0, "n_eval": 0, "hypervolume": 0.0, "elapsed_s": 0.0,
        "created": now_iso(), "updated": now_iso(), "finished": None,
        "sessions": [{"started": now_iso(), "command": command, "n_jobs": problem.n_jobs}],
        "versions": versions(), "git_revision": git_revision(),
        "conditions": [dataclasses.asdict(c) for c in problem.conditions],
        "approximations": [], "vessel": problem.vessel.describe(),
        "initial_solutions": 0 if initial is None else int(len(initial)),
        "stop_when_stalled": rule, "validation_settings": validation,
        "files": {"front.csv": "non-dominated solutions", "history.csv": "per generation",
                  "checkpoint.pkl": "resumable state", "run.log": "progress"},
    }
    log = RunLog(out, stream)
    log(f"start {problem.config['problem']} with {algorithm}, pop {pop_size}, seed {seed}, "
        f"budget {_budget_text(n_gen, time_s)}, in {out}")
    from .advice import problem_warnings

    for warning in problem_warnings(problem):     # settings that weaken the scores
        log(f"warning: {warning}")
    approx = list(getattr(problem.simulator, "approximations", ()))
    record["approximations"] = approx
    state = {"algorithm": algo, "history": [], "n_gen": 0, "elapsed_s": 0.0,
             "approximations": approx}
    return _loop(out, problem, state, record, n_gen, time_s,
                 (checkpoint_every, float(checkpoint_s)), log)


def _record_steps(config):
    """Steps of one sea record of a problem config (0 if it does not say)."""
    keys = ("duration_s", "transient_s", "dt_s")
    if not all(isinstance(config.get(k), (int, float)) for k in keys):
        return 0
    return n_steps_of(*(config[k] for k in keys))


def resume(run_dir, n_gen=None, time_s=None, n_jobs=1, stream=None, command=None,
           backend=None, trust_checkpoint=False):
    """Continue (or extend) the run in ``run_dir`` from its checkpoint.

    n_gen: new total generation budget (default: the run's own); time_s [s]: wall-clock
    budget for this session; n_jobs, backend: how to evaluate (``problems.base``);
    trust_checkpoint: load the checkpoint with pickle's full powers (only for a run you
    made: ``checkpoint.read_checkpoint``; by default its safe loader).
    ``ValueError`` if the folder is not a run, its checkpoint
    was made by another problem, or the budget is already spent.
    """
    from optiride.problems import problem_from_config

    folder = Path(run_dir)
    if (folder.is_dir() and not (folder / RUN_FILE).exists()
            and (folder / CHECKPOINT_FILE).is_file()):
        state = read_checkpoint(folder, trust_checkpoint)   # run.json lost: it has it all
        problem = problem_from_config(state["config"], n_jobs=n_jobs)
        record = rebuild_record(state, problem, command)
        rebuilt = True
    else:
        record = read_run_json(folder)
        state = read_checkpoint(folder, trust_checkpoint)
        check_against_checkpoint(record, state, folder)
        problem = problem_from_config(record["config"], n_jobs=n_jobs)
        rebuilt = False
    problem.backend = backend
    _seeded_tournament(state["algorithm"])
    done = state["n_gen"]
    if n_gen is None and time_s is None:
        n_gen = record["budget"].get("n_gen")
        if n_gen is None:
            raise ValueError(f"{folder}: the run had a time budget; give --gens N or --time")
    _check_budget(n_gen, time_s)
    if n_gen is not None and n_gen <= done:
        raise ValueError(f"{folder}: already at {done} generations; give a larger --gens "
                         f"than {done} to extend it")
    algo = state["algorithm"]
    pop_size = getattr(algo, "pop_size", None) or 100
    check_writable(folder, estimate_run_bytes(
        pop_size, None if n_gen is None else n_gen - done, time_s))
    algo.problem = problem
    record.update(status="running", budget={"n_gen": n_gen, "time_s": time_s},
                  n_gen=done, updated=now_iso())
    record["sessions"].append({"started": now_iso(), "command": command, "n_jobs": n_jobs,
                               "from_generation": done})
    log = RunLog(folder, stream)
    if rebuilt:
        log(f"{RUN_FILE} was missing: rebuilt from {CHECKPOINT_FILE} (generation {done}; "
            f"the checkpoint interval set to the default, every {record['checkpoint_s']:g} s)")
    log(f"resume at generation {done}, budget {_budget_text(n_gen, time_s)}")
    return _loop(folder, problem, state, record, n_gen, time_s,
                 (record["checkpoint_every"], float(record.get("checkpoint_s", 0.0))), log)


def _seeded_tournament(algo):
    """An NSGA-III checkpoint made with pymoo's own tournament (which draws its ties
    from fresh entropy, ``tournament``) continues with the seeded one."""
    from pymoo.algorithms.moo import nsga3

    selection = getattr(getattr(algo, "mating", None), "selection", None)
    if getattr(selection, "func_comp", None) is nsga3.comp_by_cv_then_random:
        from .tournament import comp_by_cv_then_random

        selection.func_comp = comp_by_cv_then_random


def _check_budget(n_gen, time_s):
    if n_gen is None and time_s is None:
        raise ValueError("give a budget: a number of generations or a wall-clock time")
    if n_gen is not None and (isinstance(n_gen, bool) or not isinstance(n_gen, int) or n_gen < 1):
        raise ValueError(f"generations must be an integer >= 1, got {n_gen!r}")
    if time_s is not None and not (isinstance(time_s, (int, float)) and math.isfinite(time_s)
                                   and time_s > 0):
        raise ValueError(f"time budget must be a positive number of seconds, got {time_s!r}")


def _budget_text(n_gen, time_s):
    parts = ([f"{n_gen} generations"] if n_gen is not None else []) + \
            ([f"{time_s:.0f} s"] if time_s is not None else [])
    return " or ".join(parts)


def _hms(seconds):
    seconds = max(0, int(round(seconds)))
    return f"{seconds // 3600:d}:{seconds // 60 % 60:02d}:{seconds % 60:02d}"


def _loop(folder, problem, state, record, n_gen, time_s, every, log):
    """Run generations until the budget is spent or a signal arrives; write outputs
    (holding the folder's lock). every: (generations, seconds) that must both have
    passed since the last save before the next periodic one."""
    with RunLock(folder):
        removed = remove_leftovers(folder)
        if removed:
            log(f"removed {len(removed)} temporary file(s) left by an earlier kill: "
                f"{', '.join(removed)}")
        record.pop("validation", None)       # the front is about to change
        return _generations(folder, problem, state, record, n_gen, time_s, every, log,
                            validate=lambda stop: _validate_finished(folder, problem, record,
                                                                     log, stop))


def _validate_finished(folder, problem, record, log, stop):
    """The validation of a run saved "finished": a stop signal (during the final save,
    or now) skips or cuts it, and the run stays finished (``optiride inspect`` adds the
    scores later)."""
    if stop.received:
        log(f"validation skipped ({stop.received[0]} arrived during the final save): the "
            f"run is finished; optiride inspect {folder} adds the validation scores")
        return
    stop.rearm()
    try:
        _validate(folder, problem, record, log)
    except RunStopped as exc:
        with stop.quiet():
            log(f"validation stopped by {exc.signame}: the run is finished and saved; "
                f"optiride inspect {folder} adds the validation scores")
            if "validation" in record:      # scored, not yet in run.json
                write_run_json(folder, record)


def _validate(folder, problem, record, log):
    """Scores on unseen seas of the finished front (``optiride.study.validation``),
    written to front.csv and run.json; a failed write says what the folder holds."""
    from .validation import validate_front

    try:
        if validate_front(folder, problem, record, say=log,
                          backend=getattr(problem, "backend", None)) is not None:
            write_run_json(folder, record)
    except OSError as exc:
        raise OSError(f"{folder}: cannot write the validation scores ({exc.strerror or exc}); "
                      f"the run itself is saved: optiride inspect {folder} adds them") from None


def _generations(folder, problem, state, record, n_gen, time_s, every, log, validate=None):
    """The loop itself (see ``_loop``); ``validate(stop)`` runs once the run is saved
    "finished", still under its ``signals.StopSignals``.

    ``last`` always describes the last completed generation: its numbers and a restore
    point (``restore.RestorePoint``), pickled only when saved, so an interrupt or a crash
    mid-generation saves exactly that generation.
    """
    from . import generation

    algo, history = state["algorithm"], state["history"]
    done, elapsed0 = state["n_gen"], state["elapsed_s"]
    approx = list(state.get("approximations", []))
    t0 = time.monotonic()
    start_gen, last_gen_s = done, 0.0

    # The tables (front.csv, with the front's full diagnostics, and history.csv) and the
    # pickled state are made only when saved, from the live algorithm: moved back to the
    # last completed generation first when a generation was under way (``snap``).
    live = {"at_last": True}

    def capture():
        return {"mark": RestorePoint(algo), "snap": None,
                "n_gen": done, "n_eval": int(algo.evaluator.n_eval),
                "elapsed_s": elapsed0 + time.monotonic() - t0,
                "hypervolume": history[-1]["hypervolume"] if history else 0.0,
                "approximations": list(approx)}

    def snap(last):
        """The pickled state of ``last``'s generation (bytes)."""
        if last["snap"] is None:
            if not live["at_last"]:
                last["mark"].restore()
                live["at_last"] = True
            # (history has a row per completed generation: it grows with ``last``)
            last["snap"] = snapshot(algo, problem.config, history, last["n_gen"],
                                    last["elapsed_s"], record["budget"],
                                    last["approximations"], record["run_id"])
        return last["snap"]

    def tables(last):
        snap(last)                          # the live algorithm is now at ``last``
        return tables_text(problem, algo, history) if algo.is_initialized else {}

    saved = {"n_gen": done if done else None,   # generation of checkpoint.pkl on disk
             "at": time.monotonic()}             # and when it was written
    every_gen, every_s = every

    def save(status, last):
        record.update(status=status, n_gen=last["n_gen"], n_eval=last["n_eval"],
                      hypervolume=last["hypervolume"], updated=now_iso(),
                      elapsed_s=round(last["elapsed_s"], 3),
                      approximations=last["approximations"])
        if status == "finished":
            record["finished"] = now_iso()
        texts = tables(last)
        write_checkpoint(folder, last["snap"])
        saved["n_gen"], saved["at"] = last["n_gen"], time.monotonic()
        write_texts(folder, texts)
        write_run_json(folder, record)

    def write_failed(exc):
        """A write failed (disk full, folder removed): say what the folder still holds.
        Every file is replaced atomically, so none of them is half written."""
        kept = (f"its checkpoint holds generation {saved['n_gen']}: fix the "
                f"cause and --resume {folder}" if saved["n_gen"] is not None else
                "no generation was saved")
        return OSError(f"{folder}: cannot write the run's files ({exc.strerror or exc}); {kept}")

    last = capture()
    status, updating = "finished", False
    with StopSignals() as stop:   # held to the end: a second signal cannot cut the save
        if stop.ignored:
            log(f"{' and '.join(stop.ignored)} ignored as inherited (nohup, &): "
                f"the run goes on without its terminal; kill -TERM stops it cleanly")
        try:
            if done == 0:
                save("running", last)
            while n_gen is None or done < n_gen:
                session = time.monotonic() - t0
                if time_s is not None and done > start_gen and session + last_gen_s > time_s:
                    break
                g0 = time.monotonic()
                live["at_last"] = False
                pop = generation.ask(algo)       # pymoo's ask and evaluator, on arrays
                generation.evaluate(algo, problem, pop)
                with stop.held():   # the update: a restore point cannot undo half of it
                    updating = True
                    generation.tell(algo, pop)
                    for a in getattr(problem, "last_approximations", ()):
                        if a not in approx:
                            approx.append(a)
                    done += 1
                    last_gen_s = time.monotonic() - g0
                    history.append(history_row(problem, algo, done,
                                               elapsed0 + time.monotonic() - t0))
                    last = capture()
                    live["at_last"] = True
                    updating = False
                if done - start_gen == 1:    # steady rate from here: no compile time
                    first_end = time.monotonic()
                log(_progress(history[-1], done - start_gen, time.monotonic() - t0, n_gen,
                              time_s,
                              steady=(done - start_gen - 1, time.monotonic() - first_end)),
                    generation=done, n_gen=n_gen,
                    fields=lambda: _live_fields(history[-1], n_gen, time_s,
                                                time.monotonic() - t0))
                warning = all_diverged_warning(problem, pop, done)
                if warning:
                    log(warning)
                stalled = stall_reason(history, record.get("stop_when_stalled"))
                if stalled:
                    record["stop_reason"] = stalled
                    log(stalled)
                    break
                if done % every_gen == 0 and time.monotonic() - saved["at"] >= every_s:
                    save("running", last)
        except KeyboardInterrupt as exc:
            status = "interrupted"
            cause = exc.signame if isinstance(exc, RunStopped) else "SIGINT (Ctrl-C)"
            record["stopped_by"] = cause
            try:
                log(f"interrupted by {cause}: saving generation {last['n_gen']}; continue "
                    f"with --resume {folder}")
            except OSError as exc2:
                raise write_failed(exc2) from None
        except OSError as exc:           # a write failed: nothing more can be written
            raise write_failed(exc) from None
        except Exception as exc:
            record["error"] = f"{type(exc).__name__}: {exc}"
            try:
                if updating:   # the state is half updated: the files on disk are kept
                    log(f"crashed in the optimiser's update of generation {done + 1} "
                        f"({type(exc).__name__}: {exc}); the run's files hold generation "
                        f"{record['n_gen']}, its last checkpoint")
                    record.update(status="crashed", updated=now_iso())
                    write_run_json(folder, record)
                else:
                    log(f"crashed ({type(exc).__name__}: {exc}); saved generation "
                        f"{last['n_gen']}")
                    save("crashed", last)
            except OSError as exc2:
                raise write_failed(exc2) from exc
            raise
        try:
            with stop.quiet():             # the status is decided: no signal cuts the save
                if status == "finished":
                    record.pop("stopped_by", None)
                save(status, last)
                stop.finished = status == "finished"
                if status == "finished":
                    log(f"finished at generation {last['n_gen']}: outputs in {folder}")
        except OSError as exc:
            raise write_failed(exc) from None
        late = stop.received[1:] if status != "finished" else stop.received
        if late:
            log(f"also received {', '.join(late)} while saving (ignored)")
        if status == "finished" and validate is not None:
            validate(stop)            # still under ``stop``: a signal cannot fail it
    return RunSummary(Path(folder), status, last["n_gen"], last["n_eval"],
                      last["hypervolume"], time.monotonic() - t0)


def all_diverged_warning(problem, pop, generation):
    """A warning line if every candidate of the evaluated population ``pop`` diverged
    in at least one condition (the constraint named ``diverged_frac`` > 0), else None."""
    import numpy as np

    from optiride.objectives import CONSTRAINT_NAMES

    names = tuple(getattr(problem, "constraint_names", CONSTRAINT_NAMES))
    if "diverged_frac" not in names or pop is None or len(pop) == 0:
        return None
    j = names.index("diverged_frac")
    div = np.array([ind.G[j] for ind in pop])       # (each member's G read once)
    if not (div > 0).all():
        return None
    return (f"warning: generation {generation}: every one of the {len(div)} candidates "
            f"diverged (no feasible controller; check the vessel and the gain bounds)")


def _best_text(row):
    """"best <first objective> v  <second> v ...": the front's best of each objective
    (a history row's ``best_obj_*`` entries, named without the ``obj_``)."""
    best = [(k[len("best_obj_"):], v) for k, v in row.items() if k.startswith("best_obj_")]
    if not best:
        return "best none"
    (name, v), rest = best[0], best[1:]
    first = f"{v:7.3f}" if v != "" else "   none"
    return f"best {name} {first}" + "".join(f"  {n} {x:.4g}" for n, x in rest if x != "")


def _live_fields(row, n_gen, time_s, session_s):
    """The live terminal line's fields after the generation (tqdm draws the generation,
    the bar, the elapsed time and the ETA): evaluations, front size, the best of each
    objective, hypervolume; for a wall-clock budget without a generation budget, the
    time left of it."""
    left = (f"  time left {_hms(time_s - session_s)}"
            if n_gen is None and time_s is not None else "")
    return (f"evals {row['n_eval']}  front {row['n_front']}  {_best_text(row)}"
            f"  hv {row['hypervolume']:.5f}{left}")


def _progress(row, gens_this_session, session_s, n_gen, time_s, steady=None):
    """One progress line: generation, evaluations, front size, best of each objective,
    hypervolume, elapsed time over all sessions and the ETA of this session. steady:
    (generations, seconds) since the session's first generation ended, so that the ETA
    leaves out the first generation's compile time (None: the whole session)."""
    eta = float("nan")
    gens, secs = steady if steady is not None else (gens_this_session, session_s)
    if n_gen is not None and gens:
        eta = secs / gens * (n_gen - row["generation"])
    if time_s is not None:
        eta = min(eta, time_s - session_s) if math.isfinite(eta) else time_s - session_s
    return (f"gen {row['generation']:5d}  evals {row['n_eval']:7d}  front {row['n_front']:4d}"
            f"  {_best_text(row)}  hv {row['hypervolume']:.5f}"
            f"  elapsed {_hms(row['elapsed_s'])}  eta {_hms(eta) if math.isfinite(eta) else '?'}")
