"""What the notebooks need to read well as book chapters.

* :func:`tag_for_book` marks the cell papermill injected (tag ``injected-parameters``) with
  ``remove-cell`` in an executed notebook, so the book shows the parameters cell of the
  chapter (the defaults, explained) and not papermill's bookkeeping.
* :func:`glue` stores measured numbers for the chapter's prose (MyST-NB ``glue``, shown
  nowhere in the notebook, pasted by ``{glue:text}`key:.3g``` in a markdown cell), so
  no measured number is typed by hand.
* :func:`admonition` is a MyST admonition (warning, note) written from a code cell with
  ``display(Markdown(...))``, for text that depends on the run (e.g. "Basilisk is not
  installed").
"""

from __future__ import annotations

import json
import numbers
import os
import tempfile
from pathlib import Path
from typing import Any

#: tag papermill gives the cell it inserts after the ``parameters`` cell
INJECTED_TAG = "injected-parameters"
#: Jupyter Book / MyST-NB tag that leaves a cell (source and outputs) out of the page
REMOVE_TAG = "remove-cell"
#: the MIME prefix MyST-NB's ``glue(..., display=False)`` gives a stored value
_GLUE_PREFIX = "application/papermill.record/"


def tag_for_book(path: str | Path) -> int:
    """Add ``remove-cell`` to every cell tagged ``injected-parameters`` of the notebook at
    ``path`` (rewritten in place, atomically); return the number of cells so marked.

    A cell already carrying the tag is left as it is (the function is idempotent).
    """
    path = Path(path)
    nb = json.loads(path.read_text(encoding="utf-8"))
    marked = 0
    for cell in nb.get("cells", []):
        tags = cell.setdefault("metadata", {}).setdefault("tags", [])
        if INJECTED_TAG in tags:
            marked += 1
            if REMOVE_TAG not in tags:
                tags.append(REMOVE_TAG)
    if marked:
        text = json.dumps(nb, indent=1, ensure_ascii=False) + "\n"
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(text)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    return marked


def plain(value: Any) -> Any:
    """``value`` as a plain Python number (numpy scalars and 0-d arrays included), so that
    its ``text/plain`` form is a literal MyST-NB can format (``np.float64(0.5)`` is not)."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if hasattr(value, "item") and getattr(value, "ndim", 0) == 0:
        value = value.item()
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        return float(value)
    raise TypeError(f"glue takes a number or a string, got {type(value).__name__}: {value!r}")


def glue(**values: Any) -> None:
    """Store each ``key=value`` for the prose of the chapter, displaying nothing.

    In a markdown cell, ``{glue:text}`key:.3g``` pastes the value with that format when the
    book is built (MyST-NB). Keys must be unique within a notebook.
    """
    try:
        from myst_nb import glue as _glue
    except ImportError:  # the book extra is not installed: store the value the same way
        _glue = _glue_fallback
    for key, value in values.items():
        _glue(key, plain(value), display=False)


def glue_one(name: str, value: Any, display: bool = False) -> None:
    """MyST-NB's ``glue(name, value, display)`` signature, the value made plain first (MyST-NB
    cannot format numpy scalars: ``np.float64(...)`` fails the build)."""
    if not display:
        glue(**{name: value})
        return
    from myst_nb import glue as _glue

    _glue(name, plain(value), display=True)


def _glue_fallback(name: str, variable: Any, display: bool = False) -> None:
    from IPython.display import display as ipy_display

    ipy_display({_GLUE_PREFIX + "text/plain": repr(variable)}, raw=True,
                metadata={"scrapbook": {"name": name, "mime_prefix": _GLUE_PREFIX}})


def admonition(kind: str, title: str, body: str) -> str:
    """A MyST admonition (``kind``: ``warning``, ``note``, ``important``, ...) titled
    ``title``; render it with ``display(Markdown(admonition(...)))``."""
    if kind not in {"attention", "caution", "danger", "error", "hint", "important", "note", "seealso", "tip",
                    "warning"}:
        raise ValueError(f"parameter 'kind' = {kind!r} is invalid: expected a MyST admonition name")
    return f"```{{admonition}} {title}\n:class: {kind}\n\n{body.strip()}\n```\n"
