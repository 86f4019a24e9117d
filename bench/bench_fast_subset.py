"""Time the fast test subset and check that it imports every module of optiride.

The fast subset is the README's command

    python -m pytest -m "not slow"

(tests/conftest.py makes every test marked subprocess, dask, browser or statistical
slow as well). This script runs exactly that command in a fresh process, ``--repeat``
times, and reports each wall and CPU time (user + system, of the process and its
children) beside the machine's load average (1-minute, before
and after: the machine may be shared), the tests passed, and the modules of the
``optiride`` package (``optiride/`` and ``problems/``) that the run never imported. It
exits 1 when a run fails or a module is left out. A warm kernel cache means that
``OPTIRIDE_KERNEL_CACHE`` (or its default folder) already holds the compiled kernels:
the first run fills it.

    python bench/bench_fast_subset.py                  # report
    python bench/bench_fast_subset.py --repeat 3 --save out.json

The module check loads this file as a pytest plugin (``-p bench_fast_subset``) that
writes the names of the imported ``optiride`` modules at the end of the session to the
file named by ``BENCH_FAST_SUBSET_MODULES``.
"""

import argparse
import json
import os
import platform
import resource
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COMMAND = ["-m", "pytest", "-m", "not slow", "-q", "-p", "no:cacheprovider"]
PACKAGES = {"optiride": ROOT / "optiride", "optiride.problems": ROOT / "problems"}
_OUT = "BENCH_FAST_SUBSET_MODULES"


_EXECUTED = set()


def _audit(event, args):
    # code run by exec() (runpy runs ``python -m optiride``'s __main__ so, and it
    # leaves no entry in sys.modules)
    if event == "exec" and hasattr(args[0], "co_filename"):
        _EXECUTED.add(args[0].co_filename)


def pytest_configure(config):
    """(plugin) Record the files of the code that exec() runs."""
    if os.environ.get(_OUT):
        sys.addaudithook(_audit)


def pytest_sessionfinish(session, exitstatus):
    """(plugin) Write the imported optiride modules (by name) and the files of the code
    exec() ran to $BENCH_FAST_SUBSET_MODULES; each pytest-xdist worker (a process of
    its own) to that name followed by ``.`` and its id, beside it."""
    path = os.environ.get(_OUT)
    if path:
        worker = os.environ.get("PYTEST_XDIST_WORKER")
        names = sorted(m for m in sys.modules if m == "optiride" or m.startswith("optiride."))
        Path(f"{path}.{worker}" if worker else path).write_text(
            json.dumps({"modules": names, "executed": sorted(_EXECUTED)}))


def package_modules():
    """Every module of the package: source path -> import name."""
    out = {}
    for package, folder in PACKAGES.items():
        for path in folder.rglob("*.py"):
            parts = list(path.relative_to(folder).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[str(path.resolve())] = ".".join([package, *parts])
    return out


def _touched(modules_file):
    """The modules that the run's processes (pytest's and its xdist workers') imported
    or exec()uted."""
    by_path = package_modules()
    out = set()
    for path in [modules_file, *modules_file.parent.glob(modules_file.name + ".*")]:
        record = json.loads(path.read_text())
        executed = (str(Path(f).resolve()) for f in record["executed"])
        out |= set(record["modules"]) | {by_path[p] for p in executed if p in by_path}
    return out


def run_once(modules_file):
    env = dict(os.environ, **{_OUT: str(modules_file)})
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(ROOT / "bench"),
                                                       env.get("PYTHONPATH")]))
    load_before = os.getloadavg()[0]
    cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, *COMMAND, "-p", "bench_fast_subset"], cwd=ROOT,
                          env=env, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
    summary = (proc.stdout.strip().splitlines() or [""])[-1]
    return {"wall_s": round(wall, 1), "cpu_s": round(cpu, 1), "load_1min_before": round(load_before, 2),
            "load_1min_after": round(os.getloadavg()[0], 2), "returncode": proc.returncode,
            "summary": summary.strip("= ")}, proc


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeat", type=int, default=2, help="runs of the subset (default %(default)s)")
    ap.add_argument("--save", type=Path, help="also write the JSON result to this file")
    args = ap.parse_args(argv)
    runs, imported = [], None
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(args.repeat):
            result, proc = run_once(Path(tmp) / "modules.json")
            runs.append(result)
            print(f"run {i + 1}: {result['wall_s']:.1f} s wall, {result['cpu_s']:.1f} s CPU, load {result['load_1min_before']:.2f}"
                  f" -> {result['load_1min_after']:.2f} "
                  f" (1-min average, {os.cpu_count()} cores): "
                  f"{result['summary']}", flush=True)
            if proc.returncode != 0:
                print(proc.stdout[-4000:], proc.stderr[-2000:], sep="\n")
                break
            imported = _touched(Path(tmp) / "modules.json")
    missing = sorted(set(package_modules().values()) - (imported or set()))
    print(f"modules of optiride not imported by the fast subset: {', '.join(missing) or 'none'}")
    git = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                         capture_output=True, text=True).stdout.strip()
    out = {"command": "python " + shlex.join(COMMAND[:4]), "runs": runs,
           "modules_total": len(package_modules()), "modules_missing": missing,
           "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                       "kernel_cache": os.environ.get("OPTIRIDE_KERNEL_CACHE", "(default)"),
                       "git_revision": git or None,
                       "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}}
    if args.save:
        args.save.write_text(json.dumps(out, indent=1) + "\n")
    return 0 if runs and all(r["returncode"] == 0 for r in runs) and not missing else 1


if __name__ == "__main__":
    sys.exit(main())
