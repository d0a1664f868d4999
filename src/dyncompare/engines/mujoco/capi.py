"""MuJoCo's C API, callable from numba-compiled kernels.

The ``mujoco`` Python package ships its shared library (``libmujoco.so.<version>``) next
to its extension modules; the bindings link against that file. The library is opened with
``ctypes`` (``RTLD_LOCAL``: the handle the bindings already hold, its symbols kept out of the
global namespace, so a second MuJoCo in the process -- Basilisk's own libmujoco -- does not
collide with it) and the address of each function used here is registered with numba's JIT
linker (``llvmlite.binding.add_symbol``). The functions are declared by *name*
(``numba.types.ExternalFunction``) and resolved when the machine code is linked. No address is baked into the compiled code,
which keeps the kernels ``cache=True``-cacheable: a cached kernel is relinked against the
library of the new process at load time, which is why this module must be imported (and the
library loaded) before any kernel that uses it is compiled or loaded from cache.

``mjModel*`` and ``mjData*`` are passed as plain ``int64`` addresses
(``MjModel._address``, ``MjData._address`` of the Python bindings) and turned into pointers
inside the kernel by :func:`as_voidptr`.
"""

from __future__ import annotations

import ctypes
import glob
import os

import mujoco

try:  # numba is a declared dependency; without it only the reference path exists
    import llvmlite.binding as _llvm
    from numba import types as _types
    from numba.core import cgutils as _cgutils
    from numba.extending import intrinsic as _intrinsic
except ImportError:  # pragma: no cover - exercised only without numba
    _llvm = None


def mujoco_library_path() -> str:
    """Absolute path of the ``libmujoco`` shared library bundled with the ``mujoco`` package.

    Raises
    ------
    FileNotFoundError
        If the package directory holds no ``libmujoco.so*`` / ``.dylib`` / ``mujoco.dll``.
    """
    pkg = os.path.dirname(mujoco.__file__)
    candidates = sorted(
        glob.glob(os.path.join(pkg, "libmujoco.so*"))
        + glob.glob(os.path.join(pkg, "libmujoco*.dylib"))
        + glob.glob(os.path.join(pkg, "mujoco.dll"))
    )
    if not candidates:
        raise FileNotFoundError(f"no libmujoco shared library in {pkg}")
    versioned = [c for c in candidates if mujoco.__version__ in os.path.basename(c)]
    return (versioned or candidates)[0]


def model_address(model: mujoco.MjModel) -> int:
    """Address of the ``mjModel`` struct behind ``model``."""
    return int(model._address)


def data_address(data: mujoco.MjData) -> int:
    """Address of the ``mjData`` struct behind ``data``."""
    return int(data._address)


AVAILABLE = False

#: the C functions the compiled kernels call: the parts of MuJoCo's smooth forward dynamics
#: that our models use (see :mod:`.kernels` for what is skipped and why that is exact)
C_FUNCTIONS = ("mj_kinematics", "mj_comPos", "mj_makeM", "mj_factorM", "mj_transmission", "mj_comVel",
               "mj_passive", "mj_rne", "mj_fwdActuation", "mj_fwdAcceleration")


def _register_symbols() -> None:
    lib = ctypes.CDLL(mujoco_library_path(), mode=ctypes.RTLD_LOCAL)
    for name in C_FUNCTIONS:
        _llvm.add_symbol(name, ctypes.cast(getattr(lib, name), ctypes.c_void_p).value)


if _llvm is not None:
    _register_symbols()

    @_intrinsic
    def as_voidptr(typingctx, address):
        """``(void*) address`` for an integer address, inside a compiled kernel."""
        if not isinstance(address, _types.Integer):
            return None

        def codegen(context, builder, signature, args):
            return builder.inttoptr(args[0], _cgutils.voidptr_t)

        return _types.voidptr(address), codegen

    _stage = _types.void(_types.voidptr, _types.voidptr)
    #: body frames (``xpos``, ``xmat``, ``xipos``, ``ximat``) from ``qpos``
    mj_kinematics = _types.ExternalFunction("mj_kinematics", _stage)
    #: CoM-based frames and motion subspaces (``subtree_com``, ``cinert``, ``cdof``)
    mj_comPos = _types.ExternalFunction("mj_comPos", _stage)
    #: joint-space inertia ``qM`` (composite rigid bodies)
    mj_makeM = _types.ExternalFunction("mj_makeM", _stage)
    #: its L^T D L factorization
    mj_factorM = _types.ExternalFunction("mj_factorM", _stage)
    #: actuator lengths and moments (models with actuators)
    mj_transmission = _types.ExternalFunction("mj_transmission", _stage)
    #: CoM-based velocities ``cvel``, ``cdof_dot``
    mj_comVel = _types.ExternalFunction("mj_comVel", _stage)
    #: passive (joint spring-damper) forces ``qfrc_passive``
    mj_passive = _types.ExternalFunction("mj_passive", _stage)
    #: recursive Newton-Euler: with ``flg_acc = 0`` the bias (Coriolis/centrifugal) forces into ``result``
    mj_rne = _types.ExternalFunction("mj_rne", _types.void(_types.voidptr, _types.voidptr, _types.intc,
                                                            _types.voidptr))
    #: actuator forces from ``ctrl``
    mj_fwdActuation = _types.ExternalFunction("mj_fwdActuation", _stage)
    #: ``qacc_smooth`` from passive - bias + actuator + applied (incl. ``xfrc_applied``) forces
    mj_fwdAcceleration = _types.ExternalFunction("mj_fwdAcceleration", _stage)
    AVAILABLE = True
