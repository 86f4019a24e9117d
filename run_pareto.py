#!/usr/bin/env python
"""Pareto optimisation of the fast ferry's ride-control gains (T-foil and flaps PIDs).

    python run_pareto.py [--problem paper|grid] [--algorithm nsga2|nsga3|smsemoa]
                         [--pop N] [--gens N | --time HH:MM:SS] [--seed S] [--out DIR]
                         [--checkpoint-every K] [--n-jobs J] [problem settings...]
    python run_pareto.py --resume DIR [--gens N | --time HH:MM:SS]
    python run_pareto.py inspect DIR [--solution knee|min-msi|asf]
    python run_pareto.py export DIR --pick knee|min-msi|asf [--weights W1,W2,W3]
                         [--max-effort X] [--format json|csv|toml] [-o FILE]
                         [--sample-rate-hz F]

With no arguments: the ``paper`` problem (40 kn, SSN5, head seas, 2 wave realisations of
600 s at the simulator's dt 0.025 s), 400 generations of 64: about a minute on two
cores (measured: 47 s wall, 32 s CPU, on 2 cores shared with other work), written to
runs/paper-<time>/; the last line says which files it wrote where. --gens counts generations
from the start of the run (so --resume DIR --gens N extends a finished run to N).
Errors end with one line on stderr and exit status 2; a run is never overwritten.
"""

from __future__ import annotations

import argparse
import datetime
import math
import sys
from pathlib import Path

DEFAULT_POP = 64
DEFAULT_GENS = 400  # about a minute on 2 cores at dt 0.025 s (measured, see above)


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, no usage block
        raise ValueError(message)


def _duration(text):
    """HH:MM:SS, MM:SS or seconds -> seconds."""
    try:
        parts = [float(p) for p in text.split(":")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"time {text!r}: use HH:MM:SS") from None
    if not 1 <= len(parts) <= 3 or any(not math.isfinite(p) or p < 0 for p in parts):
        raise argparse.ArgumentTypeError(f"time {text!r}: use HH:MM:SS")
    seconds = sum(p * 60 ** k for k, p in enumerate(reversed(parts)))
    if seconds <= 0:
        raise argparse.ArgumentTypeError(f"time {text!r}: must be positive")
    return seconds


def _bound(text):
    """NAME=LO,HI -> (name, (lo, hi))."""
    try:
        name, rng = text.split("=")
        lo, hi = (float(v) for v in rng.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"bound {text!r}: use NAME=LO,HI") from None
    return name.strip(), (lo, hi)


def _weights(text):
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"weights {text!r}: use W1,W2,W3") from None


def run_parser():
    p = _Parser(prog="run_pareto.py", description=__doc__.split("\n\n")[0])
    p.add_argument("--resume", metavar="DIR", help="continue or extend the run in DIR")
    p.add_argument("--problem", default="paper", help="paper (default) or grid")
    p.add_argument("--algorithm", default="nsga2", help="nsga2 (default), nsga3, smsemoa")
    p.add_argument("--pop", type=int, default=DEFAULT_POP, help="population size")
    budget = p.add_mutually_exclusive_group()
    budget.add_argument("--gens", type=int, help="total number of generations")
    budget.add_argument("--time", type=_duration, help="wall-clock budget HH:MM:SS")
    p.add_argument("--seed", type=int, default=1, help="optimiser seed")
    p.add_argument("--out", help="new run folder (default runs/<problem>-<time>)")
    p.add_argument("--checkpoint-every", type=int, default=5, metavar="K")
    p.add_argument("--n-jobs", type=int, default=-1, help="simulator threads (-1: all cores)")
    p.add_argument("--backend", default="threads",
                   help="threads (default), processes or dask (optiride.parallel)")
    p.add_argument("--scheduler", help="dask scheduler address (default: a local cluster)")
    s = p.add_argument_group("problem settings")
    s.add_argument("--seeds", type=int, default=2, help="wave realisations per condition")
    s.add_argument("--wave-seed", type=int, default=0, help="first wave realisation's seed")
    s.add_argument("--duration", type=float, default=600.0, help="scored record [s]")
    s.add_argument("--transient", type=float, default=100.0, help="discarded start [s]")
    s.add_argument("--dt", type=float, default=None,
                   help="time step [s] (default: the simulator's DEFAULT_DT, 0.025 s)")
    s.add_argument("--aggregation", default="mean", help="mean or worst over conditions")
    s.add_argument("--sickness", default="msi", help="msi or msdv")
    s.add_argument("--cavitation", default="fraction", help="fraction or smooth")
    s.add_argument("--cavitation-combine", default="max", help="max or mean over the foils")
    s.add_argument("--max-amp-limit", type=float, default=0.2,
                   help="allowed fraction of steps an amplitude limit cuts")
    s.add_argument("--max-rate-limit", type=float, default=0.2,
                   help="allowed fraction of steps a rate limit cuts")
    s.add_argument("--bound", type=_bound, action="append", default=[], metavar="NAME=LO,HI",
                   help="gain bounds in natural units (repeatable)")
    s.add_argument("--vessel", help="vessel TOML/JSON file (default: the calibrated ferry)")
    p.add_argument("--quiet", action="store_true", help="progress only to run.log")
    return p


def inspect_parser():
    p = _Parser(prog="run_pareto.py inspect")
    p.add_argument("dir")
    p.add_argument("--solution", default="knee", help="knee, min-msi or asf")
    return p


