"""Basilisk's trajectories of the validation cases, kept on disk between runs.

The validation propagates every case on Basilisk's engines (minutes for the chain cases,
nearly all of :mod:`.validation`'s time), and the same cases run twice in a row where the
book is built and then tested. A Basilisk trajectory is a function of the case, of the
engine, of the Basilisk version and of our code that builds Basilisk's simulation from the
case; its file here is named by a SHA-256 of all four (the case pickled, the package digest
of every ``.py`` file of dyncompare: :func:`~dyncompare.integrator.loop_cache.package_digest`),
so a change to any of them is a new file and a Basilisk run (the files of one source tree
share a folder; only the :data:`KEEP_TREES` latest trees are kept). What is read from the cache
says so: ``extras["cache_written_utc"]`` (when the run that wrote it ended) and
``extras["cache_file"]``; the validation reports which cases' Basilisk runs it read.

Only trajectories are kept: timed comparisons (``bench-basilisk``, the Pareto studies'
side-by-side) always run Basilisk. ``$DYNCOMPARE_BASILISK_CACHE`` names the folder
(default ``~/.cache/dyncompare/basilisk``); ``off`` turns the cache off.
"""

from __future__ import annotations

import hashlib
import os
import pickle
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ..engines import Trajectory
from ..integrator.loop_cache import package_digest
from ..paths import writable_cache_folder
from ..runner import plan

#: environment variable naming the cache folder, or ``off``
CACHE_ENV = "DYNCOMPARE_BASILISK_CACHE"
#: the format of a cache file (part of its key)
FORMAT = "dyncompare-basilisk-trajectory-1"


def cache_dir() -> Path | None:
    """The cache folder, created if needed: ``$DYNCOMPARE_BASILISK_CACHE``, else
    ``$XDG_CACHE_HOME/dyncompare/basilisk``, else ``~/.cache/dyncompare/basilisk``; None when
    the variable is ``off`` or the folder cannot be written."""
    value = os.environ.get(CACHE_ENV, "")
    if value.strip().lower() == "off":
        return None
    return writable_cache_folder("basilisk", value or None)


def cache_key(case: Any, engine: str) -> str:
    """SHA-256 of the format, the engine name, the Basilisk version, the package digest and
    the pickled case."""
    from . import basilisk  # noqa: PLC0415 - Basilisk only where a Basilisk run is asked for

    h = hashlib.sha256()
    for part in (FORMAT, engine, basilisk.BASILISK_VERSION, package_digest()):
        h.update(part.encode())
        h.update(b"\0")
    h.update(pickle.dumps(case, protocol=5))
    return h.hexdigest()


def cached_execute(case: Any, engine: str) -> Trajectory:
    """The trajectory of ``plan(case, engine).execute()``: read from the cache when this
    case, engine, Basilisk and code ran before, else run and written there (atomically: a
    temporary file, then a rename). An unreadable cache file is run again and replaced."""
    folder = cache_dir()
    path = None if folder is None else folder / package_digest()[:16] / f"{cache_key(case, engine)}.pkl"
    if path is not None and path.exists():
        try:
            with path.open("rb") as f:
                stored = pickle.load(f)
            if stored["format"] == FORMAT and isinstance(stored["trajectory"], Trajectory):
                traj = stored["trajectory"]
                return replace(traj, extras={**traj.extras, "cache_written_utc": stored["written_utc"],
                                             "cache_file": str(path)})
        except Exception:  # noqa: BLE001 - a damaged or foreign file: run again and replace it
            pass
    traj = plan(case, engine).execute()
    if path is not None:
        _write(path, {"format": FORMAT, "written_utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                      "trajectory": traj})
    return traj


#: source trees whose files are kept (the folders of the others are removed, oldest first):
#: one validation's Basilisk trajectories take about 250 MB (every step of the chain cases)
KEEP_TREES = 1


def _prune(current: Path, keep: int = KEEP_TREES) -> None:
    """Remove the source-tree folders beside ``current`` but the ``keep - 1`` most recently
    written."""
    import shutil  # noqa: PLC0415

    others = sorted((d for d in current.parent.iterdir() if d.is_dir() and d != current),
                    key=lambda d: d.stat().st_mtime, reverse=True)
    for old in others[keep - 1:]:
        shutil.rmtree(old, ignore_errors=True)


def _write(path: Path, stored: dict) -> None:
    try:
        new_tree = not path.parent.exists()
        path.parent.mkdir(parents=True, exist_ok=True)
        if new_tree:
            _prune(path.parent)
    except OSError:
        return
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            pickle.dump(stored, f, protocol=5)
        os.replace(tmp, path)
    except Exception:  # noqa: BLE001 - a full disk, an unpicklable extra: the run stands, uncached
        try:
            os.unlink(tmp)
        except OSError:
            pass


@dataclass(frozen=True)
class CachedRun:
    """A Basilisk run of ``case`` on ``engine`` through the cache (:func:`cached_execute`)."""

    case: Any
    engine: str

    def execute(self) -> Trajectory:
        return cached_execute(self.case, self.engine)
