"""The monotonic clock, read from inside a compiled loop.

A run is timed with :func:`time.perf_counter` around the propagation (the runtime
protocol). When the studies run their tasks in worker *threads*, that span also holds the
time the thread waits for the GIL after a compiled loop returns: the loop releases the GIL
while it runs (``nogil``), and another thread running Python keeps it for up to the
interpreter's switch interval (5 ms) before this one gets it back: a 1.4 ms run beside a
Python-busy thread read 6.7 ms. That wait is the threads' artifact, not the run's cost.

:func:`monotonic_ns` reads ``CLOCK_MONOTONIC`` -- the clock behind ``time.perf_counter``
on Linux (:data:`SAME_CLOCK` says whether it is on this machine) -- as the last thing a
compiled loop does before it returns, so the caller can tell how long it waited between the
loop's end and its own next statement (:func:`return_wait_ns`), and subtract that wait
from the span. Returning itself (the GIL taken back uncontended, the result tuple boxed)
costs 2-15 us here; :data:`RETURN_ALLOWANCE_NS` of it is kept in the runtime, so only a
real wait is taken out and an uncontended run's time is unchanged. Interpreted (the
reference path, or without numba) :func:`monotonic_ns` is ``time.perf_counter_ns`` itself.
"""

from __future__ import annotations

import sys
import time

#: CLOCK_MONOTONIC's id in Linux's <time.h>
_CLOCK_MONOTONIC = 1

#: the part of a return's gap that is not counted as a wait [ns]: returning from a compiled
#: loop uncontended took 2-15 us (5th-99th percentile) on the project's machine
RETURN_ALLOWANCE_NS = 20_000

#: the compiled clock and ``time.perf_counter`` read the same clock on this machine
SAME_CLOCK: bool = (sys.platform.startswith("linux")
                    and time.get_clock_info("perf_counter").implementation == "clock_gettime(CLOCK_MONOTONIC)")


def monotonic_ns() -> int:
    """``time.perf_counter_ns()``: the monotonic clock [ns] (compiled: ``clock_gettime``)."""
    return time.perf_counter_ns()


def return_wait_ns(loop_end_ns: int) -> int:
    """How long [ns] this thread waited for the GIL after a compiled loop stamped
    ``loop_end_ns`` as it returned: the gap to now beyond :data:`RETURN_ALLOWANCE_NS`; 0
    where the two clocks differ (no correction is made there)."""
    if not SAME_CLOCK:
        return 0
    return max(0, time.perf_counter_ns() - loop_end_ns - RETURN_ALLOWANCE_NS)


try:  # numba is a declared dependency; without it only the interpreted clock exists
    from llvmlite import ir as _ir
    from numba import types as _types
    from numba.core import cgutils as _cgutils
    from numba.extending import intrinsic as _intrinsic, overload as _overload
except ImportError:  # pragma: no cover - exercised only without numba
    _overload = None

if _overload is not None:

    @_intrinsic
    def _clock_gettime_ns(typingctx):
        """``clock_gettime(CLOCK_MONOTONIC)`` as int64 nanoseconds (a ``timespec`` on the
        stack; the symbol is libc's, resolved when the machine code is linked, so a kernel
        that uses it stays disk-cacheable). 0 where the clocks differ."""

        def codegen(context, builder, signature, args):
            i64 = _ir.IntType(64)
            if not SAME_CLOCK:
                return _ir.Constant(i64, 0)
            timespec = _ir.LiteralStructType([i64, i64])  # tv_sec, tv_nsec (64-bit Linux)
            fnty = _ir.FunctionType(_ir.IntType(32), [_ir.IntType(32), timespec.as_pointer()])
            fn = _cgutils.get_or_insert_function(builder.module, fnty, "clock_gettime")
            ts = _cgutils.alloca_once(builder, timespec)
            builder.call(fn, [_ir.Constant(_ir.IntType(32), _CLOCK_MONOTONIC), ts])
            sec = builder.load(_cgutils.gep_inbounds(builder, ts, 0, 0))
            nsec = builder.load(_cgutils.gep_inbounds(builder, ts, 0, 1))
            return builder.add(builder.mul(sec, _ir.Constant(i64, 1_000_000_000)), nsec)

        return _types.int64(), codegen

    @_overload(monotonic_ns, jit_options={"cache": True})
    def _monotonic_ns_compiled():
        def impl():
            return _clock_gettime_ns()

        return impl


__all__ = ["RETURN_ALLOWANCE_NS", "SAME_CLOCK", "monotonic_ns", "return_wait_ns"]
