"""The ``optiride`` command: Pareto optimisation of ride-control gains, and the tools
around a run (``run_pareto.py`` in the checkout is a shim for it).

    optiride [run] [--problem paper|grid] [--algorithm nsga2|nsga3|smsemoa]
                         [--pop N] [--gens N | --time HH:MM:SS] [--seed S] [--out DIR]
                         [--checkpoint-every K] [--n-jobs J] [problem settings...]
                         [--validation-seeds N] [--validation-duration S]
    optiride run --resume DIR [--gens N | --time HH:MM:SS]
    optiride inspect DIR [--solution knee|min-msi|asf] [--validation-seeds N]
    optiride export DIR --pick knee|min-msi|asf [--weights W1,W2,W3]
                         [--max-effort X] [--format json|csv|toml] [-o FILE] [--plc DIR]
                         [--sample-rate-hz F [--sensor-noise OUTPUT=STD]
                          [--sensor-delay-s S]]
    optiride evaluate RUN_DIR | --problem P [settings] [--gains FILE] [--set NAME=VALUE]
                         [--json] [--conditions-csv FILE] [--sample-rate-hz F ...]
    optiride compare RUN_DIR RUN_DIR ... [--plot FILE.png] [--json]
    optiride report DIR [DIR ...] [-o report.html] [--histories N|all]
    optiride vessel show V [--json]

With no arguments: the ``paper`` problem (40 kn, SSN5, head seas, 2 wave realisations of
600 s at the simulator's dt 0.025 s), 1000 generations of 64: 77 CPU seconds, 139 s wall
on two cores shared at load 5 (bench/bench_study.py), written to
runs/paper-<time>/; the last line says which files it wrote where. --gens counts generations
from the start of the run (so --resume DIR --gens N extends a finished run to N).
Errors end with one line on stderr and exit status 2; a run is never overwritten.
Everything is checked before a candidate is simulated: the values (finite, in range),
the problem and vessel, and the output folder (writable, by a probe file, with free
disk space for an estimate of what the run writes). A write that fails later (a full
disk) stops the run with one line naming the generation its checkpoint still holds.
"""

from __future__ import annotations

import argparse
import datetime
import json
import math
import sys
from pathlib import Path

DEFAULT_POP = 64
DEFAULT_GENS = 1000  # under two minutes on 2 cores at dt 0.025 s (measured, see above)


def say(line, stream=None):
    """Print a line unless the console is gone (a closed pipe or terminal is ignored:
    ``optiride.study.signals.Console``)."""
    from optiride.study.signals import say as _say

    return _say(line, stream)


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """--help shows every option's default, once: appended unless the help text already
    says it, and left out for options without a value (flags, None, empty lists)."""

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        empty = (default is None or default is False or default is argparse.SUPPRESS
                 or (isinstance(default, list) and not default))
        if "default" in text or empty or action.nargs == 0:
            return text
        return text + " (default: %(default)s)"


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs):    # --help shows every option's default
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)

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
    if len(parts) > 1 and any(p >= 60 for p in parts[1:]):
        raise argparse.ArgumentTypeError(f"time {text!r}: minutes and seconds must be "
                                         f"below 60 (HH:MM:SS)")
    seconds = sum(p * 60 ** k for k, p in enumerate(reversed(parts)))
    if seconds <= 0:
        raise argparse.ArgumentTypeError(f"time {text!r}: must be positive")
    return seconds


def _bound(text):
    """NAME=LO,HI -> (name, (lo, hi)), both finite (the library checks the rest)."""
    try:
        name, rng = text.split("=")
        lo, hi = (float(v) for v in rng.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"bound {text!r}: use NAME=LO,HI") from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise argparse.ArgumentTypeError(f"bound {text!r}: LO and HI must be finite numbers")
    from optiride.study.units import internal_name

    name, factor = internal_name(name.strip())    # a deg name: the rad gain, converted
    return name, (lo * factor, hi * factor) if factor != 1.0 else (lo, hi)


def _weights(text):
    """W1,W2,... -> finite positive floats, one per objective of the run (``export``
    checks the count against the run's objectives)."""
    try:
        w = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"weights {text!r}: use W1,W2,W3") from None
    if not w or not all(math.isfinite(v) and v > 0 for v in w):
        raise argparse.ArgumentTypeError(f"weights {text!r}: give positive finite numbers, "
                                         f"one per objective")
    return w


# Argument types that refuse impossible values at once, before anything is imported or
# simulated (the library checks them again: these only make the error immediate).
def _integer(low):
    def parse(text):
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if v < low:
            raise argparse.ArgumentTypeError(f"{v} is below the minimum {low}")
        return v
    return parse


def _n_jobs(text):
    v = _integer(-1)(text)
    if v == 0:
        raise argparse.ArgumentTypeError("0 workers: give a positive number, or -1 for all cores")
    return v


def _cores():
    """Cores this process may run on."""
    import os

    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def _check_n_jobs(a):
    """--n-jobs beyond this machine's cores is capped to them, with a warning on stderr
    (with a remote --scheduler the workers are elsewhere and it is not checked)."""
    if a.scheduler or a.n_jobs is None:
        return
    cores = _cores()
    if a.n_jobs > cores:
        say(f"optiride: warning: --n-jobs {a.n_jobs} is more than this machine's {cores} "
            f"core(s); using {cores}", sys.stderr)
        a.n_jobs = cores


def _number(low=None, positive=False, high=None):
    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not math.isfinite(v):
            raise argparse.ArgumentTypeError(f"{text!r} is not a finite number")
        if positive and v <= 0:
            raise argparse.ArgumentTypeError(f"{v:g} must be positive")
        if low is not None and v < low:
            raise argparse.ArgumentTypeError(f"{v:g} is below the minimum {low:g}")
        if high is not None and v > high:
            raise argparse.ArgumentTypeError(f"{v:g} is above the maximum {high:g}")
        return v
    return parse


