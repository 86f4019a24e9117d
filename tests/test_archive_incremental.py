"""The incremental archive and the cached history against the plain reference
(``optiride.study.archive_reference``): the same rows at every update, and a run's
front.csv, history.csv and resumed front byte for byte against a run made the plain
way (the reference archive and history row, pymoo's own NSGA-II operators)."""

import csv
import io

import numpy as np
import pytest

from optiride import study
from optiride.problems import make_problem
from optiride.study import archive, archive_reference, nsga2_columns, results
from optiride.study import run as run_module
from optiride.study.archive import update_rows
from optiride.study.archive_reference import (ReferenceArchiveCallback, reference_hypervolume,
                                              reference_update)


def _sequence(rng, n_gen, pop, n_var, n_obj, levels):
    """Offspring of ``n_gen`` generations: design vectors and objectives drawn on a
    coarse grid of ``levels`` values (so that ties, equal objectives of distinct
    designs and repeated designs all occur), a quarter infeasible."""
    out = []
    for _ in range(n_gen):
        X = rng.integers(0, levels, size=(pop, n_var)).astype(float)
        F = rng.integers(0, levels, size=(pop, n_obj)).astype(float)
        feas = rng.random(pop) > 0.25
        out.append((X, F, feas))
    return out


@pytest.mark.parametrize("seed,levels,cap", [(0, 4, 1000), (1, 6, 12), (2, 12, 30),
                                             (3, 30, 8), (4, 3, 5)])
def test_update_rows_equal_the_reference_at_every_generation(seed, levels, cap):
    rng = np.random.default_rng(seed)
    aX = aF = None
    changed = 0
    for X, F, feas in _sequence(rng, 60, 16, 3, 3, levels):
        ref = reference_update(aX, aF, X, F, feas, cap)
        got = update_rows(aX, aF, X, F, feas, cap)
        k = 0 if aX is None else len(aX)
        if got is None:                  # "unchanged": the reference keeps the archive
            np.testing.assert_array_equal(ref, np.arange(k))
        else:
            changed += 1
            np.testing.assert_array_equal(got, ref)
        allX = X if aX is None else np.concatenate([aX, X])
        allF = F if aF is None else np.concatenate([aF, F])
        if len(ref):
            aX, aF = allX[ref], allF[ref]
        assert aX is None or len(aX) <= cap
    assert changed > 5                   # the sequences do exercise the update


@pytest.mark.parametrize("seed,levels", [(0, 3), (1, 6), (2, 0), (3, 0)])
def test_non_dominated_equals_the_pairwise_comparisons(seed, levels):
    """The archive's and the candidates' survivors by the union's non-dominated sweep
    (``archive._non_dominated``) equal the plain pairwise comparisons
    (``archive._dominated_by``): archives of mutually non-dominated points (on a
    sphere, or on a coarse grid with equal objective vectors), candidates that
    dominate some, are dominated by some, tie with some; and with a NaN (the pairwise
    path itself)."""
    rng = np.random.default_rng(seed)

    def points(n):
        P = np.abs(rng.normal(size=(n, 3)))
        P /= np.linalg.norm(P, axis=1)[:, None]
        return np.round(P * levels) / levels if levels else P

    for _ in range(20):
        aF = points(200)
        aF = aF[~archive._dominated_by(aF, aF)]          # mutually non-dominated
        cF = np.concatenate([points(40) * rng.uniform(0.97, 1.03, size=(40, 1)),
                             aF[rng.integers(0, len(aF), 5)]])   # and exact ties
        new_ok = ~archive._dominated_by(cF, cF) & ~archive._dominated_by(cF, aF)
        old_ok = ~archive._dominated_by(aF, cF[new_ok])
        got_old, got_new = archive._non_dominated(aF, cF)
        np.testing.assert_array_equal(got_new, new_ok)
        np.testing.assert_array_equal(got_old, old_ok)
        _, alone = archive._non_dominated(None, cF)
        np.testing.assert_array_equal(alone, ~archive._dominated_by(cF, cF))
    assert new_ok.any() and not new_ok.all() and not old_ok.all()
    cF[0, 1] = np.nan
    got_old, got_new = archive._non_dominated(aF, cF)
    new_ok = ~archive._dominated_by(cF, cF) & ~archive._dominated_by(cF, aF)
    np.testing.assert_array_equal(got_new, new_ok)


