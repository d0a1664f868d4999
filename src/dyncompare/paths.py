"""Absolute paths of the repository, so code works from any working directory."""

from __future__ import annotations

import os
from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
REPO_ROOT = PACKAGE_DIR.parent.parent
RESULTS_DIR = REPO_ROOT / "results"
NOTEBOOKS_DIR = REPO_ROOT / "notebooks"
BOOK_DIR = REPO_ROOT / "book"


def resolve_results_dir(results_dir: str | Path | None) -> Path:
    """Return the absolute results folder.

    Parameters
    ----------
    results_dir : str, Path or None
        ``None`` or ``"results"`` gives the repository's ``results/`` folder; any other
        relative path is taken relative to the current working directory.
    """
    if results_dir is None or str(results_dir) == "results":
        return RESULTS_DIR
    return Path(results_dir).expanduser().resolve()


def writable_cache_folder(name: str, folder: str | Path | None = None) -> Path | None:
    """``folder`` (default ``$XDG_CACHE_HOME/dyncompare/<name>``, else
    ``~/.cache/dyncompare/<name>``), created if needed; None if it cannot be written."""
    if not folder:
        folder = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "dyncompare" / name
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return folder if os.access(folder, os.W_OK) else None