BACKENDS = ("threads", "processes", "dask")  # optiride.parallel.BACKENDS (not imported here)


def _choice(kind, allowed):
    def parse(text):
        if text not in allowed:
            raise argparse.ArgumentTypeError(f"unknown {kind} {text!r}: choose one of "
                                             f"{', '.join(allowed)}")
        return text
    return parse


def _problem_settings(p):
    """The problem settings (shared by ``run`` and ``evaluate --problem``)."""
    from optiride.conditions import SEA_PERIODS
    from optiride.sea_settings import SETTINGS

    s = p.add_argument_group("problem settings")
    s.add_argument("--settings", type=_choice("settings", tuple(SETTINGS)), default="default",
                   help="how each candidate is scored: " + "; ".join(
                       f"{k}: dt {v.dt_s:g} s, {v.transient_s:g} s + {v.duration_s:g} s, "
                       f"{v.n_seeds} realisations, sea periodic on the {v.sea_period}"
                       for k, v in SETTINGS.items())
                   + " (optiride.sea_settings; the options below override it)")
    s.add_argument("--seeds", type=_integer(1), default=None,
                   help="wave realisations per condition (default: --settings)")
    s.add_argument("--wave-seed", type=_integer(0), default=0, help="first wave realisation's seed")
    s.add_argument("--duration", type=_number(positive=True), default=None,
                   help="scored record per realisation [s] (default: --settings)")
    s.add_argument("--transient", type=_number(low=0.0), default=None,
                   help="discarded start [s] (default: --settings)")
    s.add_argument("--dt", type=_number(positive=True), default=None,
                   help="time step [s] (default: --settings)")
    s.add_argument("--sea-period", type=_choice("sea period", SEA_PERIODS), default=None,
                   help="what the sea is periodic on: the scored record, or the whole "
                        "simulated time (default: --settings)")
    s.add_argument("--aggregation", default="mean", help="mean or worst over conditions")
    s.add_argument("--sickness", default="msi", help="msi or msdv")
    s.add_argument("--cavitation", default="fraction", help="fraction or smooth")
    s.add_argument("--cavitation-combine", default="max", help="max or mean over the foils")
    s.add_argument("--cost", default=None,
                   help="area, hydraulic or drag: the cost objective's measure (sizing problem)")
    s.add_argument("--max-amp-limit", type=_number(low=0.0, high=1.0), default=0.2,
                   help="allowed fraction of steps an amplitude limit cuts")
    s.add_argument("--max-ms", type=_number(low=1.0), default=None, metavar="MS",
                   help="constrain the search to controllers whose every actuator loop "
                        "(broken at its command, the others closed; linear, at the first "
                        "speed) has a sensitivity peak Ms <= MS (e.g. 2): the constraint "
                        "sensitivity_peak_excess (not for roll)")
    s.add_argument("--max-rate-limit", type=_number(low=0.0, high=1.0), default=0.2,
                   help="allowed fraction of steps a rate limit cuts")
    s.add_argument("--bound", type=_bound, action="append", default=[], metavar="NAME=LO,HI",
                   help="gain bounds in natural units, angles in degrees or radians by "
                        "the name (fl_mean_deg=0,15 or fl_mean_rad=0,0.26; repeatable)")
    s.add_argument("--vessel", help="vessel TOML/JSON file (default: the calibrated ferry; "
                                    "for --problem roll a roll system file)")
    s.add_argument("--precision", type=_choice("precision", ("f64", "f32")), default="f64",
                   help="the generations' kernel arithmetic: f64 (default) or f32 (state "
                        "in single precision; the front is re-scored in f64)")
    s.add_argument("--strip-hull", metavar="HULL", default=None,
                   help="hull coefficients and wave forces from strip theory on HULL (a "
                        "built-in hull such as ferry110, or a hull file) at the problem's "
                        "one speed and sea state, in place of the vessel's (paper problem)")
    _roll_settings(p)


def _roll_settings(p):
    """The settings of ``--problem roll`` only (seed 001's wing or fins)."""
    r = p.add_argument_group("roll problem settings (--problem roll)")
    r.add_argument("--actuator", default="wing", help="wing (default) or fin")
    r.add_argument("--signal", default="roll_rate", help="active PID on roll_rate or roll")
    r.add_argument("--roll-objective", default="rms", help="rms (roll angle) or lat-acc "
                   "(lateral acceleration at the passenger point)")
    r.add_argument("--headings", default="90,150",
                   help="headings [deg], comma-separated, each 0-360 (180 head seas, 90 beam "
                        "seas from starboard, 0 following)")
    r.add_argument("--pitch-reference", default=None,
                   help="where the wing's pitch law takes theta0: mid-span (seed 001, the "
                        "system file's default) or local (each strip its own flow)")


def run_parser():
    p = _Parser(prog="optiride run", description=__doc__.split("\n\n")[0])
    p.add_argument("--resume", metavar="DIR", help="continue or extend the run in DIR")
    p.add_argument("--trust-checkpoint", action="store_true",
                   help="with --resume: load DIR's checkpoint.pkl even if it refers to "
                        "more than a run's state (a pickle can run code: only for runs "
                        "you made yourself)")
    p.add_argument("--problem", default="paper",
                   help="paper (default), grid, roll or sizing; an operating profile with weights: "
                        "[[profile]] in a --config study file")
    p.add_argument("--algorithm", default="nsga2", help="nsga2 (default), nsga3, smsemoa")
    p.add_argument("--pop", type=_integer(4), default=DEFAULT_POP, help="population size (>= 4)")
    budget = p.add_mutually_exclusive_group()
    budget.add_argument("--gens", type=_integer(1), help="total number of generations")
    budget.add_argument("--time", type=_duration, help="wall-clock budget HH:MM:SS")
    p.add_argument("--seed", type=_integer(0), default=1, help="optimiser seed")
    p.add_argument("--out", help="new run folder (default runs/<problem>-<time>)")
    p.add_argument("--checkpoint-every", type=_integer(1), metavar="K",
                   help="write the checkpoint every K generations (a kill loses at most K; "
                        "default: every 30 s, see --checkpoint-seconds)")
    p.add_argument("--checkpoint-seconds", type=_number(low=0), metavar="S",
                   help="write the checkpoint at most every S seconds [s] (a kill loses at "
                        "most S of work; default 30 without --checkpoint-every, else 0)")
    p.add_argument("--n-jobs", type=_n_jobs, default=-1, help="simulator threads (-1: all cores)")
    p.add_argument("--backend", type=_choice("backend", BACKENDS), default="threads",
                   help="threads (default), processes or dask (optiride.parallel)")
    p.add_argument("--scheduler", help="dask scheduler address (default: a local cluster)")
    _problem_settings(p)
    p.add_argument("--quiet", action="store_true", help="progress only to run.log")
    _run_start_options(p)
    _validation_options(p)
    return p


