"""NSGA-II's mating, the evaluator and tell on arrays (``optiride.study.generation``)
do what pymoo's ``ask``, ``Evaluator.eval`` and ``tell`` do: after every generation
the pickled algorithm (population, archive, evaluator, random Generator, every
member's attributes) is the same bytes, on a test problem with ties, repeated designs
and infeasible members and on the paper problem's real generations; and the
constraint violations set at evaluation are pymoo's ``calc_cv``."""

import numpy as np
import pytest
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.individual import Individual, calc_cv
from pymoo.core.problem import Problem
from pymoo.core.termination import NoTermination

from optiride.study import generation
from optiride.study.archive import ArchiveCallback
from optiride.study.checkpoint import dumps
from optiride.study.nsga2_columns import operators


class Constrained(Problem):
    """Three objectives of six variables, three constraints (a third infeasible; none
    with ``constrained=False``), objectives on a grid of ``levels`` values (ties), and
    design variables on a grid of ``x_levels`` values, 0 for none (repeated designs,
    which the duplicate check drops and the mating then replaces)."""

    def __init__(self, levels, constrained=True):
        super().__init__(n_var=6, n_obj=3, n_ieq_constr=3 if constrained else 0,
                         xl=0.0, xu=1.0)
        self.levels, self.constrained = levels, constrained

    def _evaluate(self, X, out, *args, **kwargs):
        F = np.stack([X[:, 0], (1 - X[:, 0]) * (1 + X[:, 1:3].sum(1)),
                      X[:, 3] + X[:, 4] * (1 - X[:, 0])], axis=1)
        out["F"] = np.round(F * self.levels) / self.levels if self.levels else F
        if self.constrained:
            out["G"] = np.stack([X[:, 5] - 0.7, X[:, 4] - 0.9, 0.05 - X[:, 0]], axis=1)


def _pickles(algo, problem, n_gen, arrays, seed=4):
    """The pickled algorithm after each of ``n_gen`` generations, made with pymoo's
    ask, evaluator and tell (``arrays`` False) or ``generation``'s (the wall-clock time of
    the first ask left out)."""
    algo.setup(problem, seed=seed, termination=NoTermination())
    out = []
    for _ in range(n_gen):
        if arrays:
            pop = generation.ask(algo)
            generation.evaluate(algo, problem, pop)
            generation.tell(algo, pop)
        else:
            pop = algo.ask()
            algo.evaluator.eval(problem, pop, algorithm=algo)
            algo.tell(infills=pop)
        algo.start_time = 0.0          # (the first ask's wall clock, in every pickle)
        out.append(dumps(algo))
    return out


def _count_matings(monkeypatch):
    calls = []
    mate = generation._mate

    def counted(*args):
        calls.append(1)
        return mate(*args)

    monkeypatch.setattr(generation, "_mate", counted)
    return calls


@pytest.mark.parametrize("ops", ["columns", "pymoo"])
@pytest.mark.parametrize("pop_size,levels,constrained", [(16, 0, True), (64, 0, True),
                                                         (64, 8, True), (30, 3, True),
                                                         (20, 0, False)])
def test_the_same_pickled_algorithm_after_every_generation(monkeypatch, ops, pop_size,
                                                           levels, constrained):
    n_gen = 40
    kw = operators() if ops == "columns" else {}

    def algo():
        return NSGA2(pop_size=pop_size, callback=ArchiveCallback(), **kw)

    plain = _pickles(algo(), Constrained(levels, constrained), n_gen, arrays=False)
    matings = _count_matings(monkeypatch)
    arrays = _pickles(algo(), Constrained(levels, constrained), n_gen, arrays=True)
    for g, (a, b) in enumerate(zip(plain, arrays)):
        assert a == b, f"generation {g + 1}: the pickled algorithm differs"
    # the mating was redone for duplicates in some generations (the first generation
    # is the initial sampling, pymoo's own)
    assert len(matings) > n_gen - 1


def test_the_paper_problem_real_generations(monkeypatch):
    """The paper problem's simulator (a short record), the run's algorithm: the same
    pickled state after each of 12 generations of 16."""
    from optiride.problems import make_problem
    from optiride.study.run import make_algorithm

    def problem():
        return make_problem("paper", n_seeds=1, duration_s=20.0, transient_s=5.0, n_jobs=1)

    plain = _pickles(make_algorithm("nsga2", 16), problem(), 12, arrays=False, seed=3)
    arrays = _pickles(make_algorithm("nsga2", 16), problem(), 12, arrays=True, seed=3)
    for g, (a, b) in enumerate(zip(plain, arrays)):
        assert a == b, f"generation {g + 1}: the pickled algorithm differs"


def test_other_algorithms_take_pymoos_own_ask():
    """NSGA-III and SMS-EMOA (and NSGA-II before its initial population) go through
    pymoo's own ask; the run's NSGA-II, once initialised, through the arrays."""
    from optiride.study.run import make_algorithm

    problem = Constrained(0)
    for name in ("nsga2", "nsga3", "smsemoa"):
        algo = make_algorithm(name, 12)
        algo.setup(problem, seed=1, termination=NoTermination())
        assert not generation._pymoo_nsga2(algo), name
        pop = generation.ask(algo)
        generation.evaluate(algo, problem, pop)
        generation.tell(algo, pop)
        assert generation._pymoo_nsga2(algo) == (name == "nsga2"), name


@pytest.mark.parametrize("seed", range(4))
def test_violations_equal_pymoos_calc_cv(seed):
    """Random constraints (signs mixed, exact zeros, negative zeros, tiny and large
    values), with and without equality constraints: each member's CV as pymoo's
    ``Individual.CV`` computes it, bit for bit."""
    rng = np.random.default_rng(seed)
    n, k = 50, 1 + seed
    G = rng.normal(size=(n, k)) * 10.0 ** rng.integers(-12, 6, size=(n, k))
    G[rng.random((n, k)) < 0.2] = 0.0
    G[rng.random((n, k)) < 0.1] = -0.0
    for H in (None, rng.normal(size=(n, 2)) * 1e-4):
        members = [Individual() for _ in range(n)]
        for i, ind in enumerate(members):
            ind.G = G[i].copy()
            if H is not None:
                ind.H = H[i].copy()
        generation._set_violations(members)
        for i, ind in enumerate(members):
            want = np.array([calc_cv(G=G[i], H=None if H is None else H[i],
                                     config=ind.config)])
            assert ind._CV.dtype == want.dtype and ind._CV.shape == want.shape
            assert ind._CV.tobytes() == want.tobytes(), i