def test_hypervolume_cache_gives_the_reference_bits():
    """history_row's hypervolume and best values equal the plain computation, through
    updates that change the archive and ones that leave it."""
    from types import SimpleNamespace

    rng = np.random.default_rng(5)
    cb = archive.ArchiveCallback(cap=40)
    reference = [1.0, 1.0, 1.0]
    same = 0
    for X, F, feas in _sequence(rng, 40, 16, 2, 3, 8):
        F = F / 10.0 + 0.05
        from pymoo.core.population import Population

        off = Population.new("X", X, "F", F, "G", np.where(feas, -1.0, 1.0)[:, None])
        algo = SimpleNamespace(off=off, pop_size=8, callback=cb)
        before = cb.archive
        cb.notify(algo)
        same += cb.archive is before
        got = results._archive_summary(algo, reference)
        Ff = archive.archive_objectives(algo)
        assert got[2] == reference_hypervolume(Ff, reference)
        assert got[1] == [float(v) for v in Ff.min(axis=0)] and got[0] == len(Ff)
    assert 0 < same < 40                 # both kinds of generation occurred


FAST = dict(duration_s=30.0, transient_s=10.0, n_seeds=1)
POP, GENS = 8, 24


def _run(folder, n_gen, plain, monkeypatch, cap_per_pop=2, resume=False):
    """A short run (``plain``: the reference archive and history row, pymoo's own
    NSGA-II operators)."""
    with monkeypatch.context() as m:
        m.setattr(archive, "ARCHIVE_CAP_PER_POP", cap_per_pop)   # the cap is reached
        if plain:
            m.setattr(archive, "ArchiveCallback", ReferenceArchiveCallback)
            m.setattr(nsga2_columns, "operators", dict)           # pymoo's own
            m.setattr(run_module, "history_row", archive_reference.reference_history_row)
        if resume:
            study.resume(folder, n_gen=n_gen, stream=False)
        else:
            study.start(folder, make_problem("paper", **FAST), pop_size=POP, n_gen=n_gen,
                        seed=3, checkpoint_every=5, stream=False, validation={"n_seeds": 0})


def _without_elapsed(text):
    """history.csv without its wall-clock column (``elapsed_s``), which no two runs
    share."""
    rows = list(csv.reader(io.StringIO(text)))
    j = rows[0].index("elapsed_s")
    return [r[:j] + r[j + 1:] for r in rows]


def test_run_files_equal_the_plain_code_path_byte_for_byte(tmp_path, monkeypatch):
    _run(tmp_path / "plain", GENS, True, monkeypatch)
    _run(tmp_path / "new", GENS, False, monkeypatch)
    _run(tmp_path / "resumed", GENS // 2, False, monkeypatch)
    _run(tmp_path / "resumed", GENS, False, monkeypatch, resume=True)
    plain_front = (tmp_path / "plain" / "front.csv").read_bytes()
    n_front = len(plain_front.splitlines()) - 1
    assert n_front == 2 * POP            # the archive reached its cap (and was thinned)
    plain_hist = _without_elapsed((tmp_path / "plain" / "history.csv").read_text())
    for name in ("new", "resumed"):
        assert (tmp_path / name / "front.csv").read_bytes() == plain_front, name
        assert _without_elapsed((tmp_path / name / "history.csv").read_text()) == plain_hist
    hv = [r[plain_hist[0].index("hypervolume")] for r in plain_hist[1:]]
    assert len(set(hv)) > 3              # the front moved during the run