def _validation_options(p):
    """Scores on unseen seas at the end of a run (``optiride.study.validation``)."""
    v = p.add_argument_group("scores on unseen seas (validation columns of front.csv)")
    v.add_argument("--validation-seeds", type=_integer(0), default=8, metavar="N",
                   help="when the run finishes, re-simulate the front on N new wave "
                        "realisations per condition, seeds disjoint from the run's (0: off)")
    v.add_argument("--validation-duration", type=_number(positive=True), default=600.0,
                   metavar="S", help="scored record of each validation realisation [s]")


def _run_start_options(p):
    """How a new run starts, when it may stop early, how it shows its progress."""
    out = p.add_argument_group("progress (off a terminal; on one, a single live line)")
    out.add_argument("--progress-every", type=_integer(1), metavar="N",
                     help="a progress line every N generations (default: about 40 lines "
                          "over the budget)")
    out.add_argument("--progress-seconds", type=_number(positive=True), default=60.0,
                     metavar="S", help="and at least one every S seconds (default 60)")
    g = p.add_argument_group("start and stop")
    g.add_argument("--config", metavar="FILE",
                   help="the study from a file: a study.toml (optiride.study.config) or a "
                        "run's run.json (reproduces that run); takes only --out, --n-jobs, "
                        "--quiet and the progress options besides")
    g.add_argument("--initial", metavar="GAINS_FILE",
                   help="open the first population with these gains: an 'optiride export' "
                        "file, a gains table, or a CSV with one column per gain (front.csv)")
    g.add_argument("--stop-when-stalled", action="store_true",
                   help="stop when the hypervolume has grown by less than --stall-tol over "
                        "the last --stall-window generations")
    g.add_argument("--stall-window", type=_integer(1), default=50, metavar="N",
                   help="generations of the stall test (default 50)")
    g.add_argument("--stall-tol", type=_number(low=0.0), default=1e-3, metavar="X",
                   help="relative hypervolume gain below which the run has stalled, a "
                        "fraction (default 0.001)")


def inspect_parser():
    p = _Parser(prog="optiride inspect")
    p.add_argument("dir", metavar="RUN_DIR", help="the run folder")
    p.add_argument("--solution", default="knee", help="knee, min-msi or asf")
    p.add_argument("--condition", type=_integer(0), default=0, metavar="K",
                   help="which of the run's conditions the time histories show (default 0)")
    p.add_argument("--mark", action="append", default=[], metavar="GAINS_FILE",
                   help="score these gains (as optiride evaluate) and mark them on the "
                        "front figures (repeatable)")
    p.add_argument("--validation-seeds", type=_integer(0), metavar="N",
                   help="a run whose front.csv has no validation columns: re-simulate the "
                        "front on N new seas per condition first (default: the run's "
                        "setting, 8; 0: do not)")
    return p


def export_parser():
    p = _Parser(prog="optiride export")
    p.add_argument("dir", metavar="RUN_DIR", help="the run folder")
    p.add_argument("--pick", required=True, help="knee, min-msi or asf")
    p.add_argument("--weights", type=_weights,
                   help="importance weights W1,W2,... of the asf pick, one per objective "
                        "(a larger weight asks for a smaller value); only with --pick asf")
    p.add_argument("--max-effort", type=_number(), metavar="X",
                   help="keep solutions whose effort objective (effort_frac [-]) is <= X")
    p.add_argument("--format", default="json", help="json, csv or toml")
    p.add_argument("-o", "--output", help="file to write (default: stdout)")
    p.add_argument("--plc", metavar="DIR",
                   help="also write the controller for a PLC into this new folder: "
                        "difference equations, Python, C and IEC 61131-3 Structured Text "
                        "(and PLCopen XML) emitted from them, test vector")
    _sampling_options(p, "export")
    return p


def _noise(text):
    """OUTPUT=STD -> (output name, std >= 0) (the loop checks the name)."""
    name, sep, value = text.partition("=")
    try:
        std = float(value)
    except ValueError:
        std = None
    if not sep or not name.strip() or std is None or not math.isfinite(std) or std < 0:
        raise argparse.ArgumentTypeError(f"sensor noise {text!r}: use OUTPUT=STD with a "
                                         f"standard deviation >= 0 in the output's unit "
                                         f"(e.g. wva=0.05 for m/s^2)")
    return name.strip(), std


