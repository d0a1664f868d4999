"""Plot style in one place: one palette for BSM, MuJoCo and the analytic reference."""

from __future__ import annotations

import io
import threading
from contextlib import contextmanager

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import LogLocator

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


#: SVG bytes of a figure's last render, kept on the figure (see :func:`figure_svg_bytes`)
_SVG_ATTR = "_dyncompare_svg_bytes"
#: one render at a time: the render swaps a module attribute of matplotlib for its duration
_RENDER_LOCK = threading.RLock()
#: the text-to-path converter of every SVG renderer made here (see :func:`_shared_text_to_path`)
_TEXT_TO_PATH = None


def figure_svg_bytes(fig) -> bytes:
    """A matplotlib figure as deterministic SVG bytes (project style, fixed hash salt, no date).

    The bytes are rendered once and kept on the figure: the results file and the notebook's
    display (:func:`show`) get the same bytes from one render. Any change to the figure
    after it (an artist set or added, a new size: matplotlib marks the figure *stale*) makes
    the next call render again. Same bytes as ``fig.savefig(buf, format="svg")`` inside
    :func:`project_style` (tests/test_plotting.py compares them), in about half the time.
    """
    cached = getattr(fig, _SVG_ATTR, None)
    if cached is not None and not fig.stale:
        return cached
    data = _render_svg(fig)
    setattr(fig, _SVG_ATTR, data)
    # the render leaves the figure marked stale (savefig restores the layout engine and
    # the dpi it changed); what it drew is what the figure is now
    fig.stale = False
    return data


def _render_svg(fig) -> bytes:
    buf = io.BytesIO()
    with _RENDER_LOCK, project_style(), _shared_text_to_path(), _log_ticks_in_view(fig), _layout_first(fig):
        fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None})
    return buf.getvalue()


@contextmanager
def _shared_text_to_path():
    """Every renderer made inside converts text with one :class:`~matplotlib.textpath.TextToPath`.

    With ``svg.fonttype = 'path'`` the SVG renderer measures and draws text through its own
    converter, whose mathtext parser caches parses per converter; ``savefig`` makes three
    renderers (two to measure the layout, one to draw), so each log axis' ``10^n`` tick label
    was parsed three times per figure, about a fifth of a figure's render. The converter holds
    nothing but caches (fonts, parses), so sharing it changes no byte.
    """
    global _TEXT_TO_PATH
    from matplotlib import text as mtext

    if _TEXT_TO_PATH is None:
        _TEXT_TO_PATH = mtext.TextToPath()
    original = mtext.TextToPath
    mtext.TextToPath = lambda: _TEXT_TO_PATH  # what RendererBase.__init__ calls
    try:
        yield
    finally:
        mtext.TextToPath = original


@contextmanager
def _log_ticks_in_view(fig):
    """For the render, the log axes' locators return only the ticks in view.

    matplotlib's :class:`~matplotlib.ticker.LogLocator` gives ticks a decade or more beyond
    the view, and the axis makes, updates and measures a tick for each (a dozen times per
    render: layout, spines, shared-axis label placement) to draw only those in view: on the
    Pareto figures' log axes about half the ticks. The log formatters label a tick from its
    value and the view alone, so the ticks drawn, their labels and the bytes are the same.
    Only matplotlib's own ``LogLocator`` is swapped (a copy of its state), and put back after.
    """
    swapped = []
    seen = set()
    for ax in fig.axes:
        for axis in (ax.xaxis, ax.yaxis):
            for ticker in (axis.major, axis.minor):  # shared axes share their tickers
                if id(ticker) in seen or type(ticker.locator) is not LogLocator:
                    continue
                seen.add(id(ticker))
                swapped.append((ticker, ticker.locator))
                ticker.locator = _InViewLogLocator.like(ticker.locator)
    try:
        yield
    finally:
        for ticker, locator in swapped:
            ticker.locator = locator


class _InViewLogLocator(LogLocator):
    """A :class:`~matplotlib.ticker.LogLocator` returning only the ticks within the view
    (and a relative 1e-6 beyond each end, more than the axis' own tolerance when it picks
    the ticks to draw: a superset of those)."""

    MARGIN = 1e-6

    @classmethod
    def like(cls, locator: LogLocator) -> "_InViewLogLocator":
        """This locator with ``locator``'s state (base, subs, tick count, axis)."""
        new = cls.__new__(cls)
        new.__dict__.update(vars(locator))
        return new

    def __call__(self):
        locs = np.asarray(super().__call__())
        lo, hi = sorted(self.axis.get_view_interval())
        return locs[(locs >= lo * (1.0 - self.MARGIN)) & (locs <= hi * (1.0 + self.MARGIN))]


@contextmanager
def _layout_first(fig):
    """Run the figure's constrained layout, then let ``savefig`` draw once, without layout.

    ``savefig`` of a figure with a layout engine draws it twice: a pass with drawing disabled
    that runs the layout, then the pass that writes. This runs the layout alone, as that pass
    would (an SVG renderer measures, at the 72 dpi vector formats use), and turns the engine
    off for the writing pass, as ``savefig`` does; figure, canvas, dpi and engine are restored.
    """
    from matplotlib.backends.backend_svg import FigureCanvasSVG
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    engine = fig.get_layout_engine()
    if not isinstance(engine, ConstrainedLayoutEngine) or not fig.axes:
        yield
        return
    canvas, dpi = fig.canvas, fig.dpi
    try:
        FigureCanvasSVG(fig)  # the canvas savefig switches to (the layout measures with its renderer)
        engine.execute(fig)
        fig.dpi = dpi  # finding the renderer left the figure at 72 dpi
        fig.set_layout_engine(None)
        yield
    finally:
        fig.set_layout_engine(engine)
        fig.canvas = canvas
        fig.dpi = dpi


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
