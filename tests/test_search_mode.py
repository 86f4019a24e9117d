"""The search mode and the chunking: what a study computes faster must be what it
computed before, bit for bit.

* Search mode (``BatchSimulator.run(..., metrics=names)``, ``problems.base``): the kernel
  generated for a registry subset does, for every quantity it keeps, the same
  floating-point operations in the same order as the full kernel, so its metrics, and
  the objectives and constraints made from them, are the same bits (the truth: the
  full-metric kernel, itself held to the plain reference loop by test_layout.py).
* Chunking (``kernel.chunk_bounds``): each candidate is a lane of its own; how the
  population is cut into chunks (widths, vector remainders, threads) changes no bit.
"""

import numpy as np
import pytest

from optiride.conditions import SeaCondition
from optiride.kernel import (CHUNK, F32_BLOCK, VECTOR, VECTOR_F32, chunk_bounds, generate_source,
                             register_bits, vector_lanes)
from optiride.metrics import needed
from optiride.problems import make_problem
from optiride.simulate import numba_threads, run_kernel

FAST = dict(duration_s=60.0, transient_s=10.0)


@pytest.fixture(scope="module")
def paper():
    return make_problem("paper", **FAST)


def _gains(problem, n, seed=0):
    """n candidates in the problem's gain box, the first with its actuators held."""
    rng = np.random.default_rng(seed)
    g = problem.space.to_gains(rng.uniform(problem.xl, problem.xu, size=(n, problem.n_var)))
    g[0] = 0.0
    return g


@pytest.fixture(scope="module")
def unstable():
    """The seed-literal ferry with its heave and pitch damping reversed to -30 % of
    nominal, so that whether the foils hold it depends on the gains (as in
    test_parallel.py), with signed random gains: diverged and healthy runs in one
    population."""
    from optiride import BatchSimulator
    from optiride.vessel import seed_vessel

    ferry = seed_vessel()
    h = ferry.hull
    sim = BatchSimulator(ferry.with_hull(b33=-0.3 * h.b33, b55=-0.3 * h.b55),
                         SeaCondition(40.0, 5, seed=2, duration_s=40.0, transient_s=10.0))
    rng = np.random.default_rng(20240611)
    pid = rng.uniform(-1.0, 1.0, (45, 6)) * np.tile([3.0, 6.0, 0.3], 2)
    mean = rng.uniform(0.0, np.radians(15.0), (45, 1))
    return sim, np.hstack([pid, mean])


# -- the registry subset ---------------------------------------------------------
def test_needed_closes_over_what_msi_is_made_of(paper):
    reg = paper.simulator.layout.metrics
    got = [m.name for m in needed(reg, ["msi_pct"])]
    assert got == ["wva_mean_abs_ms2", "wva_freq_rad_s", "msi_pct"]     # registry order
    with pytest.raises(ValueError, match="no_such_metric"):
        needed(reg, ["no_such_metric"])


def test_search_metrics_are_what_the_objectives_read(paper):
    names = set(paper.search_metric_names())
    assert {"msi_pct", "tf_frac_cavitating", "fl_rate_rms_rad_s", "fl_frac_amp_limit",
            "tf_frac_rate_limit"} <= names
    assert not names & {"msdv_ms15", "tf_lift_rms_kn", "tf_aoa_maxabs_rad",
                        "fl_cavitation_smooth"}
    smooth = make_problem("paper", objectives={"sickness": "msdv", "cavitation": "smooth"},
                          **FAST)
    assert {"msdv_ms15", "tf_cavitation_smooth"} <= set(smooth.search_metric_names())


def test_the_search_kernel_leaves_out_what_no_kept_metric_reduces(paper):
    layout = paper.simulator.layout
    sub = paper.simulator._loops_for(paper.search_metric_names())[0].layout
    full_src, sub_src = generate_source(layout, False), generate_source(sub, False)
    assert "z0_0" in full_src and "z0_0" not in sub_src         # eq. 12 filter not stepped
    assert "zz0" in full_src and "zz0" not in sub_src           # no smooth cavitation
    assert "z0_0" in generate_source(sub, True)                 # histories keep it
    assert sub_src.count("+=") < full_src.count("+=")


