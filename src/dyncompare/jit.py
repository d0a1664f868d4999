"""The one place that decides how kernels are compiled.

Every hot kernel is decorated with :func:`jit`. With the environment variable
``DYNCOMPARE_DISABLE_JIT=1`` (or when numba is missing) the decorator returns the plain
Python function, so the same source runs interpreted; the compiled function always keeps
its Python original as ``.py_func``.
"""

from __future__ import annotations

import os
from typing import Any, Callable

try:  # numba is a declared dependency; the fallback keeps the reference path importable
    import numba as _numba
except ImportError:  # pragma: no cover - exercised only without numba
    _numba = None

JIT_ENABLED: bool = _numba is not None and os.environ.get("DYNCOMPARE_DISABLE_JIT", "0") != "1"


def jit(func: Callable[..., Any] | None = None, *, cache: bool = True, inline: str = "never", nrt: bool = True,
        nogil: bool = False):
    """Compile ``func`` with numba in nopython mode (cached on disk), or return it unchanged.

    Parameters
    ----------
    func : callable
        Kernel taking and returning float64 arrays / scalars in SI units.
    cache : bool
        Cache the machine code across processes (``__pycache__``).
    inline : {"never", "always"}
        numba inlining policy for small helpers.
    nrt : bool
        Keep numba's reference-counted runtime. ``False`` for the allocation-free hot
        kernels (right-hand sides, integrator loops): numba then emits no reference count
        on the array views they take (``mats[M_A]``, ``y[o : o + n]``, a row of a table),
        which otherwise cost an atomic increment and decrement each, several hundred per
        evaluation (the compact BSM right-hand side: 806 ns with them, 143 ns without). A
        kernel compiled so must not allocate (numba refuses to compile it if it does: "NRT
        required but not enabled") nor return an array; the views it takes live only
        while it runs, inside arrays its caller holds.
    nogil : bool
        Release the GIL while the compiled function runs (the integrator loops: two
        propagations in two threads then run on two cores at once; what they call runs
        inside them and needs no option of its own).
    """

    def wrap(f: Callable[..., Any]) -> Callable[..., Any]:
        if not JIT_ENABLED:
            f.py_func = f  # type: ignore[attr-defined]
            return f
        options: dict[str, Any] = {} if nrt else {"_nrt": False}
        if nogil:
            options["nogil"] = True
        return _numba.njit(cache=cache, inline=inline, error_model="numpy", fastmath=False, **options)(f)

    return wrap(func) if func is not None else wrap