def _sampling_options(p, command):
    """The PLC's sampling (``optiride.study.sampled``): rate, sensor noise and delay."""
    g = p.add_argument_group(
        "the controller as a PLC runs it (optiride.study.sampled)",
        "re-simulate the controller sampled at --sample-rate-hz (its command held "
        "between samples), with optional sensor noise and delay, on the same seas, and "
        "report how much each objective moves against the controller run every "
        "simulation step" + (" (the discrete controller exported is at this rate too)"
                             if command == "export" else ""))
    g.add_argument("--sample-rate-hz", type=_number(positive=True),
                   help="PLC sample rate [Hz], at most 1/dt (default for export: 1/dt, "
                        "the simulation's rate)")
    g.add_argument("--sensor-noise", type=_noise, action="append", default=[],
                   metavar="OUTPUT=STD",
                   help="white noise on a measured output, standard deviation in its unit "
                        "(wva=0.05: m/s^2; repeatable)")
    g.add_argument("--sensor-delay-s", type=_number(low=0.0), default=0.0, metavar="S",
                   help="sensor delay [s], rounded to whole simulation steps")
    g.add_argument("--noise-seed", type=_integer(0), default=0, help="seed of the sensor noise")


def _record_s(config):
    """A problem's simulated record per sea, transient included [s] (None if unknown)."""
    try:
        return float(config["transient_s"]) + float(config["duration_s"])
    except (KeyError, TypeError, ValueError):
        return None


def _sampling_from_args(a, argv, default_rate_hz):
    """The ``Sampling`` asked for, or None when no sampling option was given."""
    given = {t.split("=")[0] for t in argv if t.startswith("--")}
    if not given & {"--sample-rate-hz", "--sensor-noise", "--sensor-delay-s"}:
        return None
    from optiride.study.sampled import Sampling

    return Sampling(a.sample_rate_hz or default_rate_hz, dict(a.sensor_noise),
                    a.sensor_delay_s, a.noise_seed)


def _default_out(problem):
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    out = Path("runs") / f"{problem}-{stamp}"
    k = 1
    while out.exists():
        out, k = Path("runs") / f"{problem}-{stamp}-{k}", k + 1
    return out


def _checkpoint_interval(every, seconds):
    """{"checkpoint_every", "checkpoint_s"} of the options given (None: not given):
    neither: every generation but at most every 30 s; K alone: every K generations;
    S alone: at most every S seconds; both: both conditions."""
    from optiride.study.record import DEFAULT_CHECKPOINT_S

    if seconds is None:
        seconds = DEFAULT_CHECKPOINT_S if every is None else 0.0
    return {"checkpoint_every": 1 if every is None else every, "checkpoint_s": seconds}


RESUME_OPTIONS = ("--resume", "--gens", "--time", "--n-jobs", "--backend", "--scheduler",
                  "--quiet", "--progress-every", "--progress-seconds", "--trust-checkpoint")


def main_run(argv):
    """Validate everything (arguments, problem, output folder and its disk) before a
    back-end is started or a candidate simulated; then run or resume."""
    a = run_parser().parse_args(argv)
    _resolve_sea_settings(a)
    _check_n_jobs(a)
    if a.resume is not None and not a.resume.strip():
        raise ValueError("--resume: empty folder name")
    if a.trust_checkpoint and not a.resume:
        raise ValueError("--trust-checkpoint goes with --resume DIR (it says how to load "
                         "that run's checkpoint.pkl)")
    if a.resume:
        other = sorted({t.split("=")[0] for t in argv if t.startswith("--")} - set(RESUME_OPTIONS))
        if other:
            raise ValueError(f"--resume continues the run as configured; it takes only "
                             f"{', '.join(RESUME_OPTIONS[1:])}, not {', '.join(other)}")
    from optiride import study

    stream = False if a.quiet else _progress_stream(a)
    command = " ".join(["optiride", "run"] + list(argv))
    if a.config:
        return _main_config(a, argv, study, stream, command)
    if a.resume:
        folder = Path(a.resume)                          # a run folder, or a clean error now
        if (folder / "run.json").exists() or not (folder / "checkpoint.pkl").is_file():
            study.results.read_run_json(folder)         # (no run.json: rebuilt on resume)

        def go(backend):
            return study.resume(a.resume, n_gen=a.gens, time_s=a.time, n_jobs=a.n_jobs,
                                stream=stream, command=command, backend=backend,
                                trust_checkpoint=a.trust_checkpoint)
    else:
        out, problem, n_gen = _new_run(a, study)
        initial, stall = _start_and_stop(a, problem)

        def go(backend):
            problem.backend = backend
            return study.start(out, problem, algorithm=a.algorithm, pop_size=a.pop,
                               n_gen=n_gen, time_s=a.time, seed=a.seed,
                               **_checkpoint_interval(a.checkpoint_every,
                                                      a.checkpoint_seconds), stream=stream,
                               command=command, initial=initial, stop_when_stalled=stall,
                               validation={"n_seeds": a.validation_seeds,
                                           "duration_s": a.validation_duration})
    backend = _backend(a)
    try:
        r = go(backend)
    finally:
        if stream:
            stream.close()                               # end a terminal's live line
        if backend is not None:
            backend.close()
    say(f"{r.status} at generation {r.n_gen} ({r.n_eval} evaluations, hypervolume "
          f"{r.hypervolume:.5f}); wrote {r.folder}/front.csv (the front), history.csv "
          f"(per generation), run.json (provenance), run.log, checkpoint.pkl"
          + (f"; continue with: optiride run --resume {r.folder}"
             if r.status == "interrupted" else
             f"; next: optiride inspect {r.folder}"))
    return 0 if r.status == "finished" else 1


def _new_run(a, study):
    """(out folder, problem, n_gen) of a new run, all checked; nothing simulated yet."""
    study.make_algorithm(a.algorithm, a.pop)            # unknown algorithm: error now
    n_gen = a.gens if (a.gens is not None or a.time is not None) else DEFAULT_GENS
    if a.out is not None and not a.out.strip():
        raise ValueError("--out: empty folder name")
    out = Path(a.out) if a.out else _default_out(a.problem)
    _check_run_memory(a)                                # before anything is allocated
    study.run.check_out_dir(out, study.results.estimate_run_bytes(a.pop, n_gen, a.time))
    problem = _problem_from_args(a)
    _check_free_variables(problem)
    study.run.check_searchable(problem)
    return out, problem, n_gen


