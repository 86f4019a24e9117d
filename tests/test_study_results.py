"""optiride.study.results and checkpoint: hypervolume, exact CSV round trip, atomic files."""

import numpy as np
import pytest

from optiride.study.checkpoint import atomic_write_text, dumps
from optiride.study.results import csv_text, hypervolume, read_csv


def test_hypervolume_of_known_sets():
    ref = [100.0, 1.0, 1.0]
    assert hypervolume([[50.0, 0.5, 0.5]], ref) == pytest.approx(0.125)
    # two boxes 0.5 x 1 x 1 and 1 x 0.5 x 1 overlapping in 0.5 x 0.5 x 1: 0.75
    assert hypervolume([[50.0, 0.0, 0.0], [0.0, 0.5, 0.0]], ref) == pytest.approx(0.75)
    assert hypervolume([[120.0, 0.1, 0.1]], ref) == 0.0          # beyond the reference
    assert hypervolume(np.zeros((0, 3)), ref) == 0.0


def test_csv_round_trips_float64_exactly_and_refuses_nan(tmp_path):
    x = np.random.default_rng(0).standard_normal(50) * 10.0 ** np.arange(-25, 25)
    path = tmp_path / "t.csv"
    atomic_write_text(path, csv_text(["x"], [[v] for v in x]))
    cols, rows = read_csv(path)
    assert cols == ["x"] and np.array_equal([float(r[0]) for r in rows], x)
    with pytest.raises(ValueError, match="non-finite"):
        csv_text(["x"], [[float("nan")]])


def test_atomic_write_replaces_and_leaves_no_temporary_files(tmp_path):
    path = tmp_path / "f.txt"
    atomic_write_text(path, "old")
    atomic_write_text(path, "new")
    assert path.read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["f.txt"]
    assert path.stat().st_mode & 0o044                            # readable by others


def test_pymoo_decorated_functions_pickle_by_reference():
    import pickle

    from pymoo.algorithms.moo.nsga3 import comp_by_cv_then_random

    assert pickle.loads(dumps(comp_by_cv_then_random)) is comp_by_cv_then_random
