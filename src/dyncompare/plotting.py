"""Plot style in one place: one palette for BSM, MuJoCo and the analytic reference."""

from __future__ import annotations

import io
from contextlib import contextmanager

import matplotlib as mpl
from matplotlib.figure import Figure

#: one colour per engine, used by every figure
PALETTE = {
    "bsm": "#1f77b4",  # blue
    "mujoco": "#d62728",  # red
    "analytic": "#2ca02c",  # green
    "cross": "#6a3d9a",  # purple: engine vs engine
    "basilisk": "#7f7f7f",  # grey: Basilisk reference
}

LABELS = {
    "bsm": "BSM (back-substitution)",
    "mujoco": "MuJoCo",
    "analytic": "Analytic (Kepler)",
    "cross": "BSM vs MuJoCo",
}

STYLE = {
    "figure.figsize": (7.0, 4.2),
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "legend.frameon": False,
    "font.size": 10,
    "svg.fonttype": "path",
}


@contextmanager
def project_style():
    """Matplotlib's defaults plus :data:`STYLE`, whatever the process's global rcParams are
    (other libraries change them: Basilisk sets tick label sizes on import). Figures are
    created and saved inside it, so the same run gives the same SVG bytes in any process."""
    with mpl.rc_context():
        mpl.rcdefaults()
        mpl.rcParams.update(STYLE)
        mpl.rcParams["svg.hashsalt"] = "dyncompare"
        yield


def new_figure(nrows: int = 1, ncols: int = 1, figsize=None, **kwargs):
    """A figure and axes with the project style applied.

    The figure is a bare :class:`matplotlib.figure.Figure`, not registered with pyplot, so
    notebooks show it only where they ``display`` it and nothing leaks between runs.
    """
    with project_style():
        fig = Figure(figsize=figsize or STYLE["figure.figsize"], layout="constrained")
        ax = fig.subplots(nrows, ncols, **kwargs)
    return fig, ax


def figure_svg_bytes(fig) -> bytes:
    """A matplotlib figure as deterministic SVG bytes (project style, fixed hash salt, no date)."""
    buf = io.BytesIO()
    with project_style():
        fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None})
    return buf.getvalue()


def show(fig) -> None:
    """Display a figure in a notebook as the same SVG that is written to the results
    (``image/svg+xml`` output, so the executed notebook and the book carry the figure)."""
    from IPython.display import SVG, display

    display(SVG(data=figure_svg_bytes(fig)))


def show_figures(figures: dict) -> None:
    """Display every figure of a scenario run (see :func:`show`)."""
    try:
        import IPython  # noqa: F401
    except ImportError:  # pragma: no cover
        print(", ".join(figures))
        return
    for fig in figures.values():
        show(fig)


def semilogy_floor(values, floor: float = 1e-18):
    """Values clipped at a tiny floor so exact zeros stay visible on a log axis."""
    import numpy as np

    return np.maximum(np.asarray(values, float), floor)