def _check_free_variables(problem):
    """``ValueError`` if every gain's bounds collapse (lo = hi): the problem then has no
    design variable at all (``problems.base.GainSpace``), nothing to search."""
    if problem.n_var == 0:
        raise ValueError(f"nothing to search: every one of the {len(problem.gain_names)} "
                         f"gain bounds is fixed (LO = HI, or off); widen at least one --bound")


def _warn_settings(problem):
    """Warnings (stderr, the command goes on) about settings that make scores less
    trustworthy: a coarse --dt, a short record (``optiride.study.advice``; a run says
    them in its log instead, ``optiride.study.run.start``)."""
    from optiride.study.advice import problem_warnings

    for line in problem_warnings(problem):
        say(f"optiride: warning: {line}", sys.stderr)


#: The roll problem's command-line sea settings (its own model; ``--settings`` is the
#: layout problems').
ROLL_SEA = {"seeds": 2, "duration": 600.0, "transient": 100.0, "dt": 0.1}


def _resolve_sea_settings(a):
    """Fill the sea options not given (None) from ``--settings`` (the roll problem: from
    ``ROLL_SEA``)."""
    from optiride.sea_settings import sea_settings

    if getattr(a, "problem", None) == "roll":
        if a.sea_period is not None:
            raise ValueError("--sea-period: the roll problem synthesises its own seas "
                             "(optiride.roll); the option is the layout problems'")
        chosen = dict(ROLL_SEA)
    else:
        v = sea_settings(a.settings)
        chosen = {"seeds": v.n_seeds, "duration": v.duration_s, "transient": v.transient_s,
                  "dt": v.dt_s, "sea_period": v.sea_period}
    for k, v in chosen.items():
        if getattr(a, k, None) is None:
            setattr(a, k, v)


def _problem_from_args(a):
    """The problem named by ``a.problem`` with the problem settings of ``a``."""
    from optiride.problems import make_problem

    if a.problem == "roll":
        if getattr(a, "max_ms", None) is not None:
            raise ValueError("--max-ms: the roll problem's loop is not a layout; its loop "
                             "margins are not computed")
        return _roll_problem_from_args(a)
    objectives = {"sickness": a.sickness, "cavitation": a.cavitation,
                  "cavitation_combine": a.cavitation_combine, "aggregation": a.aggregation,
                  "max_amp_limit_frac": a.max_amp_limit, "max_rate_limit_frac": a.max_rate_limit}
    if a.cost is not None:
        objectives["cost"] = a.cost
    extra = {} if getattr(a, "max_ms", None) is None else {"max_sensitivity_peak": a.max_ms}
    return make_problem(a.problem, **extra, n_seeds=a.seeds, wave_seed=a.wave_seed,
                        duration_s=a.duration, transient_s=a.transient, dt_s=a.dt,
                        sea_period=a.sea_period,
                        objectives=objectives, bounds=dict(a.bound),
                        vessel_file=a.vessel, n_jobs=a.n_jobs,
                        precision=getattr(a, "precision", "f64"),
                        strip_hull=getattr(a, "strip_hull", None))


def _roll_problem_from_args(a):
    """The ``roll`` problem from the shared and the roll settings of ``a``."""
    from optiride.problems import make_problem

    try:
        heads = [float(h) for h in str(a.headings).split(",")]
    except ValueError:
        raise ValueError(f"--headings: {a.headings!r}, give degrees like 90,150") from None
    if any(not 0.0 <= h <= 360.0 for h in heads):    # NaN fails too
        raise ValueError(f"--headings: give headings within 0-360 deg, got {a.headings!r}")
    objectives = {"roll_objective": a.roll_objective, "aggregation": a.aggregation,
                  "max_angle_sat_frac": a.max_amp_limit, "max_rate_over_frac": a.max_rate_limit}
    return make_problem("roll", actuator=a.actuator, signal=a.signal, headings_deg=heads,
                        n_seeds=a.seeds, wave_seed=a.wave_seed, duration_s=a.duration,
                        transient_s=a.transient, dt_s=a.dt,
                        objectives=objectives, bounds=dict(a.bound), system_file=a.vessel,
                        pitch_reference=a.pitch_reference, n_jobs=a.n_jobs)


def _progress_stream(a):
    from optiride.study.progress import ProgressStream

    return ProgressStream(sys.stdout, every_gens=a.progress_every, every_s=a.progress_seconds)


CONFIG_OPTIONS = ("--config", "--out", "--n-jobs", "--quiet", "--progress-every",
                  "--progress-seconds", "--validation-seeds", "--validation-duration")


def _main_config(a, argv, study, stream, command):
    """optiride run --config FILE: the study as the file says (see optiride.study.config)."""
    from optiride.study.config import read_study

    other = sorted({t.split("=")[0] for t in argv if t.startswith("--")} - set(CONFIG_OPTIONS))
    if other:
        raise ValueError(f"--config takes the study from the file; besides it give only "
                         f"{', '.join(CONFIG_OPTIONS[1:])}, not {', '.join(other)}")
    plan = read_study(a.config)
    problem = plan["problem"]
    problem.n_jobs = a.n_jobs
    _check_free_variables(problem)
    study.make_algorithm(plan["algorithm"], plan["pop_size"])
    out = Path(a.out) if a.out else _default_out(problem.config["problem"])
    study.run.check_out_dir(out, study.results.estimate_run_bytes(
        plan["pop_size"], plan["n_gen"], plan["time_s"]))
    try:
        r = study.start(out, problem, algorithm=plan["algorithm"], pop_size=plan["pop_size"],
                        n_gen=plan["n_gen"], time_s=plan["time_s"], seed=plan["seed"],
                        **_checkpoint_interval(plan["checkpoint_every"],
                                               plan["checkpoint_s"]), stream=stream,
                        command=command,
                        validation={"n_seeds": a.validation_seeds,
                                    "duration_s": a.validation_duration})
    finally:
        if stream:
            stream.close()                               # end a terminal's live line
    print(f"{r.status} at generation {r.n_gen} ({r.n_eval} evaluations, hypervolume "
          f"{r.hypervolume:.5f}), the study of {plan['source']}; wrote {r.folder}/front.csv, "
          f"history.csv, run.json, run.log, checkpoint.pkl; next: optiride inspect {r.folder}")
    return 0 if r.status == "finished" else 1


