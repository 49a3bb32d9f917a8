"""Figures (the presentation layer): the colours, notation, result type and layout helpers."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from numpy.typing import NDArray

from .._namespace import public_dir

__all__ = ["COLOURS", "LABELS", "MOST_SWITCH_LABELS", "Plot"]

#: Colours used throughout: arm, leg, body, and the two families of arcs.
COLOURS = {"q1": "tab:blue", "q2": "tab:orange", "q3": "tab:green",
           "I": "tab:blue", "II": "tab:red", "body": "0.15", "arm": "tab:blue",
           "leg": "tab:orange"}

#: The symbols of every figure (matplotlib mathtext): errors q = state − target.
LABELS = {
    "q1": r"$q_1 = \psi_1 - \psi_{1,\mathrm{target}}$",
    "q2": r"$q_2 = \psi_2 - \psi_{2,\mathrm{target}}$",
    "q3": r"$q_3 = \theta - \theta_{\mathrm{target}}$",
    "eta": r"$\eta = q_1 = q_2$",
    "u1": r"$u_1 = \dot\psi_1$",
    "u2": r"$u_2 = \dot\psi_2$",
    "psi1": r"$\psi_1$",
    "psi2": r"$\psi_2$",
    "theta": r"$\theta$",
}

#: Most switching times labelled on one axis (t1, t2, …); more are thinned out.
MOST_SWITCH_LABELS = 12


@dataclass(frozen=True)
class Plot:
    """What a plot function drew.

    Attributes
    ----------
    figure : Figure
    ax : Axes
    artists : dict
        Artist (or list of artists) by name, e.g. ``"h1"``, ``"example"``.
    """

    figure: Figure
    ax: Axes
    artists: dict[str, Any] = field(default_factory=dict)


def _axes(ax: Axes | None, size: tuple[float, float] = (6.4, 4.8)) -> Axes:
    if ax is not None:
        return ax
    # A bare Figure, not pyplot: no global state, nothing to close, no display.
    figure = Figure(figsize=size, dpi=100, layout="constrained")
    return figure.add_subplot()


def _legend_below(ax: Axes, handles: Sequence | None = None, *, ncols: int = 3):
    """A compact legend in rows under the axes (a figure legend), or inside if the axes share.

    On a figure of its own with constrained layout (every figure this module
    makes) the legend goes below the x label, taking a strip of the height
    and none of the width; on an axes that shares its figure it is put inside,
    where it covers the least data (``loc="best"``).
    """
    if handles is None:
        handles, _ = ax.get_legend_handles_labels()
    labels = [handle.get_label() for handle in handles]
    figure = ax.figure
    engine = figure.get_layout_engine()
    alone = len(figure.axes) == 1 and engine is not None and "Constrained" in type(engine).__name__
    if alone:
        return figure.legend(handles, labels, loc="outside lower center", ncols=ncols,
                             fontsize=8, frameon=False, columnspacing=1.6, handlelength=2.2)
    return ax.legend(handles, labels, loc="best", fontsize=7, framealpha=0.9)


def _fit_to_aspect(ax: Axes) -> None:
    """Shrink the height of an equal-aspect axes' figure to what is drawn: no empty bands.

    The equal aspect shrinks the drawn box inside the slot constrained layout
    gives the axes, leaving empty bands above and below; the figure's height
    is cut to the height of everything drawn, plus the layout's padding (the
    layout is redone when the figure is next drawn).
    """
    figure = ax.figure
    for _ in range(2):  # the second pass takes up what the new layout changed
        figure.draw_without_rendering()
        content = figure.get_tightbbox()  # inches
        figure.set_size_inches(figure.get_figwidth(), content.height + 0.1)


def _parameters(plan) -> str:
    """``P0 = … kg·m²/s, u_m = … rad/s`` for a title."""
    momentum = f"{plan.momentum:.4g}".replace("-", "−")  # a minus sign, as on the axes
    return rf"$P_0$ = {momentum} kg·m²/s, $u_m$ = {plan.u_max:.4g} rad/s"


def _points_per_unit(ax: Axes) -> tuple[float, float]:
    """Approximate size of one data unit in points along x and y (from the axes' position)."""
    box = ax.get_position()
    figure = ax.figure
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    return (box.width * figure.get_figwidth() * 72.0 / (x1 - x0),
            box.height * figure.get_figheight() * 72.0 / (y1 - y0))


def _free_offset(ax: Axes, point: Sequence[float], obstacles: NDArray, text: str, *,
                 distance: float = 6.0, fontsize: float = 9.0) -> dict:
    """Where to put a label beside ``point`` so that it keeps clear of ``obstacles`` (data, (N, 2)).

    Tries the eight compass directions (diagonals first) and keeps the one
    whose text box is farthest from every obstacle and inside the axes.
    Returns the keyword arguments of :meth:`~matplotlib.axes.Axes.annotate`
    (``xytext`` in points, ``ha``, ``va``).
    """
    sx, sy = _points_per_unit(ax)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    width, height = 0.62 * fontsize * len(text) + 2.0, 1.2 * fontsize
    px = (np.asarray(obstacles)[:, 0] - point[0]) * sx
    py = (np.asarray(obstacles)[:, 1] - point[1]) * sy
    here = ((point[0] - x0) * sx, (point[1] - y0) * sy)
    size = ((x1 - x0) * sx, (y1 - y0) * sy)
    best = None
    for angle in (45, 135, 315, 225, 0, 90, 180, 270):
        dx, dy = math.cos(math.radians(angle)), math.sin(math.radians(angle))
        ox, oy = dx * distance, dy * distance
        ha = "left" if dx > 0.3 else "right" if dx < -0.3 else "center"
        va = "bottom" if dy > 0.3 else "top" if dy < -0.3 else "center"
        left = ox if ha == "left" else ox - width if ha == "right" else ox - width / 2
        bottom = oy if va == "bottom" else oy - height if va == "top" else oy - height / 2
        inside = (0.0 <= here[0] + left and here[0] + left + width <= size[0]
                  and 0.0 <= here[1] + bottom and here[1] + bottom + height <= size[1])
        gap_x = np.maximum(np.maximum(left - px, px - (left + width)), 0.0)
        gap_y = np.maximum(np.maximum(bottom - py, py - (bottom + height)), 0.0)
        clearance = float(np.min(np.hypot(gap_x, gap_y))) if px.size else math.inf
        score = (inside, clearance)
        if best is None or score > best[0]:
            best = (score, {"xytext": (ox, oy), "ha": ha, "va": va})
    return best[1]


__dir__ = public_dir(__all__)
