"""The same settings give the same bits: straight runs of every algorithm, repeated in
separate processes, write byte-identical fronts; and no pymoo call of a run draws from
fresh entropy (``numpy.random.default_rng(None)``, what ``pymoo.util.default_random_state``
falls back to when a caller forgets to pass the algorithm's Generator:
``optiride.study.tournament``)."""

import hashlib
import subprocess
import sys

import numpy as np
import pytest

ALGORITHMS = ("nsga2", "nsga3", "smsemoa")
SEEDS = (1, 2, 6)
TINY = ["--pop", "8", "--gens", "8", "--duration", "20", "--transient", "5", "--seeds", "1",
        "--validation-seeds", "0", "--quiet"]


def test_no_pymoo_call_draws_fresh_entropy(monkeypatch):
    """Eight generations of each algorithm (pop 8: infeasible candidates tie on their
    constraint violation, the case pymoo's NSGA-III tournament drew from fresh entropy):
    every random draw comes from the algorithm's seeded Generator."""
    import inspect

    from pymoo.core.termination import NoTermination

    from optiride.problems import make_problem
    from optiride.study.run import make_algorithm

    original = np.random.default_rng
    unseeded = []

    def default_rng(seed=None):
        caller = inspect.stack()[1]
        if seed is None and "pymoo" in caller.filename:
            unseeded.append(caller.filename)
        return original(seed)

    monkeypatch.setattr(np.random, "default_rng", default_rng)
    for name in ALGORITHMS:
        problem = make_problem("paper", n_seeds=1, duration_s=20.0, transient_s=5.0, n_jobs=1)
        algo = make_algorithm(name, 8, problem.n_obj)
        algo.setup(problem, seed=6, termination=NoTermination())
        for _ in range(8):
            pop = algo.ask()
            algo.evaluator.eval(problem, pop, algorithm=algo)
            algo.tell(infills=pop)
        assert unseeded == [], f"{name}: {len(unseeded)} draws from fresh entropy"


def _front_digest(tmp_path, algorithm, seed, k, *extra):
    folder = tmp_path / f"{algorithm}-{seed}-{k}"
    subprocess.run([sys.executable, "-m", "optiride", "run", "--out", str(folder),
                    "--algorithm", algorithm, "--seed", str(seed), *TINY, *extra],
                   check=True, stdin=subprocess.DEVNULL, capture_output=True)
    return hashlib.sha256((folder / "front.csv").read_bytes()).hexdigest()


def _repeat(tmp_path, algorithm, seed, repeats):
    """Digests of front.csv of ``repeats`` straight runs, each in its own process (the
    second with two simulator threads: the thread count must not matter either)."""
    return {_front_digest(tmp_path, algorithm, seed, k,
                          "--n-jobs", "2" if k == 1 else "1") for k in range(repeats)}


@pytest.mark.subprocess
@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_repeated_runs_give_one_front(tmp_path, algorithm):
    """Two repeats of each algorithm, each in its own process, on seed 6 (6 processes of
    about 1.5 s: what a process adds, fresh OS entropy and its own kernel cache load;
    the three seeds are the ten in-process repeats below): one front each.
    (At these sizes pymoo's NSGA-III tournament drew fresh entropy but its ties did not
    change the front: the entropy test above and the next test are the ones that failed
    without ``optiride.study.tournament``.)"""
    assert len(_repeat(tmp_path, algorithm, 6, 2)) == 1, algorithm


@pytest.mark.subprocess
def test_nsga3_where_pymoo_tournament_parted_the_runs(tmp_path):
    """Settings where pymoo's own NSGA-III tournament made runs part (measured before
    the fix: 2 different fronts in 4 repeats; seed 6, pop 16, 10 generations of 60 s
    records): four repeats, one front (with the split measured, four agree by chance
    one time in eight), whether the simulator runs on one thread, two, or two worker
    processes."""
    settings = ["--pop", "16", "--gens", "10", "--duration", "60", "--transient", "10",
                "--seeds", "1", "--validation-seeds", "0", "--quiet", "--n-jobs", "1"]
    digests = set()
    ways = ([], ["--n-jobs", "2"], ["--backend", "processes", "--n-jobs", "2"], [])
    for k, way in enumerate(ways):              # (the last --n-jobs given wins)
        folder = tmp_path / f"r{k}"
        subprocess.run([sys.executable, "-m", "optiride", "run", "--out", str(folder),
                        "--algorithm", "nsga3", "--seed", "6", *settings, *way], check=True,
                       stdin=subprocess.DEVNULL, capture_output=True)
        digests.add(hashlib.sha256((folder / "front.csv").read_bytes()).hexdigest())
    assert len(digests) == 1


@pytest.mark.slow
@pytest.mark.parametrize("algorithm", ALGORITHMS)
def test_ten_repeats_give_one_front(tmp_path, algorithm):
    """Ten straight runs of each algorithm on three seeds, one front each (the bytes of
    front.csv, and of history.csv but its wall-clock column). In-process, through
    ``optiride.cli.main`` (90 runs in processes took about 11 minutes; the runs in
    separate processes are the test above): what parted the runs, a draw from fresh OS
    entropy, parts them within one process as well, and a run leaves no state behind
    that the next one reads."""
    from optiride.cli import main

    for seed in SEEDS:
        digests = set()
        for k in range(10):
            folder = tmp_path / f"{algorithm}-{seed}-{k}"
            assert main(["run", "--out", str(folder), "--algorithm", algorithm,
                         "--seed", str(seed), *TINY, "--n-jobs", "2" if k == 1 else "1"]) == 0
            history = [line.rpartition(",")[0] for line in     # less elapsed_s, a time
                       (folder / "history.csv").read_text().splitlines()]
            digests.add(hashlib.sha256((folder / "front.csv").read_bytes()
                                       + "\n".join(history).encode()).hexdigest())
        assert len(digests) == 1, (algorithm, seed)
