"""The dask back-end on a real ``dask.distributed`` LocalCluster (worker processes on
127.0.0.1, no mocks): results bit-identical to the in-process kernel, the prepared
conditions scattered once per simulator, a worker killed with SIGKILL in the middle of
a generation, and clean errors for a scheduler that is not there or a cluster without
workers (optiride/parallel.py, module docstring).
"""

import math
import os
import signal
import threading
import time

import numpy as np
import pytest

pytest.importorskip("dask.distributed")

from dask.distributed import LocalCluster  # noqa: E402

from optiride.conditions import SeaCondition  # noqa: E402
from optiride.parallel import ClusterError, DaskBackend, make_backend  # noqa: E402
from optiride.simulate import METRICS, BatchSimulator  # noqa: E402

pytestmark = pytest.mark.dask

SHORT = dict(duration_s=40.0, transient_s=10.0)


def random_gains(n, seed):
    """n candidates: signed PID gains up to 3x typical magnitudes, flap means 0-15 deg."""
    rng = np.random.default_rng(seed)
    pid = rng.uniform(-1.0, 1.0, (n, 6)) * np.tile([3.0, 6.0, 0.3], 2)
    return np.hstack([pid, rng.uniform(0.0, math.radians(15.0), (n, 1))])


def assert_identical(got, want, label):
    assert np.array_equal(got.diverged, want.diverged), f"{label}: diverged flags differ"
    for k in METRICS:
        assert got.metrics[k].shape == want.metrics[k].shape, (label, k)
        assert np.array_equal(got.metrics[k], want.metrics[k]), f"{label}: {k} differs"


@pytest.fixture(scope="module")
def backend():
    """One LocalCluster of two single-threaded worker processes for the module."""
    b = DaskBackend(n_workers=2)
    try:
        yield b
    finally:
        b.close()


@pytest.fixture(scope="module")
def sim():
    """Weakly unstable hull (the seed-literal ferry's damping -30 % of nominal) so that
    some candidates diverge."""
    from optiride.vessel import seed_vessel

    ferry = seed_vessel()
    h = ferry.hull
    vessel = ferry.with_hull(b33=-0.3 * h.b33, b55=-0.3 * h.b55)
    return BatchSimulator(vessel, [SeaCondition(40.0, 5, seed=2, **SHORT),
                                   SeaCondition(30.0, 4, seed=5, heading_deg=135.0, **SHORT)])


def test_cluster_is_local_with_two_workers(backend):
    workers = backend.client.scheduler_info()["workers"]
    assert len(workers) == 2 and backend.n_workers() == 2
    assert all(addr.startswith("tcp://127.0.0.1:") for addr in workers), list(workers)
    pids = backend.client.run(os.getpid)
    assert len(set(pids.values())) == 2 and os.getpid() not in pids.values()


@pytest.mark.parametrize("n", [1, 65, 130, 300])
def test_dask_equals_threads(backend, sim, n):
    g = random_gains(n, seed=n)
    want = sim.run(g, n_jobs=1)
    if n == 300:
        assert want.diverged.any() and not want.diverged.all(), "premise: mixed outcomes"
    assert_identical(sim.run(g, backend=backend), want, f"dask, n={n}")


def test_dask_f32_equals_f32_in_process(backend, sim):
    g = random_gains(130, seed=7)
    want = sim.run(g, n_jobs=1, precision="f32")
    assert_identical(sim.run(g, backend=backend, precision="f32"), want, "dask f32, n=130")


def _scattered_keys(client):
    """Keys of every simulator's loops (a LoopSet: its seas, stacked) held anywhere on
    the cluster."""
    return {k for keys in client.has_what().values() for k in keys
            if str(k).startswith("LoopSet")}


def test_prepared_conditions_scattered_once(backend, ferry):
    """Two generations of one simulator: one scattered entry, the same futures both
    times, and no second copy of the seas sent to the cluster; both generations right.

    (Not asserted: that every worker keeps a replica. ``scatter(broadcast=True)`` puts
    one on each, but dask's Active Memory Manager (ReduceReplicas, on by default, every
    2 s) drops the extra replicas of idle data; workers then fetch it from a peer.)"""
    sim = BatchSimulator(ferry, [SeaCondition(40.0, 5, seed=11, **SHORT),
                                 SeaCondition(40.0, 6, seed=12, **SHORT)])
    before = len(backend._scattered)
    keys_before = _scattered_keys(backend.client)
    gens = [random_gains(200, seed=s) for s in (1, 2)]
    results = []
    for g in gens:
        results.append(sim.run(g, backend=backend))
        assert len(backend._scattered) == before + 1
        assert id(sim.loops) in backend._scattered
        if len(results) == 1:
            first = backend._scattered[id(sim.loops)][1]
    future = backend._scattered[id(sim.loops)][1]
    assert future is first, "the prepared conditions were scattered again"
    # one object, the LoopSet: its stacked seas go to the cluster once, as one key
    assert _scattered_keys(backend.client) - keys_before == {future.key}
    for g, got in zip(gens, results):
        assert_identical(got, sim.run(g), "generation on dask")


