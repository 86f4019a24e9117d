"""Prepared loops stacked for one kernel call over all their sea records.

The kernel (``optiride.kernel``) steps tasks, each one chunk of candidates on one sea
record; a :class:`LoopSet` holds a simulator's loops with their open-loop inputs and
run-time parameters stacked on a leading record axis (one :class:`LoopStack` per group
of loops that share a layout and a record length), so that one call steps a whole
generation on every record and the two threads share the records' chunks: a
population whose chunks do not divide evenly among the threads (100 candidates in
8-lane vectors: chunks of 48 and 56 lanes) is then balanced over the records instead
(``task_table``).

The loops of a ``LoopSet`` keep their arrays as views of the stack, so the inputs are
held once. It is a sequence of its loops (``len``, indexing, iteration): code that
takes a tuple of loops takes it. Results do not depend on the stacking: each lane of
each record does the same operations as in a call of its own (tests/test_loopset.py).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from . import kernel

#: The stacked inputs, in the kernel's argument order.
INPUTS = ("force_out", "force_mid", "eta", "wvel", "head")


@dataclass(frozen=True)
class LoopStack:
    """Loops of one layout and one record length, stacked: ``index`` their positions in
    the :class:`LoopSet`; ``params`` [n_records, n_params] (``kernel.parameter_values``);
    ``n_transient`` [n_records] (int64, steps); the open-loop inputs ``force_out``,
    ``force_mid`` [n_records, n_steps, n_dof] (kN, kN m), ``eta``, ``wvel``, ``head``
    [n_records, n_steps, n_actuators] (m, m/s, m) as in ``optiride.loop.PreparedLoop``."""

    index: tuple
    layout: object
    params: np.ndarray
    n_transient: np.ndarray
    force_out: np.ndarray
    force_mid: np.ndarray
    eta: np.ndarray
    wvel: np.ndarray
    head: np.ndarray

    @property
    def n_records(self):
        return len(self.index)

    def inputs(self, precision="f64"):
        """(params, force_out, force_mid, eta, wvel, head) as the kernel takes them
        (float32 copies for ``precision="f32"``)."""
        arrays = (self.params,) + tuple(getattr(self, k) for k in INPUTS)
        if precision == "f32":
            return tuple(np.ascontiguousarray(a, dtype=np.float32) for a in arrays)
        return arrays


def stack_loops(loops, index=None, inputs_of=None):
    """A :class:`LoopStack` of ``loops`` (one layout, one record length; a ValueError
    names what differs). The stack's arrays are new (copies), or those of the stack
    ``inputs_of`` (the same seas under another layout: no copy)."""
    loops = tuple(loops)
    if not loops:
        raise ValueError("loops: at least one prepared loop is needed")
    first = loops[0]
    for i, lp in enumerate(loops):
        if lp.layout is not first.layout:
            raise ValueError(f"loops[{i}]: another layout object than loops[0]'s")
        for k in INPUTS:
            if getattr(lp, k).shape != getattr(first, k).shape:
                raise ValueError(f"loops[{i}].{k}: shape {getattr(lp, k).shape}, "
                                 f"loops[0] has {getattr(first, k).shape}")
    params = np.stack([kernel.parameter_values(first.layout, lp) for lp in loops])
    if inputs_of is not None:
        arrays = {k: getattr(inputs_of, k) for k in INPUTS}
    else:
        arrays = {k: np.ascontiguousarray(np.stack([getattr(lp, k) for lp in loops]), dtype=float)
                  for k in INPUTS}
    return LoopStack(tuple(range(len(loops))) if index is None else tuple(index), first.layout,
                     params, np.array([lp.n_transient for lp in loops], dtype=np.int64), **arrays)


def single_stack(loop):
    """The :class:`LoopStack` of one loop, its arrays views of the loop's (no copy)."""
    arrays = {k: np.ascontiguousarray(getattr(loop, k), dtype=float)[None] for k in INPUTS}
    return LoopStack((0,), loop.layout, kernel.parameter_values(loop.layout, loop)[None],
                     np.array([loop.n_transient], dtype=np.int64), **arrays)


def _group_key(lp):
    return (id(lp.layout),) + tuple(getattr(lp, k).shape for k in INPUTS)


class LoopSet(Sequence):
    """Prepared loops (``optiride.loop.PreparedLoop``) with their stacks: ``stacks``
    one :class:`LoopStack` per group of loops of one layout and record length, in the
    order of their first loop. A sequence of its loops. ``same_seas``: another LoopSet
    of the same prepared conditions (the same open-loop inputs, loop for loop, e.g. the
    full-metric set of a simulator whose search set this is): its stacked inputs are
    shared, not copied."""

    def __init__(self, loops, same_seas=None):
        loops = tuple(loops)
        groups = {}
        for i, lp in enumerate(loops):
            groups.setdefault(_group_key(lp), []).append(i)
        stacks = []
        views = list(loops)
        shared = {} if same_seas is None else {st.index: st for st in same_seas.stacks}
        for index in groups.values():
            like = shared.get(tuple(index))
            if like is not None and any(getattr(like, k).shape[1:] != getattr(loops[index[0]], k).shape
                                        for k in INPUTS):
                like = None
            st = stack_loops([loops[i] for i in index], index, like)
            stacks.append(st)
            for r, i in enumerate(index):     # the loops' inputs become views of the stack
                views[i] = dataclasses.replace(loops[i], **{k: getattr(st, k)[r] for k in INPUTS})
        self._loops = tuple(views)
        self.stacks = tuple(stacks)

    def __len__(self):
        return len(self._loops)

    def __getitem__(self, i):
        return self._loops[i]

    def __reduce__(self):
        # a pickle (process and Dask workers) carries the stacks once, the loops without
        # their arrays, and is rebuilt as views of the stacks
        bare = tuple(dataclasses.replace(lp, **{k: None for k in INPUTS}) for lp in self._loops)
        return _rebuild, (bare, self.stacks)


def _rebuild(bare, stacks):
    out = LoopSet.__new__(LoopSet)
    views = list(bare)
    for st in stacks:
        for r, i in enumerate(st.index):
            views[i] = dataclasses.replace(bare[i], **{k: getattr(st, k)[r] for k in INPUTS})
    out._loops = tuple(views)
    out.stacks = tuple(stacks)
    return out


def as_loopset(loops):
    """``loops`` if it is a :class:`LoopSet`, else a new one (stacking copies)."""
    return loops if isinstance(loops, LoopSet) else LoopSet(loops)


__all__ = ["INPUTS", "LoopSet", "LoopStack", "as_loopset", "single_stack", "stack_loops"]