@pytest.mark.parametrize("case", ["paper_box", "unstable_hull"])
def test_search_mode_metrics_and_objectives_are_the_full_kernels_bits(paper, unstable, case):
    if case == "paper_box":
        sim, g = paper.simulator, _gains(paper, 37)
    else:
        sim, g = unstable
    names = paper.search_metric_names()
    full = sim.run(g, n_jobs=-1)
    fast = sim.run(g, n_jobs=-1, metrics=names)
    assert set(fast.metrics) == {m.name for m in needed(sim.layout.metrics, names)}
    if case == "unstable_hull":
        assert 0 < full.diverged.sum() < len(g)
    np.testing.assert_array_equal(fast.diverged, full.diverged)
    for name, v in fast.metrics.items():
        np.testing.assert_array_equal(v, full.metrics[name], err_msg=name)
    F_full, G_full, M_full = paper.score(full)
    F_fast, G_fast, M_fast = paper.score(fast)
    np.testing.assert_array_equal(F_fast, F_full)
    np.testing.assert_array_equal(G_fast, G_full)
    assert np.isnan(M_fast).any() and not np.isnan(M_full).any()


@pytest.mark.slow
def test_a_study_writes_the_same_front_in_search_mode(tmp_path):
    from optiride import study

    fronts = []
    for search in (True, False):
        problem = make_problem("paper", **FAST)
        problem.search_mode = search
        folder = tmp_path / f"search_{search}"
        study.start(folder, problem, pop_size=10, n_gen=4, seed=3, checkpoint_every=2,
                    stream=False)
        fronts.append((folder / "front.csv").read_text())
    assert fronts[0] == fronts[1]
    assert "nan" not in fronts[0]


