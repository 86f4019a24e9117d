"""The external archive of a run: every feasible non-dominated solution found so far.

A population-based optimiser keeps at most its population: when the non-dominated set
outgrows it, crowding or reference directions drop members, and the run's front (and
its hypervolume) can shrink. The archive does not: after every generation the
evaluated individuals are merged into it and only the feasible, mutually
non-dominated ones are kept (duplicates of a design vector once). Its hypervolume
never falls, since a point leaves the archive only for one that dominates it.

It lives in the pymoo algorithm as its callback (``ArchiveCallback``), so it is pickled
with the algorithm in every checkpoint and a resumed run continues it exactly; front.csv
is the archive (``optiride.study.results.front_of``).

The archive is bounded: with three continuous objectives the non-dominated set grows
without end (8 000 solutions after 1000 generations of 64 in the default run, where
saving the state every generation then took 1.6 s of the 1.7 s a generation cost). Past
``ARCHIVE_CAP_PER_POP`` times the population, the most crowded solutions (smallest
crowding distance, extremes kept) are dropped: the hypervolume never falls until the
archive first reaches its cap, and afterwards can fall only by what a crowded point
alone covered.
"""

from __future__ import annotations

import copy

import numpy as np
from pymoo.core.callback import Callback
from pymoo.core.population import Population
from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

#: The archive keeps at most this many times the population size.
ARCHIVE_CAP_PER_POP = 5


def _kept(X, F, feas):
    """Indices (sorted) of the feasible, mutually non-dominated rows of (X, F), one per
    distinct design vector (its first occurrence)."""
    rows = np.flatnonzero(feas)
    if len(rows) == 0:
        return rows
    _, first = np.unique(X[rows], axis=0, return_index=True)
    rows = rows[np.sort(first)]
    keep = NonDominatedSorting().do(F[rows], only_non_dominated_front=True)
    return rows[np.sort(np.asarray(keep))]


def non_dominated_feasible(pop):
    """The feasible, mutually non-dominated members of a pymoo Population (one per
    distinct design vector), as a Population."""
    if pop is None or len(pop) == 0:
        return Population()
    feas = np.asarray(pop.get("FEAS"), bool).reshape(-1)
    keep = _kept(pop.get("X"), pop.get("F"), feas)
    return pop[keep] if len(keep) else Population()


def thinned(pop, cap, F=None):
    """``pop`` (mutually non-dominated) reduced to at most ``cap`` members, dropping the
    most crowded first (pymoo's crowding distance; the extremes have infinite distance
    and stay), recomputed after each removal; order kept. ``F``: its objectives, if
    already at hand."""
    return pop[_thinned_rows(pop.get("F") if F is None else F, cap)]