def _start_and_stop(a, problem):
    """(initial design vectors or None, stall rule or None) of a new run."""
    initial = None
    if a.initial:
        from optiride.study.initial import initial_design, read_initial_gains

        initial = initial_design(problem, read_initial_gains(a.initial, problem.gain_names))
    stall = ({"window": a.stall_window, "tol": a.stall_tol} if a.stop_when_stalled else None)
    return initial, stall


def _check_run_memory(a):
    """Refuse a run whose sizes (population, conditions, steps) do not fit in the
    machine's available memory (``optiride.study.memory``), before any allocation."""
    from optiride.problems.grid import GRID_SPEEDS_KN, GRID_SSN
    from optiride.study.memory import check_memory, n_steps_of

    n_groups = len(GRID_SSN) * len(GRID_SPEEDS_KN) if a.problem == "grid" else 1
    copies = 1 + {"threads": 0, "processes": 1}.get(a.backend, _workers(a))
    check_memory(a.pop, n_groups * a.seeds,
                 n_steps_of(a.duration, a.transient, a.dt),
                 condition_copies=copies)


def _workers(a):
    """Worker processes a local Dask cluster starts (``parallel.make_backend``)."""
    return 2 if a.n_jobs in (-1, 1) else a.n_jobs


def _backend(a):
    """The parallel back-end (None: the simulator's own threads); a back-end that cannot
    start is a clean error (no run has been touched yet)."""
    if a.backend == "threads" and not a.scheduler:
        return None
    from optiride.parallel import ClusterError, make_backend

    try:
        return make_backend(a.backend, a.n_jobs, a.scheduler)
    except ClusterError as exc:
        raise ValueError(str(exc)) from None


def main_inspect(argv):
    a = inspect_parser().parse_args(argv)
    from optiride.study.inspect import inspect

    inspect(a.dir, solution=a.solution, condition=a.condition, mark=a.mark,
            validation_seeds=a.validation_seeds)
    return 0


def main_export(argv):
    a = export_parser().parse_args(argv)
    from optiride.study import export as ex

    if a.format not in ex.FORMATS:
        raise ValueError(f"unknown format {a.format!r}: choose one of {', '.join(ex.FORMATS)}")
    if a.output is not None:
        ex.export_target(a.output)                      # refused before the work is done
    if a.plc:
        from optiride.study.plc import check_folder

        check_folder(a.plc)
    record = ex.export(a.dir, a.pick, weights=a.weights, max_effort=a.max_effort,
                       sample_rate_hz=a.sample_rate_hz)
    # (no solution beating the fixed-actuator ship: export.NoneBeatsFixed, a ValueError,
    # ends in one line and exit status 2, nothing written)
    check = _export_sampled(a, argv, record)
    if a.output is not None:
        written = ex.write_export(record, a.format, a.output)
        say(f"wrote {written}")
    else:
        say(ex.render(record, a.format).rstrip("\n"))   # a reader that left early is fine
    if check is not None:   # beside the record on stdout: on stderr
        from optiride.study.results import column_unit as _unit
        from optiride.study.sampled import render_check

        for line in render_check(check, _unit):
            say(line, sys.stdout if a.output else sys.stderr)
    if a.plc:
        _export_plc(a, record)
    return 0


def _export_sampled(a, argv, record):
    """The sampled re-simulation of the exported controller (None if not asked for);
    stored in the record as ``sampled_check``."""
    from optiride.study import evaluate as ev

    sampling = _sampling_from_args(a, argv, record["controller"]["sample_rate_hz"])
    if sampling is None:
        return None
    from optiride.study.sampled import sampled_check

    problem, _ = ev.problem_of_run(a.dir)
    if not problem.loop_is_layout:
        if sampling.noise_std or sampling.delay_s:
            raise ValueError(f"--sensor-noise, --sensor-delay-s: the {record['problem']} "
                             f"problem's loop is not a layout, so its controller is not "
                             f"re-simulated sampled")
        return None                     # --sample-rate-hz alone: the PLC's rate
    sim_rate = 1.0 / problem.dt_s
    if sampling.rate_hz > sim_rate * (1.0 + 1e-9) and not (sampling.noise_std
                                                          or sampling.delay_s):
        say(f"optiride: note: the PLC at {sampling.rate_hz:g} Hz samples faster than the "
            f"simulation's {sim_rate:g} Hz, so it is not re-simulated (the controller is "
            f"scored at {sim_rate:g} Hz)", sys.stderr)
        return None
    check = sampled_check(problem, ev.gains_vector(record["gains"], problem.gain_names),
                          sampling)
    record["sampled_check"] = check
    return check


def _export_plc(a, record):
    from optiride.study.interface import problem_class

    paths = problem_class(record["problem"]).write_plc(a.dir, record, a.plc)
    print(f"wrote {a.plc}/: " + ", ".join(paths) + " (PLC controller at "
          f"{record['controller']['sample_rate_hz']:g} Hz)",
          file=sys.stdout if a.output else sys.stderr)


# -- evaluate and compare ---------------------------------------------------------------

