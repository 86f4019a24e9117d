"""NSGA-II's survival, tournament and duplicate check with each member read once.

pymoo reads a population through ``Population.get``, which for every member evaluates
each property twice (``hasattr`` then ``getattr``) and looks up ``rank`` and
``crowding`` by raising ``AttributeError`` first; on populations of 64 and 128 that is
a good part of a generation outside the kernel. Here are pymoo 0.6.2's own steps with
the attributes read once per member, the same arithmetic and the same random draws:

* ``ColumnRankAndCrowding``: the survival (``Survival.do``, ``split_by_feasibility``,
  ``RankAndCrowding._do``);
* ``binary_tournament``: NSGA-II's tournament (``pymoo.algorithms.moo.nsga2``);
* ``x_of``: the design vectors the duplicate elimination compares;
* ``feasible``: the members' ``FEAS`` from their violations.

``operators()`` gives them as NSGA2's arguments. ``tests/test_nsga2_columns.py`` holds
runs with them to runs with pymoo's, member for member and random state for random
state.
"""

from __future__ import annotations

import numpy as np
from pymoo.core.population import Population
from pymoo.operators.selection.tournament import compare
from pymoo.operators.survival.rank_and_crowding import RankAndCrowding
from pymoo.util import default_random_state
from pymoo.util.dominator import Dominator
from pymoo.util.randomized_argsort import randomized_argsort


def operators():
    """NSGA2's keyword arguments for the operators of this module (the others, SBX and
    PM, are NSGA2's defaults)."""
    from pymoo.core.duplicate import DefaultDuplicateElimination
    from pymoo.operators.selection.tournament import TournamentSelection

    return {"survival": ColumnRankAndCrowding(),
            "selection": TournamentSelection(func_comp=binary_tournament),
            "eliminate_duplicates": DefaultDuplicateElimination(func=x_of)}


def x_of(pop):
    """The design vectors of ``pop``'s members (``pop.get("X")``)."""
    return np.array([ind.X for ind in pop])


def feasible(members, CV=None):
    """Each member's ``Individual.FEAS`` (its violation at most its ``cv_eps``) as a
    1-d bool array, from the violations ``CV`` (n, 1) if already read."""
    if CV is None:
        CV = np.array([ind.CV for ind in members])
    if CV.ndim != 2 or CV.shape[1] != 1:
        return np.array([ind.FEAS for ind in members], bool).reshape(-1)
    eps = np.array([ind.config.get("cv_eps", 0.0) for ind in members], dtype=float)
    return CV[:, 0] <= eps


def binary_tournament(pop, P, algorithm, **kwargs):
    """NSGA-II's binary tournament (pymoo's ``nsga2.binary_tournament``): the winner
    of each pair of ``P`` by constraint violation, then domination, then crowding
    distance, ties by the algorithm's random draws.

    The comparisons on arrays of the members' violations, objectives and crowding
    distances (each member read once); the ties then draw in the order of the pairs,
    as pymoo's loop draws them. Members without a crowding distance where one is
    compared go through pymoo's loop (``_tournament_loop``), as does any
    tournament type but domination and crowding."""
    n_tournaments, n_parents = P.shape
    if n_parents != 2:
        raise ValueError("Only implemented for binary tournament!")
    if algorithm.tournament_type != "comp_by_dom_and_crowding":
        return _tournament_loop(pop, P, algorithm)
    S = tournament_of(tournament_columns(pop), P, algorithm)
    return _tournament_loop(pop, P, algorithm) if S is None else S


def tournament_columns(pop):
    """What NSGA-II's tournament compares of each member of ``pop``: violations (n,),
    objectives (n, n_obj) and crowding distances (a list, None where a member has
    none)."""
    members = list(pop)
    return (np.array([ind.CV[0] for ind in members], dtype=float),
            np.array([ind.F for ind in members], dtype=float),
            [ind.data.get("crowding") for ind in members])


def tournament_of(columns, P, algorithm):
    """``binary_tournament`` (domination and crowding) on ``tournament_columns``: the
    winners (n, 1), or None when a compared member has no crowding distance."""
    cv, F, cd = columns
    n_tournaments = len(P)
    a, b = P[:, 0], P[:, 1]
    S = np.full(n_tournaments, np.nan)
    infeasible = (cv[a] > 0.0) | (cv[b] > 0.0)
    a_lt, b_lt = cv[a] < cv[b], cv[b] < cv[a]
    S[infeasible & a_lt] = a[infeasible & a_lt]
    S[infeasible & b_lt] = b[infeasible & b_lt]
    tie = infeasible & ~a_lt & ~b_lt
    better_a = (F[a] < F[b]).any(axis=1)
    better_b = (F[b] < F[a]).any(axis=1)
    dom_a = ~infeasible & better_a & ~better_b
    dom_b = ~infeasible & better_b & ~better_a
    S[dom_a], S[dom_b] = a[dom_a], b[dom_b]
    open_ = ~infeasible & ~dom_a & ~dom_b
    rows = np.flatnonzero(open_)
    if any(cd[a[i]] is None or cd[b[i]] is None for i in rows):
        return None
    crowd = np.array([np.nan if c is None else c for c in cd], dtype=float)
    c_gt, c_lt = crowd[a] > crowd[b], crowd[a] < crowd[b]
    S[open_ & c_gt] = a[open_ & c_gt]
    S[open_ & c_lt] = b[open_ & c_lt]
    tie |= open_ & ~c_gt & ~c_lt
    rs = algorithm.random_state
    for i in np.flatnonzero(tie):           # pymoo's compare: random_state.choice([a, b])
        S[i] = rs.choice([a[i], b[i]])
    return S[:, None].astype(int, copy=False)


