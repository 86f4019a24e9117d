"""The threads of the generated kernels: numba's ``prange`` over a task table, calling a
layout's compiled serial step loop (``step_tasks`` of ``optiride.kernel``) through a
function pointer.

Every layout's step loop has the same arguments (``optiride.kernel``'s array contract),
so one parallel wrapper, compiled once per argument types (f64 or f32 inputs) and kept
in numba's on-disk cache, serves every layout. A wrapper generated beside each step
loop, calling it directly, had numba link the step loop into the wrapper's parallel
region and compile it a second time there: 2.2-3.3 s of a 6-7 s first call per layout
on the AMD EPYC machine (``bench/bench_compile.py``). Through the pointer, the threads,
their schedule (each thread a contiguous block of tasks) and the bits are the same.
"""

from __future__ import annotations

import functools

import numba
from numba import types


def _over_tasks(step, gains, P, force_out, force_mid, eta, wvel, head, n_transient,
                acc_out, diverged_out, hist, tasks):
    for c in numba.prange(tasks.shape[0]):
        step(gains, P, force_out, force_mid, eta, wvel, head, n_transient, acc_out,
             diverged_out, hist, tasks[c:c + 1])


@functools.lru_cache(maxsize=None)
def _wrapper(signature):
    """The parallel wrapper for step loops of ``signature`` (a numba signature of the
    step loop's arguments, returning none), compiled (or loaded from numba's cache)."""
    fn = numba.njit(numba.void(types.FunctionType(signature), *signature.args),
                    parallel=True, cache=True)(_over_tasks)
    fn.disable_compile()
    return fn


class ThreadedKernel:
    """A layout's kernel: ``kernel(gains, P, ..., hist, tasks)`` steps every task of
    ``tasks`` on numba's threads with the compiled serial step loop ``step``
    (a numba dispatcher; compiled, or loaded from its cache, for the arguments' types
    on first use)."""

    __slots__ = ("step",)

    def __init__(self, step):
        self.step = step

    def __call__(self, *args):
        signature = numba.void(*(numba.typeof(a) for a in args))
        self.step.get_compile_result(signature)
        _wrapper(signature)(self.step, *args)


__all__ = ["ThreadedKernel"]
