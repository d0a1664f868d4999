"""Atomic, all-or-nothing writing of results, and the provenance recorded with them.

Every file is written to a temporary file in its destination folder and renamed into
place. A scenario stages all of its files with :class:`ResultSet` and commits them
together at the end, so a failure part-way leaves the previous results intact (no new
JSON beside an old figure).
"""

from __future__ import annotations

import json
import math
import os
import platform
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Any, Callable

import numpy as np

from . import __version__
from .paths import REPO_ROOT


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    if isinstance(obj, Path):
        return str(obj)
    return obj


def json_text(data: dict) -> str:
    """Deterministic JSON text (keys in insertion order, floats as repr, non-finite as null)."""
    return json.dumps(_jsonable(data), indent=2) + "\n"


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


#: permissions of a new results file (``mkstemp`` creates 0600; a results file should get
#: what ``open(path, "w")`` would give, or keep the mode of the file it replaces)
_NEW_FILE_MODE = 0o666 & ~_current_umask()


def _write_temp(target: Path, data: bytes) -> Path:
    """``data`` in a new temporary file beside ``target`` (fsynced, final permissions).

    The temporary file is removed again if anything fails.
    """
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            try:
                mode = os.stat(target).st_mode & 0o7777
            except FileNotFoundError:
                mode = _NEW_FILE_MODE
            os.fchmod(fh.fileno(), mode)
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return Path(tmp)


def _fsync_dir(folder: Path) -> None:
    """Make renames in ``folder`` durable (best effort: not every system can)."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder + rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _write_temp(path, data)
    try:
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)


def atomic_write_text(path: Path, text: str) -> None:
    """Atomic text write (UTF-8)."""
    atomic_write_bytes(path, text.encode("utf-8"))


class ResultSet:
    """Files of one scenario run, staged in memory and written together.

    Examples
    --------
    >>> rs = ResultSet(results_dir)
    >>> rs.add_json("scenarioCompareOrbit.json", summary)
    >>> rs.add_figure("scenarioCompareOrbit_accuracy.svg", fig)
    >>> rs.commit()   # writes every file atomically, or none if staging failed
    """

    def __init__(self, results_dir: Path):
        self.results_dir = Path(results_dir)
        self._files: dict[str, bytes] = {}

    def add_bytes(self, name: str, data: bytes) -> None:
        self._files[name] = data

    def add_text(self, name: str, text: str) -> None:
        self.add_bytes(name, text.encode("utf-8"))

    def add_json(self, name: str, data: dict) -> None:
        self.add_text(name, json_text(data))

    def add_figure(self, name: str, fig) -> None:
        """Stage a matplotlib figure as the SVG of :func:`dyncompare.plotting.figure_svg_bytes`."""
        from . import plotting  # matplotlib only for the runs that write figures

        self.add_bytes(name, plotting.figure_svg_bytes(fig))

    @property
    def names(self) -> list[str]:
        return list(self._files)

    def commit(self) -> list[Path]:
        """Write every staged file: each to a temp file first, then all renamed.

        If anything fails (a temp write, a rename, an interrupt), the files renamed so far
        are rolled back to their previous contents (or removed if they are new), every
        temporary file is removed and the exception propagates: the folder holds the
        previous results or the new ones, never a mixture.
        """
        self.results_dir.mkdir(parents=True, exist_ok=True)
        temps: list[tuple[Path, Path]] = []  # (target, temp)
        backups: dict[Path, Path | None] = {}  # target -> hard link to its previous version
        renamed: list[Path] = []
        try:
            for name, data in self._files.items():
                target = self.results_dir / name
                temps.append((target, _write_temp(target, data)))
            for target, _ in temps:
                backups[target] = self._backup(target)
            for target, tmp in temps:
                os.replace(tmp, target)
                renamed.append(target)
        except BaseException:
            for target in reversed(renamed):
                previous = backups.get(target)
                if previous is not None:
                    os.replace(previous, target)
                else:
                    target.unlink(missing_ok=True)
            for _, tmp in temps:
                tmp.unlink(missing_ok=True)
            for previous in backups.values():
                if previous is not None:
                    previous.unlink(missing_ok=True)
            raise
        for previous in backups.values():
            if previous is not None:
                previous.unlink(missing_ok=True)
        _fsync_dir(self.results_dir)
        return renamed

    def _backup(self, target: Path) -> Path | None:
        """A hard link to (or copy of) the current ``target``, for rollback; None if new."""
        if not target.exists():
            return None
        fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".bak", dir=self.results_dir)
        os.close(fd)
        backup = Path(name)
        link = backup.with_name(backup.name + ".link")
        try:
            try:
                os.link(target, link)
            except OSError:  # file systems without hard links
                shutil.copy2(target, link)
            os.replace(link, backup)
        except BaseException:
            link.unlink(missing_ok=True)
            backup.unlink(missing_ok=True)
            raise
        return backup


def _git(*args: str) -> subprocess.CompletedProcess | None:
    # GIT_OPTIONAL_LOCKS=0: never take (or fail on) index.lock while others use the repository
    env = {**os.environ, "GIT_OPTIONAL_LOCKS": "0"}
    try:
        return subprocess.run(["git", "-C", str(REPO_ROOT), *args], capture_output=True, text=True, timeout=10,
                              env=env)
    except (OSError, subprocess.SubprocessError):
        return None


def git_commit() -> str | None:
    """The repository's HEAD commit hash (40 hex digits, ``-dirty`` appended if tracked
    files are modified), or None outside git / without git.

    Always the hash, also on a tagged commit (``git describe`` would give the tag name).
    """
    head = _git("rev-parse", "--verify", "HEAD")
    if head is None or head.returncode != 0 or not head.stdout.strip():
        return None
    status = _git("status", "--porcelain", "--untracked-files=no")
    dirty = status is not None and status.returncode == 0 and bool(status.stdout.strip())
    return head.stdout.strip() + ("-dirty" if dirty else "")


def environment_versions() -> dict[str, Any]:
    """Versions of what the numbers depend on."""
    import matplotlib
    import mujoco
    import scipy

    try:
        import numba

        numba_version = numba.__version__
    except ImportError:  # pragma: no cover
        numba_version = None
    return {
        "dyncompare": __version__,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "mujoco": mujoco.__version__,
        "numba": numba_version,
        "matplotlib": matplotlib.__version__,
    }


def provenance() -> dict[str, Any]:
    """What a JSON records about how it was made (no timestamps: runs are reproducible)."""
    return {"versions": environment_versions(), "git_commit": git_commit()}


def write_csv_rows(header: list[str], rows: list[list[Any]], fmt: Callable[[Any], str] = str) -> str:
    """CSV text from a header and rows (values formatted by the caller)."""
    lines = [",".join(header)] + [",".join(fmt(v) for v in row) for row in rows]
    return "\n".join(lines) + "\n"
