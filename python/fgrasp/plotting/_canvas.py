"""Figures drawn through matplotlib's Agg canvas directly: no pyplot, so the user's backend and
pyplot's global state are never touched. matplotlib is imported only when a figure is made."""

from __future__ import annotations


def figure(figsize: tuple[float, float]):
    """A new matplotlib ``Figure`` with an Agg canvas attached (``savefig`` writes PNG)."""
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:  # an optional dependency: say how to get it
        raise ImportError("fgrasp's figures need matplotlib: pip install 'fgrasp[plot]'") from None
    fig = Figure(figsize=figsize)
    FigureCanvasAgg(fig)
    return fig


def subplots(nrows: int = 1, ncols: int = 1, *, figsize: tuple[float, float], **kwargs):
    """``(figure, axes)`` as ``pyplot.subplots`` gives them, without pyplot."""
    fig = figure(figsize)
    return fig, fig.subplots(nrows, ncols, **kwargs)