def evaluate_parser():
    p = _Parser(prog="optiride evaluate",
                description="score given gains without optimising, on a run's conditions "
                            "(RUN_DIR) or on a problem's (--problem P and its settings)")
    p.add_argument("dir", nargs="?", metavar="RUN_DIR",
                   help="score on this run's problem and compare with its front")
    p.add_argument("--problem", help="score on this problem instead: paper, grid, roll or sizing")
    p.add_argument("--gains", metavar="FILE",
                   help="gains file: an 'optiride export' record (json, toml, csv) or a "
                        "table NAME = VALUE")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                   help="one gain in natural units, angles in degrees or radians by the "
                        "name, as the report and evaluate show it (tf_kp_deg_per_ms2=4.5 "
                        "or tf_kp_rad_per_ms2=0.0785; repeatable; overrides --gains; gains "
                        "not given take the fixed-actuator ship's values, optiride.baseline: "
                        "feedback 0, actuators at mid-travel)")
    p.add_argument("--n-jobs", type=_n_jobs, default=-1, help="simulator threads (-1: all cores)")
    p.add_argument("--json", action="store_true", help="print the record as one JSON object")
    p.add_argument("--conditions-csv", metavar="FILE",
                   help="write the scores per condition (speed x sea state x heading) to "
                        "this CSV file")
    _problem_settings(p)
    _sampling_options(p, "evaluate")
    return p


def main_evaluate(argv):
    a = evaluate_parser().parse_args(argv)
    _resolve_sea_settings(a)
    from optiride.study import evaluate as ev

    if (a.dir is None) == (a.problem is None):
        raise ValueError("evaluate: give a run folder or --problem P (one of them)")
    if a.dir is not None:
        given = {t.split("=")[0] for t in argv if t.startswith("--")}
        settings = sorted(given - {"--gains", "--set", "--n-jobs", "--json", "--conditions-csv",
                                   "--sample-rate-hz",
                                   "--sensor-noise", "--sensor-delay-s", "--noise-seed"})
        if settings:
            raise ValueError(f"evaluate RUN_DIR scores on the run's own conditions; "
                             f"{', '.join(settings)} go with --problem")
    if a.conditions_csv is not None:
        from optiride.study.outpath import check_file

        check_file(a.conditions_csv, "--conditions-csv")   # refused before the work is done
    from_file = ev.read_gains_file(a.gains) if a.gains else {}
    assigned = ev.parse_assignments(a.set)
    given = {**from_file, **assigned}
    if a.dir is not None:
        problem, _ = ev.problem_of_run(a.dir, n_jobs=a.n_jobs)
    else:
        problem = _problem_from_args(a)
    gains, not_given = ev.problem_gains(given, problem)
    from optiride.plausibility import check_gain_values

    check_gain_values(assigned, problem, "--set")
    check_gain_values({k: v for k, v in from_file.items() if k not in assigned}, problem,
                      f"--gains {a.gains}:")
    sampling = _sampling_from_args(a, argv, 1.0 / problem.dt_s)
    if sampling is not None:
        if not problem.loop_is_layout:
            raise ValueError(f"--sample-rate-hz, --sensor-noise, --sensor-delay-s: the "
                             f"{problem.config['problem']} problem's loop is not a layout, so "
                             f"its controller is not re-simulated sampled")
        sampling.check(problem.simulator.layout, problem.dt_s,
                       record_s=_record_s(problem.config))
    if a.dir is None:
        _warn_settings(problem)                          # every input checked: warn, go on
    record = ev.evaluate_gains(problem, gains, run_dir=a.dir, not_given=not_given)
    if sampling is not None:
        from optiride.study.sampled import sampled_check

        record["sampled_check"] = sampled_check(problem, gains, sampling)
    if a.conditions_csv is not None:
        from optiride.study.condition_table import table_csv
        from optiride.study.outpath import write_text

        write_text(a.conditions_csv, table_csv(record["per_condition"]), "--conditions-csv")
    if a.json:
        print(json.dumps(record, indent=2, allow_nan=False))
    else:
        sys.stdout.write(ev.render_text(record))
    return 0


def compare_parser():
    p = _Parser(prog="optiride compare",
                description="compare the fronts of runs: hypervolumes on a common "
                            "reference point, the best of each objective")
    p.add_argument("dirs", nargs="+", metavar="RUN_DIR", help="two or more run folders")
    p.add_argument("--plot", metavar="FILE.png", help="write the fronts overlaid to this PNG")
    p.add_argument("--json", action="store_true", help="print the record as one JSON object")
    return p


def main_compare(argv):
    a = compare_parser().parse_args(argv)
    from optiride.study import compare as cmp

    if a.plot:
        cmp.check_figure_path(a.plot)
    record = cmp.compare(a.dirs)
    for line in record["warnings"]:                     # beside the table: on stderr
        say(f"optiride: warning: {line}", sys.stderr)
    if a.plot:
        cmp.compare_figure(a.plot, a.dirs)
        record["figure"] = str(a.plot)
    if a.json:
        print(json.dumps(record, indent=2, allow_nan=False))
    else:
        sys.stdout.write(cmp.render_text(record))
        if a.plot:
            print(f"wrote {a.plot}")
    return 0


def _histories_count(text):
    """N >= 0, or "all" -> None."""
    return None if text == "all" else _integer(0)(text)


def report_parser():
    p = _Parser(prog="optiride report",
                description="one self-contained HTML page (works offline) of one or more runs")
    p.add_argument("dirs", nargs="+", metavar="DIR", help="run folders (overlaid)")
    p.add_argument("-o", "--output",
                   help="page to write (default DIR/report.html for one run, else ./report.html)")
    p.add_argument("--histories", type=_histories_count, default=10, metavar="N|all",
                   help="time histories of the N solutions nearest the knee (default 10) "
                        "and of the best one in each objective")
    p.add_argument("--history-rate-hz", type=_number(positive=True), default=10.0,
                   help="sample rate of the stored histories [Hz] (default 10)")
    p.add_argument("--history-window-s", type=_number(positive=True), default=120.0,
                   help="length of the stored histories [s] (default 120)")
    p.add_argument("--n-jobs", type=_n_jobs, default=-1, help="simulator threads (-1: all cores)")
    return p