def _tournament_loop(pop, P, algorithm):
    """pymoo's ``nsga2.binary_tournament``, pair by pair, each member's attributes
    read once per pair."""
    n_tournaments, n_parents = P.shape
    tournament_type = algorithm.tournament_type
    S = np.full(n_tournaments, np.nan)
    for i in range(n_tournaments):
        a, b = P[i, 0], P[i, 1]
        A, B = pop[a], pop[b]
        a_cv, a_f, b_cv, b_f = A.CV[0], A.F, B.CV[0], B.F
        rank_a, cd_a = A.data.get("rank"), A.data.get("crowding")
        rank_b, cd_b = B.data.get("rank"), B.data.get("crowding")
        if a_cv > 0.0 or b_cv > 0.0:
            S[i] = compare(a, a_cv, b, b_cv, method="smaller_is_better",
                           return_random_if_equal=True, random_state=algorithm.random_state)
        else:
            if tournament_type == "comp_by_dom_and_crowding":
                rel = Dominator.get_relation(a_f, b_f)
                if rel == 1:
                    S[i] = a
                elif rel == -1:
                    S[i] = b
            elif tournament_type == "comp_by_rank_and_crowding":
                S[i] = compare(a, rank_a, b, rank_b, method="smaller_is_better")
            else:
                raise Exception("Unknown tournament type.")
            if np.isnan(S[i]):
                S[i] = compare(a, cd_a, b, cd_b, method="larger_is_better",
                               return_random_if_equal=True,
                               random_state=algorithm.random_state)
    return S[:, None].astype(int, copy=False)


class ColumnRankAndCrowding(RankAndCrowding):
    """``RankAndCrowding`` (NSGA-II's crowding distance) reading each member once."""

    @default_random_state
    def do(self, problem, pop, *args, n_survive=None, random_state=None,
           return_indices=False, **kwargs):
        """Survivors of ``pop`` (pymoo's ``Survival.do``)."""
        if len(pop) == 0:
            return pop
        if n_survive is None:
            n_survive = len(pop)
        n_survive = min(n_survive, len(pop))
        if self.filter_infeasible and problem.has_constraints():
            members = list(pop)
            CV = np.array([ind.CV for ind in members])
            b = feasible(members, CV)
            feas, infeas = np.where(b)[0], np.where(~b)[0]
            infeas = infeas[np.argsort(CV[infeas, 0])]
            if len(feas) == 0:
                survivors = Population()
            else:
                survivors = self._do(problem, pop[feas], *args,
                                     n_survive=min(len(feas), n_survive),
                                     random_state=random_state, **kwargs)
            n_remaining = n_survive - len(survivors)
            if n_remaining > 0:
                survivors = Population.merge(survivors, pop[infeas[:n_remaining]])
        else:
            survivors = self._do(problem, pop, *args, n_survive=n_survive,
                                 random_state=random_state, **kwargs)
        if return_indices:
            h = {ind: k for k, ind in enumerate(pop)}
            return [h[s] for s in survivors]
        return survivors

    def _do(self, problem, pop, *args, random_state=None, n_survive=None, **kwargs):
        """Rank and crowding of the feasible members (pymoo's ``RankAndCrowding._do``)."""
        members = list(pop)
        F = np.array([ind.F for ind in members]).astype(float, copy=False)
        survivors = []
        fronts = self.nds.do(F, n_stop_if_ranked=n_survive)
        for k, front in enumerate(fronts):
            I = np.arange(len(front))  # noqa: E741
            if len(survivors) + len(I) > n_survive:
                n_remove = len(survivors) + len(front) - n_survive
                crowding_of_front = self.crowding_func.do(F[front, :], n_remove=n_remove)
                I = randomized_argsort(crowding_of_front, order="descending",  # noqa: E741
                                       method="numpy", random_state=random_state)
                I = I[:-n_remove]  # noqa: E741
            else:
                crowding_of_front = self.crowding_func.do(F[front, :], n_remove=0)
            for j, i in enumerate(front):       # Individual.set of a data key
                members[i].data["rank"] = k
                members[i].data["crowding"] = crowding_of_front[j]
            survivors.extend(front[I])
        return pop[survivors]
