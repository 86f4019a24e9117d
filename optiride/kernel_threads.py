"""The threads of the generated kernels: numba's ``prange`` over a task table, calling a
layout's compiled serial step loop (``step_tasks`` of ``optiride.kernel``) through a
function pointer.

Every layout's step loop has the same arguments (``optiride.kernel``'s array contract),
so one parallel wrapper, compiled once per argument types (f64 or f32 inputs) and kept
in numba's on-disk cache, serves every layout. A wrapper generated beside each step
loop, calling it directly, had numba link the step loop into the wrapper's parallel
region and compile it a second time there: 0.7-3.0 s of a 4.0-6.8 s first call per
layout on the AMD EPYC machine (``bench/bench_compile.py``, README "Compile time").
Through the pointer, the threads, their schedule (each thread a contiguous block of
tasks) and the bits are the same.

Numba unboxes the pointer object on every call by calling back into Python (it
unpickles the signature, then calls ``_get_wrapper_address``). A stop signal whose
Python handler raises (``study.signals.StopSignals`` turns SIGTERM into
``RunStopped``) could run inside that callback; numba then lost the handler's exception
and failed with an unrelated ``TypeError`` (``_get_wrapper_address() missing 1 required
positional argument: 'sig'``: the failed unpickle ended the callback's argument list).
So, in the main thread, the stop signals that have a Python handler are deferred while
a kernel runs (``deferred_stop_signals``): recorded, and handed to their handler when
the call has returned. A compiled call never ran Python handlers before it returned
anyway, so no stop comes later than it did.
"""

from __future__ import annotations

import contextlib
import signal
import threading

import numba
from numba import types
from numba.experimental.function_type import _get_wrapper_address


def _over_tasks(step, gains, P, force_out, force_mid, eta, wvel, head, n_transient,
                acc_out, diverged_out, hist, tasks):
    for c in numba.prange(tasks.shape[0]):
        step(gains, P, force_out, force_mid, eta, wvel, head, n_transient, acc_out,
             diverged_out, hist, tasks[c:c + 1])


#: The threads over the tasks (compiled once per argument types, kept in numba's cache).
over_tasks = numba.njit(parallel=True, cache=True)(_over_tasks)


#: The signals a run turns into a stop (``optiride.study.signals.STOP_SIGNALS``).
DEFERRED_SIGNALS = tuple(getattr(signal, n) for n in ("SIGINT", "SIGTERM", "SIGHUP")
                         if hasattr(signal, n))


@contextlib.contextmanager
def deferred_stop_signals():
    """Within the block, the stop signals (``DEFERRED_SIGNALS``) that have a Python
    handler only are recorded; on leaving it the handlers are put back and each
    recorded signal is handed to its handler, in order (what it raises is raised
    here). Signals left to the system (default or ignored) are not touched, and outside
    the main thread (where no Python handler runs) it does nothing."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught, old = [], {}
    for s in DEFERRED_SIGNALS:
        handler = signal.getsignal(s)
        if callable(handler):
            old[s] = signal.signal(s, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)
        raised = None
        for s in caught:                  # every one handed over; the first raise wins
            try:
                old[s](s, None)
            except BaseException as exc:  # noqa: BLE001 - re-raised below
                raised = raised or exc
        if raised is not None:
            raise raised


class _StepPointer:
    """A compiled step loop as numba's first-class function of one ``signature``: typed
    ``FunctionType(signature)`` (``_numba_type_``) and passed to ``over_tasks`` as its
    C entry point's address (``__wrapper_address__``), so that ``over_tasks`` is
    compiled for the signature, not for the loop."""

    __slots__ = ("_numba_type_", "_address")

    def __init__(self, step, signature):
        self._numba_type_ = types.FunctionType(signature)
        self._address = _get_wrapper_address(step, signature)   # compiles step if needed

    def __wrapper_address__(self):
        return self._address


class ThreadedKernel:
    """A layout's kernel: ``kernel(gains, P, ..., hist, tasks)`` steps every task of
    ``tasks`` on numba's threads with the compiled serial step loop ``step`` (a numba
    dispatcher; compiled, or loaded from its cache, for the arguments' types on first
    use)."""

    __slots__ = ("step", "_pointers")

    def __init__(self, step):
        self.step = step
        self._pointers = {}

    def __call__(self, *args):
        # what numba's type of each array depends on: dtype, dimensions, layout, whether
        # it is read-only (the process back-end's inputs are read-only memory maps) and
        # aligned
        key = tuple((a.dtype.num, a.ndim, a.flags.c_contiguous, a.flags.f_contiguous,
                     a.flags.writeable, a.flags.aligned) for a in args)
        ptr = self._pointers.get(key)
        if ptr is None:
            ptr = _StepPointer(self.step, numba.void(*(numba.typeof(a) for a in args)))
            self._pointers[key] = ptr
        with deferred_stop_signals():
            over_tasks(ptr, *args)


__all__ = ["DEFERRED_SIGNALS", "ThreadedKernel", "deferred_stop_signals", "over_tasks"]