# -- chunking --------------------------------------------------------------------
@pytest.mark.parametrize("vector", [VECTOR, VECTOR_F32])
@pytest.mark.parametrize("threads", [1, 2, 3, 8])
def test_chunk_bounds_cover_every_candidate_in_whole_vectors(threads, vector):
    for n in list(range(0, 300)) + [999, 1000, 4097, 10000]:
        b = chunk_bounds(n, threads, vector=vector)
        assert b[0] == 0 and n <= b[-1] < n + vector           # at most one vector padded
        widths = np.diff(b)
        if n == 0:
            assert len(widths) == 0
            continue
        assert (widths > 0).all() and (widths <= CHUNK).all(), (n, threads, b)
        assert (b % vector == 0).all(), (n, threads, b)
        groups = -(-n // vector)
        if groups >= threads:                   # every thread gets work, evenly
            assert len(widths) % threads == 0, (n, threads, b)
            assert widths.max() - widths.min() <= vector, (n, threads, b)


def test_population_sizes_of_a_study_keep_both_cores_busy():
    for n in range(16, 10001):
        b = chunk_bounds(n, 2)
        assert len(b) - 1 >= 2 and (len(b) - 1) % 2 == 0, n
        assert (b[-1] - n) / b[-1] <= (0.05 if n >= 133 else 7 / (n + 7)), n
    assert chunk_bounds(100, 2, vector=VECTOR)[-1] == 104
    assert chunk_bounds(64, 2, vector=VECTOR).tolist() == [0, 32, 64]
    v = vector_lanes("f64")                 # the default: the host's vectors
    assert chunk_bounds(100, 2)[-1] == -(-100 // v) * v


@pytest.fixture(scope="module")
def loop():
    from optiride import BatchSimulator, default_vessel

    sim = BatchSimulator(default_vessel(), SeaCondition(40, 5, seed=2, duration_s=40.0,
                                                        transient_s=5.0))
    return sim.loops[0]


def test_metrics_are_bit_identical_whatever_the_chunking(paper, loop):
    g = _gains(paper, 83, seed=4)
    n = len(g)
    ref, ref_div, _ = run_kernel(loop, g, bounds=np.array([0, 64, n]))
    chunkings = [chunk_bounds(n, 1), chunk_bounds(n, 2), chunk_bounds(n, 7),
                 np.array([0, 1, 9, 40, 41, 83]), np.arange(n + 1)]
    for bounds in chunkings:
        with numba_threads(-1):
            acc, div, _ = run_kernel(loop, g, bounds=bounds)
        np.testing.assert_array_equal(acc, ref, err_msg=str(bounds))
        np.testing.assert_array_equal(div, ref_div)
    # a candidate alone (a one-lane chunk), and inside another population
    for i in (0, 1, 5, 82):
        acc, _, _ = run_kernel(loop, g[i:i + 1])
        np.testing.assert_array_equal(acc[0], ref[i])
    acc, _, _ = run_kernel(loop, g[::-1].copy())
    np.testing.assert_array_equal(acc[::-1], ref)


def test_histories_are_bit_identical_whatever_the_chunking(paper, loop):
    g = _gains(paper, 11, seed=5)
    _, _, h1 = run_kernel(loop, g, record=True, bounds=np.array([0, 11]))
    _, _, h2 = run_kernel(loop, g, record=True, bounds=np.array([0, 3, 8, 11]))
    np.testing.assert_array_equal(h1, h2)



def test_one_threads_wrapper_serves_every_layout(paper, loop):
    """The full-metric and the search kernel (two layouts, two step loops) run through
    the one parallel wrapper of ``optiride.kernel_threads``, compiled once for their
    common argument types; and the threaded call gives the bits of the step loop
    called serially over the whole task table (no threads, no wrapper)."""
    import numba

    from optiride import kernel, kernel_threads, simulate
    from optiride.loopset import single_stack

    g = _gains(paper, 37, seed=6)
    stack = single_stack(loop)
    search = paper.simulator._loops_for(tuple(paper.search_metric_names())).stacks[0]  # noqa: SLF001
    for st in (stack, search):
        simulate.run_stack(st, g)
    fn = kernel.get_kernel(stack.layout, False)
    assert isinstance(fn, kernel_threads.ThreadedKernel)
    n_pad = -(-37 // kernel.vector_lanes("f64")) * kernel.vector_lanes("f64")
    gains = np.zeros((n_pad, g.shape[1]))
    gains[:37] = g
    n_acc = len(kernel.accumulators(stack.layout.metrics))
    tasks = kernel.task_table(37, stack.n_records, 2)
    # one compiled wrapper for these argument types, whichever layout's loop it runs
    # (other argument types, e.g. read-only inputs, have wrappers of their own)
    args = [gains, *stack.inputs("f64"), stack.n_transient, np.zeros((1, 1, n_acc)),
            np.zeros((1, 1), dtype=np.bool_), np.zeros((1, 1, 1, 1)), tasks]
    arg_types = tuple(numba.typeof(a) for a in args)
    assert sum(tuple(sig[1:]) == arg_types for sig in kernel_threads.over_tasks.signatures) == 1
    outs = []
    for call in (fn, fn.step):
        acc = np.zeros((stack.n_records, n_pad, n_acc))
        div = np.zeros((stack.n_records, n_pad), dtype=np.bool_)
        with numba_threads(2):
            call(gains, *stack.inputs("f64"), stack.n_transient, acc, div,
                 np.zeros((1, 1, 1, 1)), tasks)
        outs.append(acc)
    assert np.count_nonzero(outs[0][:, :37]) > 0
    np.testing.assert_array_equal(outs[0], outs[1])
    # the same kernel on read-only inputs (the process back-end's memory maps): another
    # argument type, so another compiled step loop, the same bits
    inputs = [np.array(a) for a in stack.inputs("f64")] + [stack.n_transient.copy()]
    for a in inputs:
        a.flags.writeable = False
    acc = np.zeros_like(outs[0])
    div = np.zeros((stack.n_records, n_pad), dtype=np.bool_)
    with numba_threads(2):
        fn(gains, *inputs, acc, div, np.zeros((1, 1, 1, 1)), tasks)
    np.testing.assert_array_equal(acc, outs[0])



def test_a_stop_signal_inside_numbas_callback_stops_the_call_cleanly(loop):
    """numba unboxes the kernel's function pointer by calling back into Python
    (``_numba_unpickle``, then ``_get_wrapper_address``). A SIGTERM whose handler raises
    (``StopSignals``: ``RunStopped``) used to run inside that callback when it unpickled
    the signature, and numba replaced the ``RunStopped`` by ``TypeError:
    _get_wrapper_address() missing 1 required positional argument: 'sig'`` (seen in a
    run's validation under SIGTERM). Here the signal is sent exactly there (traced with
    ``sys.setprofile``, the unpickle made cold): the call completes, its accumulators
    are those of an undisturbed call, and then ``RunStopped`` is raised."""
    import os
    import signal
    import sys

    from numba.core import serialize

    from optiride import kernel
    from optiride.loopset import single_stack
    from optiride.simulate import run_stack
    from optiride.study.signals import RunStopped, StopSignals

    stack = single_stack(loop)
    g = np.zeros((8, 7))
    g[:, 6] = 0.1
    want = run_stack(stack, g)[0]                          # compiled / loaded first
    fn = kernel.get_kernel(stack.layout, False)
    n_acc = len(kernel.accumulators(stack.layout.metrics))
    acc = np.zeros((1, 8, n_acc))
    args = [g, *stack.inputs("f64"), stack.n_transient, acc, np.zeros((1, 8), dtype=np.bool_),
            np.zeros((1, 1, 1, 1)), kernel.task_table(8, 1, 2, vector=kernel.vector_lanes("f64"))]
    sent, memo = [], dict(serialize._unpickled_memo)      # noqa: SLF001

    def trace(frame, event, arg):
        if event == "call" and frame.f_code.co_name == "_numba_unpickle" and not sent:
            sent.append(True)
            serialize._unpickled_memo.clear()              # noqa: SLF001 - a cold unpickle
            os.kill(os.getpid(), signal.SIGTERM)

    try:
        with StopSignals(), pytest.raises(RunStopped) as stopped:
            sys.setprofile(trace)
            try:
                fn(*args)
            finally:
                sys.setprofile(None)
    finally:
        serialize._unpickled_memo.update(memo)            # noqa: SLF001
    assert sent, "numba's callback was not reached"
    assert stopped.value.signame == "SIGTERM"
    np.testing.assert_array_equal(acc, want)              # the call ran to its end


# -- single precision ------------------------------------------------------------
def _f32_error_ok(F64, F32, n_record):
    """The f32 option's bound on every objective (truth: the f64 kernel): 1e-4
    relative, or for a time fraction (cavitation) 3 steps of the record, whichever is
    larger: a step where the margin is within rounding may flip, and one flip moves a
    fraction by 1 / n_record."""
    tol = np.maximum(1e-4 * np.abs(F64), 3.0 / n_record)
    return np.abs(F32 - F64) <= tol


def test_kernels_step_whole_vectors_of_the_host(paper, loop, monkeypatch):
    """The f32 kernel's default tasks are whole vectors of ``vector_lanes("f32")`` lanes
    (a narrower remainder would run in LLVM's scalar epilogue), the f64 kernel's of
    ``vector_lanes("f64")``: 16 and 8 with AVX-512, 8 and 4 with AVX2."""
    from optiride import kernel, simulate

    seen = {}
    real = kernel.get_kernel

    def spy(layout, record=False, chunk=CHUNK, precision="f64"):
        fn = real(layout, record, chunk, precision)

        def call(*args):
            seen[precision] = args[-1].copy()
            return fn(*args)
        return call

    monkeypatch.setattr(kernel, "get_kernel", spy)
    g = _gains(paper, 100, seed=3)
    with numba_threads(2):
        for precision in ("f64", "f32"):
            simulate.run_kernel(loop, g, precision=precision)
    width = {p: t[:, 2] - t[:, 1] for p, t in seen.items()}
    for precision in ("f32", "f64"):
        v = vector_lanes(precision)
        assert (width[precision] % v == 0).all()
        assert seen[precision][-1, 2] == -(-100 // v) * v     # 100 padded to whole vectors
    assert vector_lanes("f32") == 2 * vector_lanes("f64")
    assert vector_lanes("f64") == register_bits() // 64


def test_register_width_follows_the_cpu_flags():
    """``register_bits`` (read from LLVM's host features) against the operating
    system's report of the CPU, /proc/cpuinfo's flags: 512 with avx512f (unless the
    512-bit preference is turned off), 256 with avx, else 128."""
    import os
    from pathlib import Path

    info = Path("/proc/cpuinfo")
    if not info.is_file():
        pytest.skip("no /proc/cpuinfo on this system")
    flags = set()
    for line in info.read_text().splitlines():
        if line.startswith(("flags", "Features")):
            flags |= set(line.split(":", 1)[1].split())
    prefer_512 = (os.environ.get("OPTIRIDE_NUMBA_512", "1") != "0"
                  and not os.environ.get("NUMBA_CPU_FEATURES"))
    want = 512 if "avx512f" in flags and prefer_512 else 256 if "avx" in flags else 128
    assert register_bits() == want, sorted(f for f in flags if f.startswith("avx"))


def test_f32_metrics_are_bit_identical_whatever_the_chunking(paper, loop):
    g = _gains(paper, 83, seed=4)
    n = len(g)
    ref, ref_div, _ = run_kernel(loop, g, precision="f32")
    for bounds in (chunk_bounds(n, 1, vector=VECTOR_F32), np.array([0, 16, 48, 83]),
                   np.array([0, 1, 9, 40, 41, 83])):
        with numba_threads(-1):
            acc, div, _ = run_kernel(loop, g, bounds=bounds, precision="f32")
        np.testing.assert_array_equal(acc, ref, err_msg=str(bounds))
        np.testing.assert_array_equal(div, ref_div)


def test_f32_block_sums_cover_every_scored_step(paper):
    """The f32 accumulators are float32 sums over blocks of F32_BLOCK steps, emptied
    into float64 at every block's end and at the last step. On a record whose scored
    steps are no whole number of blocks and whose transient ends inside a block, every
    accumulator is within 1e-4 of the f64 kernel's (truth: the f64 kernel, held to the
    reference loop by test_core_reference.py). A lost last block (no flush at the last
    step) or a transient block kept would be off by 1 % or more here; the counts of
    steps at a limit are within 3 steps."""
    from optiride import BatchSimulator, default_vessel
    from optiride.metrics import accumulators

    cond = SeaCondition(40, 5, seed=6, duration_s=47.3, transient_s=3.7)
    sims = {p: BatchSimulator(default_vessel(), cond, precision=p) for p in ("f64", "f32")}
    lp = sims["f64"].loops[0]
    n_steps = lp.n_transient + lp.n_record
    assert lp.n_transient % F32_BLOCK and (n_steps % F32_BLOCK) / lp.n_record > 0.01
    g = _gains(paper, 24, seed=8)
    acc = {p: run_kernel(s.loops[0], g, precision=p)[0] for p, s in sims.items()}
    for k, (op, q) in enumerate(accumulators(lp.layout.metrics)):
        a64, a32 = acc["f64"][:, k], acc["f32"][:, k]
        tol = 3.0 if op == "sum" and q.endswith((":amp", ":rate", ":cav", ":dry", ":stall",
                                                 ":vent")) else 1e-4 * np.abs(a64).max()
        assert np.all(np.abs(a32 - a64) <= tol), (op, q, np.abs(a32 - a64).max())


def _objective_errors(problem, gains):
    from optiride import BatchSimulator

    sims = {p: BatchSimulator(problem.vessel, list(problem.conditions), precision=p)
            for p in ("f64", "f32")}
    res = {p: s.run(gains, n_jobs=-1) for p, s in sims.items()}
    F64, _, _ = problem.score(res["f64"])
    F32, _, _ = problem.score(res["f32"])
    return F64, F32, problem.simulator.loops[0].n_record


def test_f32_objectives_within_their_bound_for_random_gains(paper):
    F64, F32, n_record = _objective_errors(paper, _gains(paper, 96, seed=7))
    assert _f32_error_ok(F64, F32, n_record).all()
    rel = np.abs(F32 - F64) / np.abs(F64).clip(1e-12)
    msi, effort = (paper.settings.objectives.index(o) for o in ("sickness", "effort"))
    assert rel[:, msi].max() < 1e-4 and rel[:, effort].max() < 1e-4   # continuous: 1e-4
    assert not np.array_equal(F32, F64)      # it is another arithmetic


@pytest.mark.slow
def test_f32_objectives_within_their_bound_on_the_reference_front():
    """The 500 solutions of results/paper-reference on its four 600 s seas."""
    from pathlib import Path

    from optiride.study.results import read_front

    folder = Path(__file__).resolve().parents[1] / "results" / "paper-reference"
    cols, A = read_front(folder)
    problem = make_problem("paper", n_seeds=4)
    gains = A[:, [cols.index(n) for n in problem.gain_names]]
    F64, F32, n_record = _objective_errors(problem, gains)
    assert len(gains) >= 100 and _f32_error_ok(F64, F32, n_record).all()


@pytest.mark.slow
def test_an_f32_study_reports_its_front_in_f64(tmp_path):
    from optiride import study
    from optiride.problems import problem_from_config
    from optiride.study.results import read_front

    problem = make_problem("paper", precision="f32", **FAST)
    assert problem.config["precision"] == "f32"
    assert "precision" not in make_problem("paper", **FAST).config     # f64: as before
    study.start(tmp_path / "run", problem, pop_size=10, n_gen=3, seed=3, stream=False)
    cols, A = read_front(tmp_path / "run")
    f64 = problem_from_config(problem.config)        # same problem; its own f64 scoring
    f64.precision = "f64"
    gains = A[:, [cols.index(n) for n in f64.gain_names]]
    F, G, M = f64.score(f64.simulate(gains))
    obj = [cols.index(c) for c in f64.settings.objective_columns()]
    np.testing.assert_array_equal(A[:, obj], F)
    np.testing.assert_array_equal(A[:, [cols.index(n) for n in f64.metric_names]], M)


def test_bad_precision_is_refused():
    from optiride import BatchSimulator, default_vessel

    with pytest.raises(ValueError, match="precision"):
        BatchSimulator(default_vessel(), SeaCondition(40, 5, duration_s=20.0), precision="f16")
    with pytest.raises(ValueError, match="precision"):
        make_problem("paper", precision="double", **FAST)
