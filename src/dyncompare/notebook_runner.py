"""Run a scenario notebook with papermill, in the current Python environment.

The CLI (``dyncompare run`` / ``run-all``) and ``make results`` go through
:func:`run_notebook`. The kernel is the ``python3`` kernelspec, and :func:`ensure_kernel`
makes sure that name starts *this* interpreter (the project's ``.venv``), not a kernel
registered by some other installation.

The kernel is quiet: a run prints only the project's own output (and, when a cell raises,
its traceback, which the CLI prints from the executed notebook).

- Its sockets are encrypted (CurveZMQ keys provisioned by the kernel manager,
  :func:`_transport_encryption`), so it no longer warns "Kernel is running over TCP
  without encryption" on every run.
- Its log drops one record, the ``KeyboardInterrupt caught in kernel.`` that jupyter_client's
  shutdown (SIGINT first, then a shutdown request) provokes when it reaches the kernel
  still inside a handler, as it does right after a failing cell (:class:`ShutdownInterruptFilter`).
  Every other record of the kernel, and anything else it writes to stderr, still shows.
"""

from __future__ import annotations

import logging
import os
import shutil
import sys
from pathlib import Path
from typing import Any, Mapping

from .paths import REPO_ROOT

KERNEL_NAME = "python3"
#: the kernel's log message that :class:`ShutdownInterruptFilter` drops
SHUTDOWN_INTERRUPT_MESSAGE = "KeyboardInterrupt caught in kernel"


class ShutdownInterruptFilter(logging.Filter):
    """Drop the kernel's ``KeyboardInterrupt caught in kernel.`` record, nothing else.

    Installed in the kernel process by :func:`_kernel_arguments` (``IPKernelApp.logging_config``).
    The interrupt it reports is jupyter_client's own, sent on every shutdown; a cell that is
    really interrupted still fails with its ``KeyboardInterrupt`` traceback.
    """

    def filter(self, record: logging.LogRecord) -> bool:
        return not str(record.msg).startswith(SHUTDOWN_INTERRUPT_MESSAGE)


def _kernel_arguments() -> list[str]:
    """Command-line options for the kernel: the console log handler gets the filter."""
    config = {
        "filters": {"shutdown_interrupt": {"()": f"{__name__}.{ShutdownInterruptFilter.__name__}"}},
        "handlers": {"console": {"filters": ["shutdown_interrupt"]}},
    }
    return [f"--IPKernelApp.logging_config={config!r}"]


def _transport_encryption() -> str:
    """The kernel manager's policy: CurveZMQ keys for the kernel where pyzmq has libsodium
    ('auto': used when the kernelspec declares ``supported_encryption: curve``, as
    ipykernel's does), plain TCP (and the kernel's warning about it) otherwise."""
    import zmq

    return "auto" if zmq.has("curve") else "disabled"


def _same_interpreter(executable: str) -> bool:
    """True when ``executable`` is this process's Python (a venv's ``python`` symlinks too)."""
    if executable in {"python", f"python{sys.version_info[0]}", "python%d.%d" % sys.version_info[:2]}:
        return True  # jupyter_client substitutes sys.executable for a bare "python"
    found = shutil.which(executable) or executable
    try:
        return os.path.samefile(found, sys.executable)
    except OSError:
        return False


def ensure_kernel(kernel_name: str = KERNEL_NAME) -> str:
    """Make ``kernel_name`` resolve to a kernel running ``sys.executable``; return its argv[0].

    Environment kernelspecs are preferred over user ones (``JUPYTER_PREFER_ENV_PATH``).
    When the name still resolves to another interpreter, or to nothing, a kernelspec is
    installed into ``sys.prefix`` (``ipykernel install --sys-prefix``).
    """
    os.environ.setdefault("JUPYTER_PREFER_ENV_PATH", "1")
    from jupyter_client.kernelspec import KernelSpecManager, NoSuchKernel

    def resolved() -> str | None:
        try:
            return KernelSpecManager().get_kernel_spec(kernel_name).argv[0]
        except NoSuchKernel:
            return None

    argv0 = resolved()
    if argv0 is not None and _same_interpreter(argv0):
        return argv0
    from ipykernel.kernelspec import install

    install(kernel_name=kernel_name, prefix=sys.prefix, display_name=f"Python 3 ({sys.prefix})")
    argv0 = resolved()
    if argv0 is None or not _same_interpreter(argv0):
        raise RuntimeError(
            f"the Jupyter kernel {kernel_name!r} starts {argv0!r}, not {sys.executable!r}; "
            f"remove the conflicting kernelspec (jupyter kernelspec list) or run 'make venv'"
        )
    return argv0


def run_notebook(
    notebook: str | Path,
    output: str | Path,
    parameters: Mapping[str, Any] | None = None,
    *,
    kernel_name: str = KERNEL_NAME,
    cwd: str | Path = REPO_ROOT,
    progress_bar: bool = False,
    log_output: bool = False,
) -> Path:
    """Execute ``notebook`` with papermill, injecting ``parameters``; return the output path.

    Parameters
    ----------
    notebook : path
        Source notebook (with a cell tagged ``parameters``).
    output : path
        Executed copy; its folder is created.
    parameters : mapping
        Values injected after the ``parameters`` cell (papermill ``-p``).
    kernel_name : str
        Kernelspec, made to resolve to this interpreter by :func:`ensure_kernel`.
    cwd : path
        Working directory of the kernel (the repository root).

    Raises
    ------
    papermill.PapermillExecutionError
        When a cell fails; the partially executed notebook is still written to ``output``.
    """
    import papermill
    from traitlets.config import Config

    ensure_kernel(kernel_name)
    output = Path(output)
    output.parent.mkdir(parents=True, exist_ok=True)
    papermill.execute_notebook(
        str(notebook),
        str(output),
        parameters=dict(parameters or {}),
        kernel_name=kernel_name,
        cwd=str(cwd),
        progress_bar=progress_bar,
        log_output=log_output,
        config=Config(KernelManager={"transport_encryption": _transport_encryption()}),
        extra_arguments=_kernel_arguments(),
    )
    return output
