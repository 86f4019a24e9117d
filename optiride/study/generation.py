"""NSGA-II's mating and pymoo's evaluator bookkeeping on arrays, for the run's loop.

pymoo makes a generation's offspring one ``Individual`` at a time: the tournament's
parents are gathered member by member, SBX's children become a Population that the
mutation, the repair and the duplicate check each read back (``Population.get``) and
write again (``Population.set``, which calls ``hasattr`` per member and key), and the
evaluator sets the objectives and constraints the same way; each member's constraint
violation is then computed on first read, one small array at a time. Here are the
same steps on the design vectors as arrays, with pymoo's own arithmetic (SBX's and
PM's ``_do``, the duplicate check's distances) and the same random draws in the same
order, and the Individuals made once at the end as pymoo makes them:

* ``ask(algorithm)``: ``algorithm.ask()`` of an NSGA-II with its default operators
  (``Mating`` of a binary ``TournamentSelection``, ``SBX``, ``PM``, ``NoRepair`` and
  the ``DefaultDuplicateElimination``), any other algorithm or operator through
  pymoo's own ``ask``;
* ``tell(algorithm, infills)``: ``algorithm.tell(infills=infills)`` with NSGA-II's
  optimum read member by member once;
* ``evaluate(algorithm, problem, pop)``: ``algorithm.evaluator.eval(problem, pop,
  algorithm=algorithm)`` of pymoo's ``Evaluator``, which also sets each member's
  constraint violation (``Individual.CV``, pymoo's ``calc_cv`` of the default
  configuration, column by column) that it would compute on first read.

Nothing pickled changes class: the algorithm, its operators and its members are
pymoo's, in the same states. ``tests/test_generation.py`` holds both to pymoo's steps,
the pickled algorithm byte for byte after every generation.
"""

from __future__ import annotations

import math

import numpy as np
from pymoo.core.individual import Individual
from pymoo.core.population import Population
from pymoo.core.variable import get
from pymoo.util.misc import cdist, random_permutations

from .nsga2_columns import (binary_tournament, feasible, tournament_columns, tournament_of,
                            x_of)


_CLASSES = {}


def _classes():
    """pymoo's classes that ``_pymoo_nsga2`` checks (imported once)."""
    if not _CLASSES:
        from pymoo.algorithms.moo.nsga2 import NSGA2, binary_tournament as pymoo_tournament
        from pymoo.core.duplicate import DefaultDuplicateElimination, default_attr
        from pymoo.core.mating import Mating
        from pymoo.core.repair import NoRepair
        from pymoo.operators.crossover.sbx import SBX
        from pymoo.operators.mutation.pm import PM
        from pymoo.operators.selection.tournament import TournamentSelection

        _CLASSES.update(NSGA2=NSGA2, Mating=Mating, NoRepair=NoRepair, SBX=SBX, PM=PM,
                        TournamentSelection=TournamentSelection,
                        DefaultDuplicateElimination=DefaultDuplicateElimination,
                        tournaments=(binary_tournament, pymoo_tournament),
                        attrs=(x_of, default_attr))
    return _CLASSES


def _pymoo_nsga2(algorithm):
    """Whether ``algorithm`` is an initialised NSGA-II with the operators ``ask``
    follows step by step (anything else takes pymoo's ``ask``)."""
    c = _classes()
    if type(algorithm) is not c["NSGA2"] or not algorithm.is_initialized:
        return False
    m = getattr(algorithm, "mating", None)
    if type(m) is not c["Mating"]:
        return False
    sel, cx, mut, rep, dup = (m.selection, m.crossover, m.mutation, m.repair,
                              m.eliminate_duplicates)
    return (type(sel) is c["TournamentSelection"] and sel.pressure == 2
            and sel.func_comp in c["tournaments"]
            and type(cx) is c["SBX"] and cx.n_parents == 2 and cx.n_offsprings == 2
            and type(mut) is c["PM"] and type(rep) is c["NoRepair"]
            and type(dup) is c["DefaultDuplicateElimination"] and dup.func in c["attrs"]
            and all(op.vtype is None and op.repair is None for op in (sel, cx, mut, rep))
            and len(algorithm.pop) > 0)


