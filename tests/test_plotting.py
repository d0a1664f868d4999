"""SVG of a figure: the bytes of a plain ``savefig`` (rendered faster), rendered once per
state of the figure and reused for the results file and the notebook's display."""

from __future__ import annotations

import io

import numpy as np
import pytest

from dyncompare import plotting
from dyncompare.plotting import figure_svg_bytes, new_figure, project_style


def _plain_svg(fig) -> bytes:
    """What ``figure_svg_bytes`` rendered before it was made faster: one plain savefig."""
    buf = io.BytesIO()
    with project_style():
        fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None})
    return buf.getvalue()


def _panels():
    """Two log-log panels sharing y (constrained layout, mathtext tick labels, legends,
    scatter markers, a step line, titles and a suptitle: what the Pareto figures use)."""
    fig, axes = new_figure(ncols=2, figsize=(11.0, 4.6), sharey=True, squeeze=False)
    x = np.logspace(-3, 1, 17)
    for i, ax in enumerate(axes[0]):
        ax.scatter(x, 1e-12 * x ** (2 + i), marker="^", facecolors="none" if i else "C0", edgecolors="C0",
                   label="points")
        ax.step(x, 1e-10 * x ** 3, where="post", color="k", label="frontier")
        ax.axhline(1e-15, ls=":", color="0.35", label="floor")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time [s]")
        ax.set_title(f"panel {i}", fontsize=10)
        ax.legend(fontsize=7, loc="best")
    axes[0][0].set_ylabel("error [rad]")
    fig.suptitle("two panels, $\\alpha$ in the title", fontsize=11)
    return fig, axes


def _narrow_and_wide():
    """Log axes within one decade (minor ticks labelled), over twenty decades (no minor ticks),
    a log twin axis and a log axis with a locator of its own and ticks on the view's edges."""
    from matplotlib.ticker import LogLocator

    fig, axes = new_figure(ncols=3, figsize=(11.0, 4.0))
    axes[0].loglog([2.2e3, 3e3, 8.7e3], [1.5, 2.5, 7.0], "s-")
    axes[1].semilogy([0.0, 1.0, 2.0], [1e-19, 1e-9, 2.0], "o")
    twin = axes[1].twinx()
    twin.semilogy([0.0, 2.0], [3e-2, 40.0], color="C1")
    axes[2].plot([1.0, 300.0], [1.0, 5e4])
    axes[2].set_xscale("log")
    axes[2].set_yscale("log")
    axes[2].yaxis.set_major_locator(LogLocator(numticks=4))
    axes[2].set_xlim(2.0, 1e3)  # a minor and a major tick on the edges of the view: drawn
    axes[2].set_ylim(1.0, 1e5)
    return fig


@pytest.mark.parametrize("make", [lambda: _panels()[0], _narrow_and_wide], ids=["panels", "narrow-and-wide"])
def test_same_bytes_as_a_plain_savefig(make):
    fig = make()
    assert figure_svg_bytes(fig) == _plain_svg(make())


def test_log_locators_put_back_after_the_render():
    fig = _narrow_and_wide()
    before = [(t, t.locator) for ax in fig.axes for a in (ax.xaxis, ax.yaxis) for t in (a.major, a.minor)]
    figure_svg_bytes(fig)
    assert all(t.locator is loc for t, loc in before)
    assert [type(loc).__name__ for _, loc in before].count("LogLocator") >= 8


def test_same_bytes_without_a_layout_engine():
    fig, ax = new_figure()
    fig.set_layout_engine(None)
    ax.semilogy([1, 2, 3], [1e-3, 1e-6, 1e-9], "o-", label="a")
    ax.legend()
    reference, _ = new_figure()
    reference.set_layout_engine(None)
    reference.axes[0].semilogy([1, 2, 3], [1e-3, 1e-6, 1e-9], "o-", label="a")
    reference.axes[0].legend()
    assert figure_svg_bytes(fig) == _plain_svg(reference)


def test_same_input_same_bytes_and_figure_state_restored():
    fig, _ = _panels()
    engine, canvas, dpi = fig.get_layout_engine(), fig.canvas, fig.dpi
    first = figure_svg_bytes(fig)
    assert fig.get_layout_engine() is engine and fig.canvas is canvas and fig.dpi == dpi
    assert figure_svg_bytes(_panels()[0]) == first
    from matplotlib import text as mtext
    from matplotlib.textpath import TextToPath

    assert mtext.TextToPath is TextToPath  # the converter swap is undone
    assert b"<dc:date>" not in first and first.startswith(b"<?xml")


def test_rendered_once_then_reused(monkeypatch):
    fig, _ = _panels()
    renders = []
    real = plotting._render_svg
    monkeypatch.setattr(plotting, "_render_svg", lambda f: renders.append(f) or real(f))
    first = figure_svg_bytes(fig)
    assert figure_svg_bytes(fig) is first and len(renders) == 1


@pytest.mark.parametrize("change", ["title", "new line", "size", "line colour", "axis limits"])
def test_a_change_after_the_render_renders_again(change):
    fig, axes = _panels()
    before = figure_svg_bytes(fig)
    ax = axes[0][0]
    if change == "title":
        ax.set_title("another title")
    elif change == "new line":
        ax.plot([1e-2, 1.0], [1e-8, 1e-4], color="C3")
    elif change == "size":
        fig.set_size_inches(8.0, 4.0)
    elif change == "line colour":
        ax.lines[0].set_color("C2")
    else:
        ax.set_xlim(1e-2, 1.0)
    after = figure_svg_bytes(fig)
    assert after != before
    assert after == _plain_svg(fig)  # and the new render is still the plain savefig's bytes


def test_show_displays_the_bytes_written(monkeypatch):
    pytest.importorskip("IPython")
    import IPython.display

    fig, _ = _panels()
    written = figure_svg_bytes(fig)
    shown = []
    monkeypatch.setattr(IPython.display, "display", lambda obj: shown.append(obj))
    monkeypatch.setattr(plotting, "_render_svg", lambda f: pytest.fail("rendered again for the display"))
    plotting.show(fig)
    assert len(shown) == 1 and shown[0].data == IPython.display.SVG(data=written).data
