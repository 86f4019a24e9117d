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

The pointer goes in as a plain integer (the address of the step loop's C entry point,
taken once in Python by ``_get_wrapper_address``) and is called from native code by
``_call_step``, an intrinsic that emits the indirect call. Numba's own first-class
function argument would do the same call, but it unboxes the function object on
every call by calling back into Python (unpickling the signature, then
``_get_wrapper_address``); a stop signal whose Python handler raises
(``study.signals.StopSignals`` turns SIGTERM into ``RunStopped``) could run inside that
callback, and numba then lost the handler's exception and failed with an unrelated
``TypeError`` (``_get_wrapper_address() missing 1 required positional argument:
'sig'``). Unboxing an integer runs no Python.
"""

from __future__ import annotations

import numba
from llvmlite import ir
from numba import types
from numba.core.extending import intrinsic
from numba.experimental.function_type import _get_wrapper_address


@intrinsic
def _call_step(typingctx, address, gains, P, force_out, force_mid, eta, wvel, head,
               n_transient, acc_out, diverged_out, hist, tasks):
    """Call the C entry point at ``address`` (an integer) with the step loop's twelve
    arguments, as numba calls a first-class function's C entry point: every argument
    by its native value type, nothing returned."""
    args = (gains, P, force_out, force_mid, eta, wvel, head, n_transient, acc_out,
            diverged_out, hist, tasks)
    sig = types.void(address, *args)

    def codegen(context, builder, signature, llargs):
        fnty = ir.FunctionType(context.get_value_type(types.void),
                               [context.get_value_type(t) for t in signature.args[1:]])
        fn = builder.inttoptr(llargs[0], fnty.as_pointer())
        builder.call(fn, llargs[1:])
        return context.get_dummy_value()

    return sig, codegen


def _over_tasks(address, gains, P, force_out, force_mid, eta, wvel, head, n_transient,
                acc_out, diverged_out, hist, tasks):
    for c in numba.prange(tasks.shape[0]):
        _call_step(address, gains, P, force_out, force_mid, eta, wvel, head, n_transient,
                   acc_out, diverged_out, hist, tasks[c:c + 1])


#: The threads over the tasks (compiled once per argument types, kept in numba's cache).
over_tasks = numba.njit(parallel=True, cache=True)(_over_tasks)


def step_address(step, signature):
    """The address [int] of the C entry point of the compiled step loop ``step`` (a
    numba dispatcher) for ``signature``, compiling it (or loading it from numba's cache)
    if needed. Valid while ``step`` is alive."""
    return _get_wrapper_address(step, signature)


class ThreadedKernel:
    """A layout's kernel: ``kernel(gains, P, ..., hist, tasks)`` steps every task of
    ``tasks`` on numba's threads with the compiled serial step loop ``step`` (a numba
    dispatcher; compiled, or loaded from its cache, for the arguments' types on first
    use)."""

    __slots__ = ("step", "_addresses")

    def __init__(self, step):
        self.step = step
        self._addresses = {}

    def __call__(self, *args):
        # what numba's type of each array depends on: dtype, dimensions, layout, whether
        # it is read-only (the process back-end's inputs are read-only memory maps) and
        # aligned
        key = tuple((a.dtype.num, a.ndim, a.flags.c_contiguous, a.flags.f_contiguous,
                     a.flags.writeable, a.flags.aligned) for a in args)
        address = self._addresses.get(key)
        if address is None:
            address = step_address(self.step, numba.void(*(numba.typeof(a) for a in args)))
            self._addresses[key] = address
        over_tasks(address, *args)


__all__ = ["ThreadedKernel", "over_tasks", "step_address"]
