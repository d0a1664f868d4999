"""The hot kernels compile without reference counting (a regression guard on speed).

numba gives every array view a kernel takes (``mats[M_A]``, a table row, ``y[o : o + n]``)
an atomic reference-count increment and decrement unless the kernel is compiled with
``jit(nrt=False)``; in the BSM right-hand side that was several hundred atomic operations
per evaluation and made it 5x slower (806 ns against 143 ns per evaluation on the compact
multibody case). These tests compile each hot kernel afresh, for the argument types of a
real case, and assert that its LLVM IR calls no ``NRT_`` function.
"""

from __future__ import annotations

import re

import numba
import numpy as np
import pytest

from dyncompare.jit import JIT_ENABLED

pytestmark = pytest.mark.skipif(not JIT_ENABLED, reason="numba JIT disabled (DYNCOMPARE_DISABLE_JIT=1): no compiled code")


def _nrt_calls(dispatcher, *args) -> list[str]:
    """``NRT_*`` functions called by ``dispatcher`` compiled afresh (uncached, so its IR can be
    inspected) with the same options, for the types of ``args``."""
    options = {k: v for k, v in dispatcher.targetoptions.items() if k != "cache"}
    fresh = numba.njit(**options)(dispatcher.py_func)
    fresh.compile(tuple(numba.typeof(a) for a in args))
    ir = "".join(fresh.inspect_llvm().values())
    return sorted(set(re.findall(r"call \S+ @(NRT_\w+)", ir)))


@pytest.fixture(scope="module")
def multibody_case():
    from dyncompare.scenarios import compare_orbit_multibody as mb  # noqa: PLC0415

    return mb.cases(mb.validate_parameters())["compact"]


def test_bsm_rhs_has_no_reference_counting(multibody_case):
    from dyncompare.engines.bsm import kernel  # noqa: PLC0415

    model = kernel.pack(multibody_case)
    args = kernel.KernelArgs(model, kernel.workspace(model))
    y = np.zeros(15)
    assert _nrt_calls(kernel.rhs, 0.0, y, args, np.empty_like(y)) == []
    assert _nrt_calls(kernel.pre_step, 0.0, y, args) == []


def test_bsm_chain_kernels_have_no_reference_counting():
    from dyncompare.engines.bsm import chain_kernel as ck  # noqa: PLC0415

    for f in (ck.chain_kinematics, ck.chain_mass_properties, ck.chain_contributions, ck.chain_derivatives):
        assert f.targetoptions.get("_nrt") is False, f.__name__


def test_fixed_step_loop_has_no_reference_counting():
    from dyncompare.integrator import fixed  # noqa: PLC0415

    assert fixed._fixed_loop.targetoptions.get("_nrt") is False
