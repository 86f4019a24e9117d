"""One README command under two installed revisions of optiride, in alternation.

A study's wall time on this shared machine moves by a third from one minute to the
next, so two revisions are compared by running the same command under each in turn,
``--rounds`` times (A, B, A, B, ...), each in a process of its own with its own kernel
cache (warmed first), and reporting both sets of times and the ratio of their best and
of their medians. Each side is a Python interpreter with that revision installed and the
revision's ``run_pareto.py``:

    git worktree add /tmp/old REV && python -m venv /tmp/venv-old \\
        && /tmp/venv-old/bin/pip install -e /tmp/old
    python bench/bench_revisions.py --a /tmp/venv-old/bin/python:/tmp/old/run_pareto.py \\
        --b python:run_pareto.py [--rounds 3] [--json] [--save PATH] -- --problem grid \\
        --pop 100 --gens 100 --n-jobs -1
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

WARM = ["--gens", "1", "--pop", "8", "--duration", "20", "--transient", "5", "--seeds", "1"]


def _side(text):
    python, _, runner = text.partition(":")
    if not python or not runner:
        raise SystemExit(f"bench_revisions: give PYTHON:RUN_PARETO, got {text!r}")
    return python, runner


def _run(python, runner, argv, out, cache):
    env = dict(os.environ, OPTIRIDE_KERNEL_CACHE=cache)
    t0 = time.perf_counter()
    done = subprocess.run([python, runner, "run", *argv, "--out", out, "--quiet"], env=env,
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    if done.returncode != 0:
        raise SystemExit(f"bench_revisions: {runner} exited {done.returncode}: "
                         f"{done.stderr.strip()[-400:]}")
    return wall


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--a", required=True, metavar="PYTHON:RUN_PARETO", help="the baseline")
    ap.add_argument("--b", required=True, metavar="PYTHON:RUN_PARETO", help="the candidate")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--save", metavar="PATH")
    ap.add_argument("command", nargs="*", help="the run's arguments (after --)")
    a = ap.parse_args(argv)
    sides = {"a": _side(a.a), "b": _side(a.b)}
    times = {"a": [], "b": []}
    loads = []
    with tempfile.TemporaryDirectory() as tmp:
        problem = a.command[a.command.index("--problem") + 1] if "--problem" in a.command else "paper"
        for k, (py, runner) in sides.items():          # warm each side's kernel cache
            cache = str(Path(tmp) / f"cache-{k}")
            _run(py, runner, ["--problem", problem, *WARM], str(Path(tmp) / f"warm-{k}"), cache)
        for r in range(a.rounds):
            for k, (py, runner) in sides.items():
                loads.append(os.getloadavg()[0])
                times[k].append(_run(py, runner, a.command, str(Path(tmp) / f"{k}{r}"),
                                     str(Path(tmp) / f"cache-{k}")))
    result = {"command": "optiride run " + " ".join(a.command), "a": a.a, "b": a.b,
              "wall_s": times, "best_a_over_b": min(times["a"]) / min(times["b"]),
              "median_a_over_b": statistics.median(times["a"]) / statistics.median(times["b"]),
              "load_average_1min": [min(loads), max(loads)]}
    text = json.dumps(result, indent=2)
    if a.save:
        Path(a.save).write_text(text + "\n")
    if a.json:
        print(text)
    else:
        for k in ("a", "b"):
            print(f"{k}: {', '.join(f'{t:.1f}' for t in times[k])} s  ({sides[k][1]})")
        print(f"a / b: best {result['best_a_over_b']:.3f}, median {result['median_a_over_b']:.3f}"
              f"  (load {min(loads):.1f}-{max(loads):.1f})")


if __name__ == "__main__":
    main()
