"""Loops stacked over their sea records (optiride.loopset): one kernel call for all the
records gives each record exactly what a call of its own gives, however the tasks fall
on the threads; the stack holds the inputs once and survives a pickle (the process and
Dask back-ends).

The truth here is the kernel's own one-record call (``run_kernel``): the stacked call
shares the generated kernel with it, so this checks the stacking and the task table,
not the physics (tests/test_layout.py holds the kernel to the plain reference loop)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from optiride import kernel
from optiride.loopset import LoopSet, stack_loops
from optiride.problems import make_problem
from optiride.simulate import evaluate_chunk, numba_threads, run_kernel, run_stack


@pytest.fixture(scope="module")
def grid():
    # nine records (3 sea states x 3 speeds), short: the structure of the grid problem
    return make_problem("grid", n_seeds=1, duration_s=12.0, transient_s=3.0)


def _gains(problem, n, seed=4):
    X = np.random.default_rng(seed).uniform(problem.xl, problem.xu, size=(n, problem.n_var))
    return problem.space.to_gains(X)


def test_stacked_call_equals_one_call_per_record(grid):
    loops = grid.simulator.loops
    assert isinstance(loops, LoopSet) and len(loops.stacks) == 1
    g = _gains(grid, 37)               # 40 lanes: chunks that do not split evenly
    with numba_threads(2):
        per_record = np.stack([run_kernel(lp, g)[0] for lp in loops])
        acc, div, _ = run_stack(loops.stacks[0], g)
        assert np.array_equal(acc, per_record)
        # any chunking, any number of threads: the same bits
        odd, _, _ = run_stack(loops.stacks[0], g, bounds=np.array([0, 8, 24, 40]))
    with numba_threads(1):
        one, _, _ = run_stack(loops.stacks[0], g)
    assert np.array_equal(odd, per_record) and np.array_equal(one, per_record)
    assert div.shape == (len(loops), 37)


def test_evaluate_chunk_takes_a_plain_tuple_of_loops(grid):
    g = _gains(grid, 9)
    stacked = evaluate_chunk(grid.simulator.loops, g)
    plain = evaluate_chunk(tuple(grid.simulator.loops), g)
    for name in stacked[0]:
        assert np.array_equal(stacked[0][name], plain[0][name]), name
    assert np.array_equal(stacked[1], plain[1])


def test_loops_are_views_of_the_stack_and_survive_a_pickle(grid):
    loops = grid.simulator.loops
    st = loops.stacks[0]
    for r, i in enumerate(st.index):
        assert np.shares_memory(loops[i].force_out, st.force_out)
        assert np.array_equal(loops[i].eta, st.eta[r])
    back = pickle.loads(pickle.dumps(loops))
    assert len(back) == len(loops)
    assert np.shares_memory(back[3].force_mid, back.stacks[0].force_mid)
    g = _gains(grid, 5)
    a, b = evaluate_chunk(loops, g), evaluate_chunk(back, g)
    for name in a[0]:
        assert np.array_equal(a[0][name], b[0][name]), name
    # the pickle carries the inputs once, not once for the stack and again for each loop
    one_copy = sum(getattr(st, k).nbytes for k in ("force_out", "force_mid", "eta", "wvel", "head"))
    assert len(pickle.dumps(loops)) < 1.5 * one_copy


def test_the_search_set_shares_the_full_sets_inputs(grid):
    search = grid.simulator._loops_for(grid.search_metric_names())
    assert search.stacks[0].layout is not grid.simulator.loops.stacks[0].layout
    assert np.shares_memory(search.stacks[0].force_out, grid.simulator.loops.stacks[0].force_out)


def test_task_table_balances_the_records_on_the_threads():
    # 100 candidates in 8-lane vectors: chunks of 48 and 56 lanes; 18 records on 2 threads
    t = kernel.task_table(100, 18, threads=2, vector=kernel.VECTOR)
    assert t.shape == (36, 3)
    half = len(t) // 2                 # numba gives each thread a contiguous block
    lanes = [int((t[:half, 2] - t[:half, 1]).sum()), int((t[half:, 2] - t[half:, 1]).sum())]
    assert lanes == [9 * 104, 9 * 104]
    assert set(map(tuple, t[:, 1:].tolist())) == {(0, 48), (48, 104)}


def test_bad_stacks_and_chunks_are_refused(grid):
    loops = grid.simulator.loops
    short = make_problem("paper", duration_s=6.0, transient_s=1.0).simulator.loops
    with pytest.raises(ValueError, match="layout"):
        stack_loops([loops[0], short[0]])
    with pytest.raises(ValueError, match="at most 64"):
        run_stack(loops.stacks[0], _gains(grid, 100), bounds=np.array([0, 104]))