def main_report(argv):
    a = report_parser().parse_args(argv)
    from optiride.study.report import write_report

    out = write_report(a.dirs, a.output, histories=a.histories,
                       history_rate_hz=a.history_rate_hz, history_window_s=a.history_window_s,
                       n_jobs=a.n_jobs)
    print(f"wrote {out} ({out.stat().st_size / 1e6:.2f} MB): open it in a browser, no "
          f"server needed")
    return 0


COMMANDS = {
    "run": "run a genetic optimisation, or --resume one (the default command)",
    "inspect": "summarise a run's front and draw its plots",
    "export": "pick a solution of a run and write its controller",
    "evaluate": "score given gains (a file or NAME=VALUE) on a run's or a problem's conditions",
    "compare": "compare the fronts of two or more runs",
    "report": "write a self-contained HTML page to explore one or more runs",
    "seakeeping": "strip-theory RAOs and significant amplitudes of a hull (or: seakeeping rao)",
    "vessel": "vessel show V [--json]: the ship as resolved, every value and its source",
}


def main_seakeeping(argv):
    from optiride.hydro.cli import main_seakeeping as run

    return run(argv)


def main_vessel(argv):
    from optiride.vessel_show import main as run

    return run(argv)


def _usage():
    lines = ["usage: optiride COMMAND [options]   (optiride COMMAND --help for its options;"
             " optiride --version)",
             "", "commands:"]
    lines += [f"  {name:<10} {text}" for name, text in COMMANDS.items()]
    from optiride.sea_settings import SETTINGS

    d = SETTINGS["default"]
    lines += ["", "With no command, the options are those of 'run'; its defaults: "
              f"--problem paper (40 kn, SSN5, head seas), --gens {DEFAULT_GENS}, --pop "
              f"{DEFAULT_POP}, --algorithm nsga2, --settings default: --seeds {d.n_seeds} "
              f"wave realisations of --duration {d.duration_s:g} s after --transient "
              f"{d.transient_s:g} s at dt {d.dt_s:g} s, the sea periodic on the "
              f"{d.sea_period}, --max-amp-limit "
              "and --max-rate-limit 0.2 (fractions of the time steps), --n-jobs -1 (all "
              "cores), --out runs/<problem>-<time>."]
    return "\n".join(lines)


def _stdout_gone():
    """True if standard output is a pipe whose reader has closed it (poll says POLLERR)."""
    import select

    try:
        poller = select.poll()
        poller.register(sys.stdout.fileno(), select.POLLOUT)
        return any(ev & (select.POLLERR | select.POLLHUP) for _, ev in poller.poll(0))
    except (AttributeError, OSError, ValueError):
        return False


def _error_text(exc):
    """One line for an error: an ``OSError`` as "PATH: what happened" (not Python's
    "[Errno 21] Is a directory: 'PATH'"); anything else as its message."""
    if isinstance(exc, OSError) and exc.strerror:
        what = exc.strerror[0].lower() + exc.strerror[1:]
        if exc.filename is not None:
            target = f" -> {exc.filename2}" if exc.filename2 is not None else ""
            return f"{exc.filename}{target}: {what}"
        return what
    return str(exc)


def main(argv=None):
    """The ``optiride`` command; returns the exit status (0 done, 1 interrupted run,
    2 bad input or unusable files, 3 cluster failure, 130 Ctrl-C before a run). A reader
    that leaves early (``optiride evaluate ... | true``, ``| head``) is not a failure:
    the output stops quietly and the status is 0.
    Called without ``argv`` (the process's command line), a run saved "finished" makes
    the process ignore later stop signals, so that it exits 0 (``study.signals``)."""
    if argv is None:    # the process's own command: a late signal cannot fail a finished run
        from optiride.study.signals import linger_after_finish

        linger_after_finish()
    argv = sys.argv[1:] if argv is None else list(argv)
    import warnings

    from optiride.plausibility import PlausibilityWarning, show_warnings_as_lines

    with warnings.catch_warnings():    # odd-but-possible inputs: one line each on stderr
        warnings.simplefilter("always", PlausibilityWarning)
        warnings.showwarning = show_warnings_as_lines(sys.stderr)
        return _main(argv)


def _main(argv):
    commands = {"run": main_run, "inspect": main_inspect, "export": main_export,
                "evaluate": main_evaluate, "compare": main_compare,
                "report": main_report, "seakeeping": main_seakeeping,
                "vessel": main_vessel}
    try:
        if argv and argv[0] in ("-h", "--help", "help"):
            print(_usage())
            return 0
        if argv and argv[0] in ("-V", "--version"):
            from optiride import __version__

            print(f"optiride {__version__}")
            return 0
        command = commands.get(argv[0], None) if argv else None
        code = command(argv[1:]) if command else main_run(argv)
        sys.stdout.flush()        # a reader that left: said here, not at interpreter exit
        return code
    except BrokenPipeError as exc:
        if not _stdout_gone():     # a pipe of the back-end's, not our reader: a failure
            say(f"optiride: error: {' '.join(_error_text(exc).split())}", sys.stderr)
            return 2
        from optiride.study.signals import _silence

        _silence(sys.stdout)       # the reader left (| head, | true): its choice
        return 0
    except (ValueError, OSError) as exc:
        say(f"optiride: error: {' '.join(_error_text(exc).split())}", sys.stderr)
        return 2
    except KeyboardInterrupt:
        say("optiride: interrupted", sys.stderr)
        return 130
    except RuntimeError as exc:  # the distributed engine failed; the run kept its checkpoint
        if type(exc).__name__ != "ClusterError":
            raise
        say(f"optiride: error: {' '.join(str(exc).split())} (the run kept its "
            f"checkpoint: --resume it)", sys.stderr)
        return 3


if __name__ == "__main__":
    sys.exit(main())