def test_two_simulators_on_one_backend_do_not_mix(backend, ferry, sim):
    """Alternating simulators: each generation is evaluated against its own seas."""
    other = BatchSimulator(ferry, SeaCondition(20.0, 6, seed=99, **SHORT))
    g = random_gains(70, seed=5)
    for s in (sim, other, sim, other):
        assert_identical(s.run(g, backend=backend), s.run(g), "alternating simulators")


# ---------------------------------------------------------------------------------------
# A worker lost in the middle of a generation


def test_worker_killed_mid_generation_is_recomputed(ferry):
    """SIGKILL one of two worker processes while it is computing chunks of a
    generation (4096 candidates x 2 seas x 300 s, four chunks of 1024 candidates: 1.2e7
    candidate-steps each, about 0.25 s on one core at the kernel's ~5e7 candidate-steps/s
    per core, docs/performance.md; long enough that the victim is caught in the middle of
    its chunks, as with the 8192 x 600 s generation this test ran before, at a quarter of
    the work).

    What happens (pinned here): dask notices the lost worker and computes the chunks
    it was running again (from a surviving replica of the scattered seas, or, if the
    killed worker held the only one, ``evaluate`` scatters them again on its one
    retry); ``evaluate`` completes without raising ClusterError, and the generation
    equals the in-process result exactly: every chunk is present once with its own
    values (nothing lost, nothing counted twice, no stale or partial chunk)."""
    # dt fixed at 0.05 s (not the default) so that the work per chunk stays fixed.
    sim = BatchSimulator(ferry, [SeaCondition(40.0, 5, seed=s, duration_s=300.0,
                                              transient_s=10.0) for s in (0, 1)], dt=0.05)
    g = random_gains(4096, seed=7)
    want = sim.run(g, n_jobs=2)
    backend = DaskBackend(n_workers=2)
    try:
        # Warm both workers (imports, compiled kernel) and scatter the seas.
        assert_identical(sim.run(g[:128], backend=backend), sim.run(g[:128]), "warm-up")
        scattered = backend._scattered[id(sim.loops)][1]
        pids = backend.client.run(os.getpid)
        out = {}

        def generation():
            try:
                out["result"] = sim.run(g, backend=backend)
            except BaseException as exc:  # reported by the assertions below
                out["error"] = exc

        worker = threading.Thread(target=generation, daemon=True)
        worker.start()
        # The victim: the first worker seen computing chunks of the generation (which
        # worker the scheduler serves first is not part of what is tested).
        deadline = time.monotonic() + 60.0
        while True:
            processing = backend.client.processing()
            busy = [w for w in sorted(pids) if processing.get(w)]
            if busy:
                victim = busy[0]
                break
            assert time.monotonic() < deadline, (
                f"no worker received a chunk in 60 s (generation running: "
                f"{worker.is_alive()}, raised: {out.get('error')!r}, workers now: "
                f"{sorted(backend.client.run(os.getpid))}, at the start: {sorted(pids)})")
            time.sleep(0.02)
        # Read what the victim holds and kill it at once: a chunk takes ~0.25 s, a poll
        # 20 ms, so none of these can finish in between (a pause here let one finish
        # under load).
        running = processing[victim]
        os.kill(pids[victim], signal.SIGKILL)
        assert worker.is_alive(), "premise: the generation was still running at the kill"
        assert running, "premise: the killed worker held chunks of the generation"
        worker.join(120.0)
        assert not worker.is_alive(), "the generation did not finish within 120 s"
        assert "error" not in out, f"evaluate raised {out.get('error')!r}"
        assert_identical(out["result"], want, "generation with a worker killed")
        # The worker really was lost (its process is gone from the cluster) ...
        assert pids[victim] not in backend.client.run(os.getpid).values()
        # ... and its chunks were computed again: by dask itself (released from the
        # dead worker, then in memory) when the seas survived, else by the retry.
        if backend._scattered[id(sim.loops)][1] is scattered:
            story = [e for e in backend.client.story(*running) if e[0] == "scheduler"]
            for key in running:
                events = [e for e in story if e[1] == key]
                lost = [i for i, e in enumerate(events)
                        if e[2] == "processing" and e[3] == "released"]
                assert lost, f"{key}: never released from the dead worker: {events}"
                done = [e for e in events[lost[0]:] if e[3] == "memory"]
                assert done, f"{key}: not recomputed after the loss: {events}"
        # The cluster is still usable for the next generation.
        assert_identical(sim.run(g[:200], backend=backend), sim.run(g[:200]), "next generation")
    finally:
        backend.close()