def export_parser():
    p = _Parser(prog="run_pareto.py export")
    p.add_argument("dir")
    p.add_argument("--pick", required=True, help="knee, min-msi or asf")
    p.add_argument("--weights", type=_weights, help="asf weights W1,W2,W3")
    p.add_argument("--max-effort", type=float, help="keep solutions with effort <= X")
    p.add_argument("--format", default="json", help="json, csv or toml")
    p.add_argument("--sample-rate-hz", type=float, help="discrete controller rate [Hz]")
    p.add_argument("--discretisation", default="tustin", help="control.sample_system method")
    p.add_argument("-o", "--output", help="file to write (default: stdout)")
    return p


def _default_out(problem):
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    out = Path("runs") / f"{problem}-{stamp}"
    k = 1
    while out.exists():
        out, k = Path("runs") / f"{problem}-{stamp}-{k}", k + 1
    return out


RESUME_OPTIONS = ("--resume", "--gens", "--time", "--n-jobs", "--backend", "--scheduler",
                  "--quiet")


def main_run(argv):
    a = run_parser().parse_args(argv)
    if a.resume:
        other = sorted({t.split("=")[0] for t in argv if t.startswith("--")} - set(RESUME_OPTIONS))
        if other:
            raise ValueError(f"--resume continues the run as configured; it takes only "
                             f"{', '.join(RESUME_OPTIONS[1:])}, not {', '.join(other)}")
    from optiride import study
    from problems import make_problem

    stream = False if a.quiet else None
    command = " ".join(["run_pareto.py"] + list(argv))
    backend = None
    if a.backend != "threads" or a.scheduler:
        from optiride.parallel import make_backend

        backend = make_backend(a.backend, a.n_jobs, a.scheduler)
    try:
        r = _run_or_resume(a, study, make_problem, stream, command, backend)
    finally:
        if backend is not None:
            backend.close()
    print(f"{r.status} at generation {r.n_gen} ({r.n_eval} evaluations, hypervolume "
          f"{r.hypervolume:.5f}); wrote {r.folder}/front.csv (the front), history.csv "
          f"(per generation), run.json (provenance), run.log, checkpoint.pkl"
          + (f"; continue with: python run_pareto.py --resume {r.folder}"
             if r.status == "interrupted" else
             f"; next: python run_pareto.py inspect {r.folder}"))
    return 0 if r.status == "finished" else 1


def _run_or_resume(a, study, make_problem, stream, command, backend):
    if a.resume:
        return study.resume(a.resume, n_gen=a.gens, time_s=a.time, n_jobs=a.n_jobs,
                            stream=stream, command=command, backend=backend)
    else:
        out = Path(a.out) if a.out else _default_out(a.problem)
        study.run.check_out_dir(out)
        objectives = {"sickness": a.sickness, "cavitation": a.cavitation,
                      "cavitation_combine": a.cavitation_combine, "aggregation": a.aggregation,
                      "max_amp_limit_frac": a.max_amp_limit, "max_rate_limit_frac": a.max_rate_limit}
        problem = make_problem(a.problem, n_seeds=a.seeds, wave_seed=a.wave_seed,
                               duration_s=a.duration, transient_s=a.transient, dt_s=a.dt,
                               objectives=objectives, bounds=dict(a.bound),
                               vessel_file=a.vessel, n_jobs=a.n_jobs)
        problem.backend = backend
        n_gen = a.gens if (a.gens is not None or a.time is not None) else DEFAULT_GENS
        return study.start(out, problem, algorithm=a.algorithm, pop_size=a.pop, n_gen=n_gen,
                           time_s=a.time, seed=a.seed, checkpoint_every=a.checkpoint_every,
                           stream=stream, command=command)


def main_inspect(argv):
    a = inspect_parser().parse_args(argv)
    from optiride.study.inspect import inspect

    inspect(a.dir, solution=a.solution)
    return 0


def main_export(argv):
    a = export_parser().parse_args(argv)
    from optiride.study import export as ex

    if a.format not in ex.FORMATS:
        raise ValueError(f"unknown format {a.format!r}: choose one of {', '.join(ex.FORMATS)}")
    record = ex.export(a.dir, a.pick, weights=a.weights, max_effort=a.max_effort,
                       sample_rate_hz=a.sample_rate_hz, method=a.discretisation)
    if a.output:
        ex.write_export(record, a.format, a.output)
        print(f"wrote {a.output}")
    else:
        sys.stdout.write(ex.render(record, a.format))
    return 0


def main(argv=None):
    argv = sys.argv[1:] if argv is None else list(argv)
    commands = {"inspect": main_inspect, "export": main_export}
    try:
        if argv and argv[0] in commands:
            return commands[argv[0]](argv[1:])
        return main_run(argv)
    except (ValueError, OSError) as exc:
        print(f"run_pareto.py: error: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("run_pareto.py: interrupted", file=sys.stderr)
        return 130
    except RuntimeError as exc:  # the distributed engine failed; the run kept its checkpoint
        if type(exc).__name__ != "ClusterError":
            raise
        print(f"run_pareto.py: error: {' '.join(str(exc).split())} (the run kept its "
              f"checkpoint: --resume it)", file=sys.stderr)
        return 3


if __name__ == "__main__":
    sys.exit(main())