def ask(algorithm):
    """The next generation's offspring (a Population, or None when the mating made
    none and the algorithm is set to terminate): ``algorithm.ask()``, on arrays for
    pymoo's NSGA-II (module docstring)."""
    if not _pymoo_nsga2(algorithm):
        return algorithm.ask()
    m, problem, rs = algorithm.mating, algorithm.problem, algorithm.random_state
    pop = algorithm.pop
    X = x_of(pop)                                  # each member's X read once
    n_off = algorithm.n_offsprings
    off = X[:0]
    n_infills = 0
    # pymoo's InfillCriterion.do: mate, repair, drop duplicates, until n_off are made
    columns = None                                  # the tournament's, read once
    if algorithm.tournament_type == "comp_by_dom_and_crowding":
        columns = tournament_columns(pop)
    while len(off) < n_off:
        new = _mate(algorithm, problem, pop, X, n_off - len(off), rs, columns)
        new = _unique(new, m.eliminate_duplicates.epsilon, X, off)
        if len(off) + len(new) > n_off:
            new = new[:n_off - len(off)]
        off = np.concatenate([off, new]) if len(off) else new
        n_infills += 1
        if n_infills >= m.n_max_iterations:
            break
    if len(off) == 0:                           # GeneticAlgorithm._infill
        algorithm.termination.force_termination = True
        return None
    n_iter = algorithm.n_iter
    members = []
    for x in off:                              # Population.new("X", ...), then infill's
        ind = Individual()                     # set("n_gen"), set("n_iter")
        ind.X = x.copy()
        ind.data["n_gen"] = n_iter
        ind.data["n_iter"] = n_iter
        members.append(ind)
    return Population.create(*members)


def tell(algorithm, infills):
    """``algorithm.tell(infills=infills)``: pymoo's ``advance`` (survival, optimum,
    termination, display, callback, the iteration count) with NSGA-II's optimum
    (``NSGA2._set_optimum``) read member by member once (``_set_optimum``); any other
    algorithm, or one that keeps pymoo's history, through pymoo's own ``tell``."""
    a = algorithm
    if not _pymoo_nsga2(a) or a.save_history:
        return a.tell(infills=infills)
    a.off = infills                                   # Algorithm.advance
    val = a._advance(infills=infills)
    if val is None or val:                            # Algorithm._post_advance
        _set_optimum(a)
        a.termination.update(a)
        a.display(a)
        a.callback(a)
        a.n_iter += 1
    if a.termination.has_terminated():
        a.finalize()
        ret = a.result()
    else:
        ret = a.opt
    if a.archive is not None and infills is not None:
        a.archive = a.archive.add(infills)
    return ret


def _set_optimum(algorithm):
    """NSGA2._set_optimum: the population's first front if it has a feasible member,
    else its least infeasible member."""
    pop = algorithm.pop
    members = list(pop)
    CV = np.array([ind.CV for ind in members])
    if not np.any(feasible(members, CV)):
        algorithm.opt = pop[[np.argmin(CV)]]
    else:
        algorithm.opt = pop[np.array([ind.data.get("rank") for ind in members]) == 0]


def _mate(algorithm, problem, pop, X, n_offsprings, rs, columns=None):
    """Mating._do on arrays: the design vectors (n, n_var) of the children of
    ``ceil(n_offsprings / 2)`` tournaments' pairs after SBX and PM. ``columns``: the
    population's ``tournament_columns`` (None: the selection's own comparison)."""
    m = algorithm.mating
    sel, cx, mut = m.selection, m.crossover, m.mutation
    n_matings = math.ceil(n_offsprings / cx.n_offsprings)
    # TournamentSelection._do
    n_random = n_matings * cx.n_parents * sel.pressure
    n_perms = math.ceil(n_random / len(pop))
    P = random_permutations(n_perms, len(pop), random_state=rs)[:n_random]
    P = np.reshape(P, (n_matings * cx.n_parents, sel.pressure))
    S = None if columns is None else tournament_of(columns, P, algorithm)
    if S is None:
        S = sel.func_comp(pop, P, random_state=rs, algorithm=algorithm)
    S = np.reshape(S, (n_matings, cx.n_parents))
    # Crossover.do (parents' X as (n_parents, n_matings, n_var))
    Xpar = np.swapaxes(X[S], 0, 1)
    n_var = problem.n_var
    Xp = np.empty(shape=(cx.n_offsprings, n_matings, n_var), dtype=Xpar.dtype)
    prob = get(cx.prob, size=n_matings)
    cross = rs.random(n_matings) < prob
    if np.any(cross):
        Q = cx._do(problem, Xpar, random_state=rs, algorithm=algorithm)
        Xp[:, cross] = Q[:, cross]
    for k in np.flatnonzero(~cross):            # n_offsprings == n_parents: the parents
        Xp[:, k] = np.copy(Xpar[np.arange(cx.n_parents), k])
    Xp = Xp.reshape(-1, Xpar.shape[-1])
    # Mutation.do (in place: the mutated members take PM's rows)
    Xm = mut._do(problem, Xp.copy(), random_state=rs, algorithm=algorithm)
    n_mut = len(Xp)
    do_mut = rs.random(size=n_mut) <= get(mut.prob, size=n_mut)
    Xp[do_mut] = Xm[do_mut]
    return Xp                                   # (NoRepair sets the same values)