def _thinned_rows(F, cap):
    from pymoo.operators.survival.rank_and_crowding.metrics import calc_crowding_distance

    keep = np.arange(len(F))
    while len(keep) > cap:
        cd = calc_crowding_distance(F[keep])
        n_drop = max(1, min(len(keep) - cap, len(keep) // 10))
        drop = np.argsort(cd, kind="stable")[:n_drop]
        keep = np.delete(keep, drop)
    return keep


def _dominated_by(A, B):
    """Whether each row of ``A`` (n, m) is dominated by some row of ``B`` (k, m):
    no worse in every objective and better in one (pymoo's and moocore's relation).
    Column by column: (n, k) comparisons, no (n, k, m) reduction."""
    if len(A) == 0 or len(B) == 0:
        return np.zeros(len(A), bool)
    le = np.ones((len(A), len(B)), bool)
    lt = np.zeros((len(A), len(B)), bool)
    for j in range(A.shape[1]):
        a, b = A[:, j, None], B[None, :, j]
        le &= b <= a
        lt |= b < a
    return (le & lt).any(axis=1)


def _non_dominated(aF, cF):
    """Which archive members (rows of ``aF``, mutually non-dominated, or None) and
    which candidates (rows of ``cF``) no row of the other set or of their own
    dominates: (old_ok, new_ok) bool arrays.

    The non-dominated points of the union (moocore's ``is_nondominated``, duplicates
    all kept: equal objective vectors do not dominate one another), its sweep
    O(n log n) for three objectives: the same sets as comparing the candidates with
    each other and with the archive, then the archive with the candidates that
    remain (``_dominated_by``), since dominance is transitive and no archive member
    dominates another. ``_dominated_by`` itself where an objective is not finite."""
    import moocore

    k = 0 if aF is None else len(aF)
    U = cF if k == 0 else np.concatenate([aF, cF])
    if U.shape[1] >= 2 and np.isfinite(U).all():
        nd = np.asarray(moocore.is_nondominated(U, keep_weakly=True), bool)
        return nd[:k], nd[k:]
    new_ok = ~_dominated_by(cF, cF)
    if k:
        new_ok &= ~_dominated_by(cF, aF)
    old_ok = ~_dominated_by(aF, cF[new_ok]) if k else np.zeros(0, bool)
    return old_ok, new_ok


def _equal_rows(A, B):
    """Whether each row of ``A`` (n, d) equals some row of ``B`` (k, d) (float ==)."""
    eq = np.ones((len(A), len(B)), bool)
    for j in range(A.shape[1]):
        eq &= A[:, j, None] == B[None, :, j]
    return eq.any(axis=1)


def update_rows(aX, aF, nX, nF, nfeas, cap):
    """The archive's update, incrementally: the rows kept of the archive (aX, aF, or
    None when it is empty; its members feasible, distinct and mutually non-dominated)
    followed by the new members (nX, nF, nfeas), as ascending indices into that
    concatenation, after the cap's thinning; None when the archive stays as it is.

    The same rows as merging and sorting the whole union
    (``optiride.study.archive_reference.reference_update``): only the new feasible
    members are compared, with the archive and with each other, since two archive
    members never dominate one another.

    Parameters
    ----------
    aX, aF : ndarray (k, n_var), (k, n_obj) or None
        The archive's design vectors and objectives.
    nX, nF : ndarray (n, n_var), (n, n_obj)
        The new members'.
    nfeas : ndarray (n,) of bool
        Which new members are feasible.
    cap : int
        The most members the archive keeps.

    Returns
    -------
    ndarray of int, or None
    """
    k = 0 if aX is None else len(aX)
    cand = np.flatnonzero(np.asarray(nfeas, bool))
    if len(cand) and k:                         # a design vector already in the archive
        same = _equal_rows(nX[cand], aX)
        cand = cand[~same]
    if len(cand) > 1:                           # a design vector twice: its first
        _, first = np.unique(nX[cand], axis=0, return_index=True)
        cand = cand[np.sort(first)]
    if len(cand) == 0:
        return _thinned_all(k, aF, cap)
    cF = nF[cand]
    old_ok, new_ok = _non_dominated(aF, cF)
    if not new_ok.any():
        return _thinned_all(k, aF, cap)
    cand, cF = cand[new_ok], cF[new_ok]
    old = np.flatnonzero(old_ok) if k else np.arange(0)
    keep = np.concatenate([old, k + cand])
    if len(keep) > cap:
        F = cF if k == 0 else np.concatenate([aF[old], cF])
        keep = keep[_thinned_rows(F, cap)]
    return keep


def _columns(pop):
    """(X, F, feasible) of a Population's members, each attribute read once per member
    (the values of ``pop.get("X")``, ``pop.get("F")`` and ``pop.get("FEAS")``, which
    evaluate each property twice and loop three times)."""
    from .nsga2_columns import feasible

    members = list(pop)
    return (np.array([ind.X for ind in members]), np.array([ind.F for ind in members]),
            feasible(members))


def _thinned_all(k, aF, cap):
    """No new member enters: None (the archive as it is), or its thinned rows if it
    is over ``cap`` (an archive saved under a larger cap)."""
    return None if k <= cap else _thinned_rows(aF, cap)


class ArchiveCallback(Callback):
    """A pymoo callback keeping the archive (``self.archive``, a Population) of at most
    ``cap`` solutions (None: ``ARCHIVE_CAP_PER_POP`` times the algorithm's population).

    The archive's design vectors and objectives are kept as arrays beside it (all its
    members are feasible), so a generation reads only the new members' attributes; it
    pickles as columns of arrays (``_pack``), several times faster than as pymoo
    Individuals, and unpickles to equal Individuals."""

    def __init__(self, cap=None):
        super().__init__()
        self.archive = Population()
        self.cap = cap

    def _arrays(self):
        cached = self.__dict__.get("_cols")
        if cached is not None and cached[0] is self.archive:
            return cached[1], cached[2]
        arc = self.archive
        if len(arc) == 0:
            return None, None
        return arc.get("X"), arc.get("F")

    def notify(self, algorithm):
        new = getattr(algorithm, "off", None)
        if new is None or len(new) == 0:
            return
        aX, aF = self._arrays()
        nX, nF, nfeas = _columns(new)
        cap = getattr(self, "cap", None) or ARCHIVE_CAP_PER_POP * int(algorithm.pop_size)
        keep = update_rows(aX, aF, nX, nF, nfeas, cap)
        if keep is None:            # nothing enters, nothing leaves: the same archive
            return
        X = nX if aX is None else np.concatenate([aX, nX])
        F = nF if aF is None else np.concatenate([aF, nF])
        self.archive = Population.merge(self.archive, new)[keep] if len(keep) else Population()
        self._cols = (self.archive, X[keep], F[keep])

    def __getstate__(self):
        state = self.__dict__.copy()
        state.pop("_cols", None)
        state.pop("_summary", None)     # results.history_row's cache
        state["archive"] = _pack(self.archive)
        return state

    def __setstate__(self, state):
        state = dict(state)
        state["archive"] = _unpack(state["archive"])
        self.__dict__.update(state)


def _pack(pop):
    """A Population as ("columns", type, n, {attribute: column}) (``_column``): the
    members' attributes gathered across members, so that pickle sees a few arrays
    instead of hundreds of small objects. ("population", pop) when its members differ
    in type or in the attributes they have."""
    if not isinstance(pop, Population) or len(pop) == 0:
        return ("population", pop)
    dicts = [ind.__dict__ for ind in pop]
    keys = list(dicts[0])
    kind = type(pop[0])
    if any(list(d) != keys for d in dicts) or any(type(ind) is not kind for ind in pop):
        return ("population", pop)
    return ("columns", kind, len(dicts), {k: _column([d[k] for d in dicts]) for k in keys})


def _column(vals):
    """One attribute across members: ("stack", array) when all are arrays of one shape
    and dtype; ("dict", {key: column}) when all are dicts with the same keys; ("same",
    v) when all are equal values of one type; else ("list", values)."""
    first = vals[0]
    if type(first) is np.ndarray:
        shape, dtype = first.shape, first.dtype
        if all(type(v) is np.ndarray and v.shape == shape and v.dtype is dtype for v in vals):
            return ("stack", np.array(vals))
    if all(isinstance(v, dict) for v in vals) and all(list(v) == list(first) for v in vals):
        return ("dict", {k: _column([v[k] for v in vals]) for k in first})
    if not isinstance(first, np.ndarray) and all(type(v) is type(first) for v in vals):
        try:
            if all(bool(v == first) for v in vals):
                return ("same", first)
        except (TypeError, ValueError):   # values whose == is not a truth value
            pass
    return ("list", list(vals))


def _value(col, i):
    """Member ``i``'s value of a ``_column`` (a fresh copy: members share nothing)."""
    how, v = col
    if how == "stack":
        return v[i].copy()
    if how == "dict":
        return {k: _value(c, i) for k, c in v.items()}
    if how == "same":
        return copy.deepcopy(v)
    return v[i]


def _unpack(packed):
    """Inverse of ``_pack`` (a Population given as itself, from older checkpoints, is
    returned as it is)."""
    if isinstance(packed, Population):
        return packed
    if packed[0] == "population":
        return packed[1]
    _, kind, n, cols = packed
    members = []
    for i in range(n):
        ind = kind.__new__(kind)
        ind.__dict__.update({k: _value(c, i) for k, c in cols.items()})
        members.append(ind)
    return Population.create(*members)


def archive_objectives(algorithm):
    """The objectives (n, n_obj) of the algorithm's archive from the arrays kept beside
    it (every member feasible), or None when there is no archive or no such arrays."""
    cb = getattr(algorithm, "callback", None)
    cached = getattr(cb, "__dict__", {}).get("_cols")
    if cached is None or cached[0] is not cb.archive or len(cb.archive) == 0:
        return None
    return cached[2]


def archive_of(algorithm):
    """The algorithm's archive (Population), or None if it has none or it is empty."""
    archive = getattr(getattr(algorithm, "callback", None), "archive", None)
    return archive if archive is not None and len(archive) else None
