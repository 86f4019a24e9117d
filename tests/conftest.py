"""Shared fixtures for the core tests (tests/test_core_*.py).

Only session-scoped, read-only objects live here: the vessel is an immutable value
and building it once keeps the suite fast. Helpers that compare metrics are fixtures
too, so that test modules do not import from conftest.

Markers (registered in pyproject.toml, run with --strict-markers): a test marked
subprocess, dask, browser or statistical is also slow, so that the fast subset is
`python -m pytest -m "not slow"`.
"""

import importlib.util
import math
from pathlib import Path

import pytest

from optiride.simulate import METRICS
from optiride.vessel import default_vessel


SLOW_KINDS = ("subprocess", "dask", "browser", "statistical")


def pytest_configure(config):
    """The suite's processes (pytest-xdist's workers) share one compiled-kernel cache."""
    _lock_numba_cache_saves()


def _lock_numba_cache_saves():
    """Numba adds an entry to a function's on-disk cache in three steps: read the index,
    write the index with a new data file's name, write that data file (each write
    atomic). Two processes adding *different* signatures of one function at the same
    moment read the same index, choose the same name, and can leave the index naming one
    signature beside the other's machine code. Here each addition holds an exclusive
    lock (fcntl) on a file beside the index, so the two test workers take turns. (Two
    processes compiling the *same* signature write the same entry: harmless.)"""
    try:
        import fcntl

        from numba.core import caching
    except ImportError:               # no fcntl (not POSIX): nothing shared to guard
        return
    cls = caching.IndexDataCacheFile
    if getattr(cls.save, "locked", False):
        return
    save = cls.save

    def locked_save(self, key, data):
        with open(self._index_path + ".lock", "a") as fh:
            fcntl.flock(fh, fcntl.LOCK_EX)
            save(self, key, data)

    locked_save.locked = True
    cls.save = locked_save


@pytest.hookimpl(tryfirst=True)          # before -m deselects
def pytest_collection_modifyitems(config, items):
    """Every subprocess, dask, browser or statistical test is slow as well."""
    for item in items:
        if any(item.get_closest_marker(kind) for kind in SLOW_KINDS) \
                and not item.get_closest_marker("slow"):
            item.add_marker(pytest.mark.slow)


def _load_script(path, name=None):
    path = Path(path)
    spec = importlib.util.spec_from_file_location(name or path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def load_script():
    """``load_script(path, name=None)``: the Python file at ``path`` (a bench, example or
    docs script, outside the package) imported as a module of ``name`` (default: the
    file's stem), so a test can call its functions and its ``main(argv)`` in-process."""
    return _load_script


@pytest.fixture(scope="session")
def ferry():
    """The seed paper's 110 m ferry with T-foil and flaps (calibrated if the package
    ships a calibration; the core tests derive every expected number from the vessel
    they are given, so they hold for any calibration)."""
    return default_vessel()


@pytest.fixture(scope="session")
def bare_ferry(ferry):
    """The same hull without actuators (the paper's 'ship alone')."""
    return ferry.without_actuators()


def _metric_mismatches(a, b, rtol):
    """Names of metrics whose values differ by more than rtol relative to the larger
    magnitude (two exact zeros agree)."""
    bad = []
    for k in METRICS:
        x, y = float(a[k]), float(b[k])
        if not (math.isfinite(x) and math.isfinite(y)):
            bad.append((k, x, y, math.inf))
            continue
        scale = max(abs(x), abs(y))
        if abs(x - y) > rtol * scale:
            bad.append((k, x, y, abs(x - y) / scale))
    return bad


@pytest.fixture(scope="session")
def assert_metrics_match():
    """assert_metrics_match(a, b, rtol, label): every metric of METRICS agrees to rtol
    (relative to the larger of the two magnitudes); the message lists each offender."""
    def check(a, b, rtol, label=""):
        bad = _metric_mismatches(a, b, rtol)
        assert not bad, f"{label}: metrics differ beyond rtol={rtol:g}:\n" + "\n".join(
            f"  {k}: {x!r} vs {y!r} (rel {r:.3g})" for k, x, y, r in bad)
    return check