def _unique(new, eps, X, off):
    """DefaultDuplicateElimination.do(new, pop, off) on design vectors: ``new`` without
    the rows within ``eps`` of an earlier row of itself, of the population's ``X`` or
    of the offspring ``off`` made so far."""
    if len(new) == 0:
        return new
    D = cdist(new, new)
    D[np.triu_indices(len(new))] = np.inf
    new = new[~_close(D, eps)]
    for other in (X, off):
        if len(other) > 0:
            if len(new) == 0:
                break
            new = new[~_close(cdist(new, other), eps)]
    return new


def _close(D, eps):
    D[np.isnan(D)] = np.inf
    return np.any(D <= eps, axis=1)


_DEFAULT_CV_CONFIG = Individual.default_config()


def _default_cv_config(config):
    """Whether an Individual's CV ``config`` is pymoo's default (cached, sums of the
    positive parts, no scale or power)."""
    return config is not None and config == _DEFAULT_CV_CONFIG


def _violations(G, H, n):
    """pymoo's ``calc_cv`` (default configuration) of ``n`` members' inequality and
    equality constraints ``G``, ``H`` ((n, k) arrays or None), as (n,) floats: the sum
    of ``max(0, g)`` plus the sum of ``max(0, |h| - 1e-4)``, each 0 without
    constraints."""
    def part(C, eps):
        if C is None or C.ndim != 2 or C.shape[1] == 0:
            return np.zeros(n)
        return np.sum(np.maximum(0.0, C - eps), axis=1)

    ieq = part(G, 0.0)
    eq = part(None if H is None else np.abs(H), 1e-4)
    return ieq + eq


#: Individual's properties whose setter only sets ``_<name>`` (pymoo 0.6.2)
_PLAIN_SETTERS = ("X", "F", "G", "H")


def evaluate(algorithm, problem, pop):
    """``algorithm.evaluator.eval(problem, pop, algorithm=algorithm)`` of pymoo's
    ``Evaluator`` with the values set column by column, and each evaluated member's
    constraint violation set as pymoo would compute it on first read; any other
    evaluator through its own ``eval``. Returns ``pop``."""
    from pymoo.core.evaluator import Evaluator

    ev = algorithm.evaluator
    if type(ev) is not Evaluator or ev.callback or not isinstance(pop, Population):
        return ev.eval(problem, pop, algorithm=algorithm)
    values_of = ev.evaluate_values_of
    members = list(pop)
    if ev.skip_already_evaluated:
        todo = [ind for ind in members if not all(e in ind.evaluated for e in values_of)]
    else:
        todo = members
    if todo:
        X = np.array([ind.X for ind in todo])
        out = problem.evaluate(X, return_values_of=values_of, return_as_dictionary=True,
                               algorithm=algorithm)
        for key, values in out.items():
            if values is None:
                continue
            iterable = hasattr(values, "__len__") and not isinstance(values, str)
            if iterable and len(values) != len(todo):
                raise Exception("Population Set Attribute Error: Number of values and "
                                "population size do not match!")
            if isinstance(values, np.ndarray) and values.ndim >= 2:
                rows = [row.copy() for row in values]   # (each row a view: copied)
            else:
                rows = [values[i] if iterable else values for i in range(len(todo))]
                rows = [v.copy() if isinstance(v, np.ndarray) and not v.flags["OWNDATA"]
                        else v for v in rows]
            if key in _PLAIN_SETTERS:                 # Individual.set: the property's
                slot = "_" + key                      # setter, which sets _<key>
                for ind, v in zip(todo, rows):
                    ind.__dict__[slot] = v
            elif hasattr(Individual, key):
                for ind, v in zip(todo, rows):
                    setattr(ind, key, v)
            else:
                for ind, v in zip(todo, rows):
                    ind.data[key] = v
        keys = out.keys()
        for ind in todo:
            ind.evaluated.update(keys)
        _set_violations(todo)
    ev.n_eval += len(todo)
    return pop


def _set_violations(members):
    """Each member's ``_CV`` as ``Individual.CV`` computes it on first read (left to
    that read for members of another CV configuration, already holding one, or with
    constraints that are not 1-d float arrays of one length)."""
    rows = [ind for ind in members if ind._CV is None and _default_cv_config(ind.config)]
    if not rows:
        return
    G = _stacked([ind.G for ind in rows])
    H = _stacked([ind.H for ind in rows])
    if G is False or H is False:
        return
    cv = _violations(G, H, len(rows))
    for ind, v in zip(rows, cv):
        ind._CV = np.array([v])


def _stacked(values):
    """1-d float64 arrays of one length as rows of an (n, k) array; None if all are
    None; False for anything else."""
    if all(v is None for v in values):
        return None
    first = values[0]
    if not isinstance(first, np.ndarray) or first.ndim != 1 or first.dtype != np.float64:
        return False
    k = len(first)
    if any(type(v) is not np.ndarray or v.shape != (k,) or v.dtype != np.float64
           for v in values):
        return False
    return np.array(values).reshape(len(values), k)