def test_worker_holding_the_only_copy_of_the_seas_is_lost(ferry):
    """Between generations dask's Active Memory Manager leaves one replica of the
    scattered seas; SIGKILL the worker that holds it. The scheduler reports scattered
    data it cannot recover and cancels the future; the next generation's first attempt
    fails on it, ``evaluate`` scatters the seas again (its one retry) and the
    generation completes, equal to the in-process result."""
    sim = BatchSimulator(ferry, SeaCondition(40.0, 5, seed=8, **SHORT))
    g = random_gains(300, seed=3)
    want = sim.run(g)
    backend = DaskBackend(n_workers=2)
    try:
        assert_identical(sim.run(g, backend=backend), want, "first generation")
        future = backend._scattered[id(sim.loops)][1]      # one LoopSet, one key
        deadline = time.monotonic() + 30.0
        while len(backend.client.who_has([future])[future.key]) != 1:
            assert time.monotonic() < deadline, "extra replicas were never dropped"
            time.sleep(0.1)
        (holder,) = backend.client.who_has([future])[future.key]
        pids = backend.client.run(os.getpid)
        os.kill(pids[holder], signal.SIGKILL)
        while holder in backend.client.scheduler_info()["workers"]:
            assert time.monotonic() < deadline, "the scheduler never noticed the loss"
            time.sleep(0.05)
        assert_identical(sim.run(g, backend=backend), want, "generation after the loss")
        assert len(backend._scattered) == 1
        again = backend._scattered[id(sim.loops)][1]
        assert again.key != future.key, "the seas were not scattered again"
    finally:
        backend.close()


# ---------------------------------------------------------------------------------------
# No cluster, no workers


def test_unreachable_scheduler_raises_cluster_error_quickly():
    address = "tcp://127.0.0.1:1"            # port 1: nothing listens there
    t0 = time.monotonic()
    with pytest.raises(ClusterError, match="127.0.0.1:1"):
        DaskBackend(scheduler=address, timeout_s=3)
    assert time.monotonic() - t0 < 15.0


@pytest.mark.parametrize("n_jobs", [0, -2])
def test_dask_backend_with_no_workers_is_refused(n_jobs):
    """make_backend('dask', n_jobs=0 or -2) must not start a cluster without workers
    (LocalCluster(n_workers=0) starts, and every evaluation on it then waits forever)."""
    backend = None
    try:
        with pytest.raises(ValueError, match="n_jobs|n_workers"):
            backend = make_backend("dask", n_jobs=n_jobs)
    finally:
        if backend is not None:
            backend.close()


def test_cluster_without_workers_raises_cluster_error(ferry):
    """A scheduler whose workers are all gone cannot finish a generation: the module
    docstring promises ClusterError (so the study keeps its checkpoint), not a hang.
    Allowed: a few times the connection timeout."""
    sim = BatchSimulator(ferry, SeaCondition(40.0, 5, seed=1, **SHORT))
    cluster = LocalCluster(n_workers=0, processes=True, host="127.0.0.1",
                           dashboard_address="127.0.0.1:0")
    backend = None
    try:
        backend = DaskBackend(scheduler=cluster.scheduler_address, timeout_s=3)
        out = {}

        def generation():
            try:
                out["result"] = sim.run(np.zeros((3, 7)), backend=backend)
            except BaseException as exc:
                out["error"] = exc

        t = threading.Thread(target=generation, daemon=True)
        t.start()
        t.join(12.0)
        assert not t.is_alive(), "evaluate on a cluster without workers hangs (> 12 s)"
        assert isinstance(out.get("error"), ClusterError), out
        assert "worker" in str(out["error"]).lower()
    finally:
        if backend is not None:
            backend.close()
        cluster.close()
