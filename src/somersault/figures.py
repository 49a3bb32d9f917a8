"""Figures (the presentation layer): the paper's Figs. 2–5(c), drawn from the package's functions.

Presentation only: the layers below (model, planners, verification, dive)
never import this module, and nothing here plans a motion: every plan drawn
is passed in. Every function takes an optional ``ax`` (a new figure is made if
it is None), draws on it and returns a :class:`Plot` holding the figure, the
axes and the artists it drew, by name. Every curve comes from the package's
functions (the plan's closed forms, :class:`~somersault.reduced.ReducedSystem`,
:func:`~somersault.simulate`, :mod:`~somersault.kinematics`); nothing is
re-derived here. They work on the Agg backend with no display.

One notation throughout (:data:`LABELS`): ``q = state − target``, i.e.
``q1 = ψ1 − ψ1,target``, ``q2 = ψ2 − ψ2,target``, ``q3 = θ − θtarget``, and
``η = q1 = q2`` on the reduced-order surface. Figures are laid out for 100 dpi
on screen and stay sharp at any dpi they are saved with.

Requires the ``figures`` extra (matplotlib).
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle
from numpy.typing import NDArray

from ._namespace import public_dir
from .body import Body
from .kinematics import SegmentPositions, segment_positions
from .planners.bang_bang import Plan, initial_region, phase_one
from .simulation import Simulation, simulate

__all__ = [
    "Plot",
    "LABELS",
    "plot_regions",
    "plot_h_functions",
    "plot_phase_portrait",
    "plot_states",
    "plot_inputs",
    "plot_filmstrip",
    "draw_body",
    "head_circle",
    "body_outline",
    "head_handle",
    "plot_comparison",
    "paper_figures",
    "motion_figures", "COLOURS"]

logger = logging.getLogger(__name__)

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


# -- Fig. 2 ------------------------------------------------------------------


def plot_regions(plan: Plan | None = None, *, samples: Sequence[tuple[float, float]] | None = None,
                 extent: float = 1.0, ax: Axes | None = None) -> Plot:
    """Fig. 2: the (q1, q2) plane, the reduced-order surface and phase 1.

    Parameters
    ----------
    plan : Plan, optional
        Its own phase 1 is drawn bold (the example's, in the paper).
    samples : sequence of (q1, q2), optional
        Initial joint errors (rad) whose phase-1 paths are drawn as arrows; by
        default two in each region.
    extent : float
        Half-width of the plotted square (rad).

    Returns
    -------
    Plot
        Artists ``"surface"``, ``"boundary"``, ``"labels"`` (the four region
        names), ``"arrows"``, ``"legend"``, and with a plan ``"example"`` and
        ``"example_start"``.
    """
    own_figure = ax is None
    ax = _axes(ax, (6.0, 6.6))
    if samples is None:
        a, b = 0.8 * extent, 0.3 * extent
        samples = [(b, a), (-b, a), (-a, b), (-a, -b), (b, -a), (-b, -a), (a, b), (a, -b)]
    line = np.array([-extent, extent])
    surface, = ax.plot(line, line, color="k", lw=1.8, label=r"ROS I: $q_1 = q_2$")
    boundary, = ax.plot(line, -line, color="0.5", lw=1.0, ls="--",
                        label=r"boundary $q_1 + q_2 = 0$")
    labels = []
    for region, (x, y) in {1: (0.0, 0.85), 2: (-0.8, 0.0), 3: (0.0, -0.85), 4: (0.8, 0.0)}.items():
        labels.append(ax.text(x * extent, y * extent, f"Reg. {region}", ha="center",
                              va="center", fontsize=11,
                              bbox=dict(boxstyle="round", fc="white", ec="0.7")))
    arrows = []
    for q1, q2 in samples:
        arrows.append(_phase_one_arrow(ax, q1, q2, lw=1.0, color="0.35"))
    artists = {"surface": surface, "boundary": boundary, "labels": labels, "arrows": arrows}
    if plan is not None:
        q1, q2 = plan.x0[0] - plan.target[0], plan.x0[1] - plan.target[1]
        artists["example"] = _phase_one_arrow(ax, q1, q2, lw=3.0, color="tab:red")
        artists["example_start"], = ax.plot([q1], [q2], "o", color="tab:red", ms=7,
                                            label=f"example $x_0$ (Reg. {initial_region(q1, q2)})")
    ax.set_xlim(-extent, extent)
    ax.set_ylim(-extent, extent)
    ax.set_aspect("equal")
    ax.set_xlabel(LABELS["q1"] + " [rad]")
    ax.set_ylabel(LABELS["q2"] + " [rad]")
    ax.set_title("Fig. 2: phase 1 to the reduced-order surface")
    artists["legend"] = _legend_below(ax, ncols=3)
    if own_figure:
        _fit_to_aspect(ax)
    return Plot(ax.figure, ax, artists)


def _phase_one_arrow(ax: Axes, q1: float, q2: float, **style):
    # Phase 1 is a straight line at 45°: (q1 ± u t, q2 ∓ u t) until q1 = q2;
    # its end point (η1, η1) is independent of the speed.
    _, _, eta1 = phase_one(q1, q2, 1.0)
    return ax.annotate("", xy=(eta1, eta1), xytext=(q1, q2),
                       arrowprops=dict(arrowstyle="-|>", shrinkA=0, shrinkB=0, **style))


# -- Fig. 3 ------------------------------------------------------------------


def plot_h_functions(plan: Plan, *, eta_range: tuple[float, float] = (-2 * math.pi, 2 * math.pi),
                     ax: Axes | None = None) -> Plot:
    """Fig. 3: h1(η) and h2(η) (eqs. 16, 20) after the branch correction of eq. (17).

    The same functions with the uncorrected arctangent are drawn faintly, so
    the jumps the correction removes are visible. The title states the
    plan's P0 (kg·m²/s) and u_m (rad/s), on which both functions depend.

    Parameters
    ----------
    plan : Plan
        A two-switch plan (its ``reduced`` system, ``momentum``, ``u_max``).
    eta_range : (float, float)
        Plotted range of η (rad).
    """
    ax = _axes(ax)
    reduced = plan.reduced
    eta = np.linspace(*eta_range, 2001)
    artists = {}
    for name, W, direction in (("h1", reduced.W4, -1), ("h2", reduced.W5, 1)):
        colour = COLOURS["I" if direction < 0 else "II"]
        index = name[1]
        corrected = reduced.h(eta, direction)
        # h with the raw arctangent: the same closed form, minus the branch offsets kπ.
        offset = reduced.branch_arctan(eta) - reduced.raw_arctan(eta)
        raw = corrected - (2.0 * W - reduced.W3) / reduced.S * offset
        raw[1:][np.abs(np.diff(raw)) > 1.0] = np.nan  # do not join across the jumps
        artists[f"{name}_uncorrected"], = ax.plot(
            eta, raw, color=colour, lw=1.0, alpha=0.3,
            label=rf"$h_{index}$, plain arctan (eq. {16 if direction < 0 else 20})")
        artists[name], = ax.plot(
            eta, corrected, color=colour, lw=2.0,
            label=rf"$h_{index}(\eta)$, $u = {'-' if direction < 0 else '+'}u_m$ (eq. 17)")
    for k in range(math.ceil(eta_range[0] / (2 * math.pi) - 0.5),
                   math.floor(eta_range[1] / (2 * math.pi) - 0.5) + 1):
        ax.axvline((2 * k + 1) * math.pi, color="0.8", lw=0.8, zorder=0)
    ax.set_xlabel(LABELS["eta"] + " [rad]")
    ax.set_ylabel(r"$h(\eta)$ [rad]")
    ax.set_title(r"Fig. 3: $h_1(\eta)$ and $h_2(\eta)$" + "\n" + _parameters(plan), fontsize=11)
    artists["legend"] = ax.legend(loc="best", fontsize=8, framealpha=0.95)
    return Plot(ax.figure, ax, artists)


# -- Fig. 4 ------------------------------------------------------------------


def plot_phase_portrait(plan: Plan, *, constants: Sequence[float] | None = None,
                        ax: Axes | None = None) -> Plot:
    """Fig. 4: the (η, q3) phase portrait of the reduced system and the planned path.

    Families I (u = −u_m, moving left) and II (u = +u_m, moving right) are
    ``q3 = h(η) + C`` for a range of constants C. The plan's path from
    (η(t1), q3(t1)) through the switch to the origin is drawn bold, and the
    two invariant manifolds through the origin (C = 0) dashed on top of it,
    so the last arc is seen to run along one of them.

    Returns
    -------
    Plot
        Artists ``"I"``, ``"II"`` (lists of family lines), ``"manifold_I"``,
        ``"manifold_II"``, ``"example"`` (the path, η and q3 in rad),
        ``"points"`` and ``"point_labels"`` (t1, t2, T), ``"legend"``.
    """
    ax = _axes(ax, (8.0, 6.2))
    reduced = plan.reduced
    low = min(plan.eta1, plan.eta2, 0.0) - 1.0
    high = max(plan.eta1, plan.eta2, 0.0) + 1.0
    eta = np.linspace(low, high, 600)
    q_low = min(plan.q3_t1, float(reduced.h(plan.eta2, -plan.first_direction)), 0.0) - 1.0
    q_high = max(plan.q3_t1, 0.0) + 1.0
    if constants is None:
        spread = (q_high - q_low) + abs(float(reduced.h1(eta[0]))) + abs(float(reduced.h1(eta[-1])))
        constants = np.linspace(-spread, spread, 25)
    ax.set_xlim(low, high)
    ax.set_ylim(q_low, q_high)
    artists: dict[str, Any] = {"I": [], "II": []}
    for family, direction in (("I", -1), ("II", 1)):
        h = reduced.h(eta, direction)
        for C in constants:
            line, = ax.plot(eta, h + C, color=COLOURS[family], lw=0.6, alpha=0.35)
            artists[family].append(line)
            _direction_arrow(ax, eta, h + C, direction, COLOURS[family], (q_low, q_high))
        artists[family][0].set_label(
            f"family {family}: $u = {'-' if direction < 0 else '+'}u_m$")
    times = np.linspace(plan.t1, plan.T, 400)
    states = plan.x(times)
    path_eta = states[:, 0] - plan.target[0]
    path_q3 = states[:, 2] - plan.target[2]
    artists["example"], = ax.plot(path_eta, path_q3, color="k", lw=3.0, zorder=3,
                                  solid_capstyle="round", label="planned path")
    manifolds = []
    for family, direction in (("I", -1), ("II", 1)):
        q3 = reduced.h(eta, direction)
        artists[f"manifold_{family}"], = ax.plot(
            eta, q3, color=COLOURS[family], lw=2.0, ls=(0, (4.0, 2.5)), zorder=4,
            label=f"manifold {family} ($C$ = 0)")
        manifolds.append(np.column_stack([eta, q3]))
    switch = plan.x(plan.t2)
    points = ((plan.eta1, plan.q3_t1, "t1"), (switch[0] - plan.target[0],
                                             switch[2] - plan.target[2], "t2"), (0.0, 0.0, "T"))
    artists["points"], = ax.plot([p[0] for p in points], [p[1] for p in points], "o", color="k",
                                 ms=6, zorder=5, label="$t_1$, $t_2$, $T$")
    obstacles = np.concatenate([np.column_stack([path_eta, path_q3]), *manifolds,
                                [(p[0], p[1]) for p in points]])
    artists["point_labels"] = [
        ax.annotate(label, (x, y), textcoords="offset points", fontsize=9, fontweight="bold",
                    zorder=6, **_free_offset(ax, (x, y), obstacles, label))
        for x, y, label in points]
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.axvline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel(LABELS["eta"] + " [rad]")
    ax.set_ylabel(LABELS["q3"] + " [rad]")
    ax.set_title(r"Fig. 4: trajectories of $q_3$ against $\eta$" + "\n" + _parameters(plan),
                 fontsize=11)
    handles = [artists["I"][0], artists["II"][0], artists["manifold_I"], artists["manifold_II"],
               artists["example"], artists["points"]]
    artists["legend"] = _legend_below(ax, handles, ncols=3)
    return Plot(ax.figure, ax, artists)


def _direction_arrow(ax: Axes, x: np.ndarray, y: np.ndarray, direction: int, colour: str,
                     y_limits: tuple[float, float]) -> None:
    inside = np.flatnonzero((y > y_limits[0]) & (y < y_limits[1]))
    if inside.size < 4:
        return
    i = inside[inside.size // 2]
    j = i + (3 if direction > 0 else -3)
    ax.annotate("", xy=(x[j], y[j]), xytext=(x[i], y[i]),
                arrowprops=dict(arrowstyle="-|>", color=colour, alpha=0.6, lw=0.8))


# -- Fig. 5(a), 5(b) ---------------------------------------------------------


def _mark_switches(ax: Axes, switching_times: Sequence[float]) -> tuple[list, Any]:
    """Dotted lines at the switching times, named t1, t2, … above the axes.

    The names are the tick labels of a secondary x axis on top (so the title
    makes room for them). Names closer than 1/MOST_SWITCH_LABELS of the time
    axis to the previous named one are left out; their lines stay.

    Returns
    -------
    lines : list of Line2D
    names : SecondaryAxis or None
        The axis whose tick labels name the lines; None without switches.
    """
    lines = [ax.axvline(t, color="0.5", lw=0.8, ls=":") for t in switching_times]
    if not switching_times:
        return lines, None
    low, high = ax.get_xlim()
    spacing = (high - low) / MOST_SWITCH_LABELS
    ticks, names = [], []
    for index, t in enumerate(switching_times, start=1):
        if not ticks or t - ticks[-1] >= spacing:
            ticks.append(t)
            names.append(f"t{index}")
    top = ax.secondary_xaxis("top")
    top.set_xticks(ticks, names)
    top.tick_params(axis="x", length=0, pad=2, labelsize=9, labelcolor="0.3")
    return lines, top


def plot_states(simulation: Simulation, *, switching_times: Sequence[float] = (),
                ax: Axes | None = None) -> Plot:
    """Fig. 5(a): q1, q2, q3 (state minus target, rad) against time (s), switching times named.

    Returns
    -------
    Plot
        Artists ``"q1"``, ``"q2"``, ``"q3"``, ``"switches"`` (the lines),
        ``"switch_names"`` (the top axis naming them t1, t2, …, or None).
    """
    ax = _axes(ax)
    q = simulation.x - simulation.target
    artists = {}
    for i, name in enumerate(("q1", "q2", "q3")):
        artists[name], = ax.plot(simulation.t, q[:, i], color=COLOURS[name], lw=1.8,
                                 ls="--" if name == "q2" else "-", label=LABELS[name])
    artists["switches"], artists["switch_names"] = _mark_switches(ax, tuple(switching_times))
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("time $t$ [s]")
    ax.set_ylabel("state error $q$ [rad]")
    ax.set_title("Fig. 5(a): time evolution of the states (simulated)")
    artists["legend"] = ax.legend(loc="best", fontsize=8, framealpha=0.95)
    return Plot(ax.figure, ax, artists)


def plot_inputs(simulation: Simulation, *, switching_times: Sequence[float] = (),
                ax: Axes | None = None) -> Plot:
    """Fig. 5(b): the joint rates u1, u2 (rad/s) against time (s), switching times named.

    Returns
    -------
    Plot
        Artists ``"u1"``, ``"u2"``, ``"switches"``, ``"switch_names"`` (see
        :func:`plot_states`).
    """
    ax = _axes(ax)
    artists = {}
    for i, (name, colour) in enumerate((("u1", COLOURS["q1"]), ("u2", COLOURS["q2"]))):
        artists[name], = ax.plot(simulation.t, simulation.u[:, i], color=colour,
                                 lw=2.0 if i == 0 else 1.4, ls="-" if i == 0 else "--",
                                 drawstyle="steps-post", label=LABELS[name])
    bound = float(np.max(np.abs(simulation.u))) or 1.0
    ax.set_ylim(-1.35 * bound, 1.35 * bound)
    artists["switches"], artists["switch_names"] = _mark_switches(ax, tuple(switching_times))
    ax.set_xlabel("time $t$ [s]")
    ax.set_ylabel("joint rate $u$ [rad/s]")
    ax.set_title("Fig. 5(b): time evolution of the control inputs")
    artists["legend"] = ax.legend(loc="best", fontsize=8, framealpha=0.95, ncols=2)
    return Plot(ax.figure, ax, artists)


# -- Fig. 5(c) ---------------------------------------------------------------


#: How the head is drawn: a white disc ringed in the trunk's colour, under the limbs.
HEAD_STYLE = {"facecolor": "white", "edgecolor": COLOURS["body"], "linewidth": 1.6, "zorder": 2.5}


def head_circle(positions: SegmentPositions) -> tuple[NDArray, NDArray]:
    """The head drawn beyond the shoulder: centre (m, shape (..., 2)) and radius (m, (...)).

    A circle of radius r (half the trunk's length, the shoulder-to-hip
    distance over two) whose edge touches the shoulder, on the trunk's axis:
    it marks which end of the trunk is the shoulder, so the trunk's
    orientation can be read. A drawing aid only, like the limb tips.
    """
    axis = np.asarray(positions.shoulder) - np.asarray(positions.hip)
    radius = 0.5 * np.linalg.norm(axis, axis=-1)
    return np.asarray(positions.shoulder) + 0.5 * axis, radius


def body_outline(positions: SegmentPositions, samples: int = 24) -> NDArray:
    """Points along everything drawn of a posture: trunk, arm, leg and head (m).

    Parameters
    ----------
    positions : SegmentPositions
        One posture (points of shape (2,)) or many (shape (N, 2)).
    samples : int
        Points per segment and on the head's circle.

    Returns
    -------
    ndarray, shape (..., 4 * samples, 2)
        Relative to the system CG, like ``positions``.
    """
    s = np.linspace(0.0, 1.0, samples)[:, None]

    def segment(a, b):
        a, b = np.asarray(a)[..., None, :], np.asarray(b)[..., None, :]
        return a + s * (b - a)

    centre, radius = head_circle(positions)
    angle = np.linspace(0.0, 2.0 * math.pi, samples, endpoint=False)
    ring = np.stack([np.cos(angle), np.sin(angle)], axis=-1)
    head = centre[..., None, :] + np.asarray(radius)[..., None, None] * ring
    return np.concatenate([segment(positions.hip, positions.shoulder),
                           segment(positions.shoulder, positions.arm_tip),
                           segment(positions.hip, positions.leg_tip), head], axis=-2)


def draw_body(ax: Axes, positions: SegmentPositions, offset: Sequence[float] = (0.0, 0.0),
              *, alpha: float = 1.0) -> dict[str, Any]:
    """Draw one posture of the three-link figure (trunk, head, arm, leg) at ``offset`` (m).

    ``positions`` holds one posture (each point shape (2,)), as returned by
    :func:`~somersault.kinematics.segment_positions` for a single state. The
    head is :func:`head_circle`.

    Returns
    -------
    dict
        ``"body"`` (the trunk), ``"arm"``, ``"leg"`` (Line2D), ``"head"``
        (a Circle patch) and ``"cg"`` (the system CG's marker).
    """
    dx, dy = offset

    def segment(a, b, colour, width):
        line, = ax.plot([a[0] + dx, b[0] + dx], [a[1] + dy, b[1] + dy], color=colour, lw=width,
                        solid_capstyle="round", alpha=alpha)
        return line

    centre, radius = head_circle(positions)
    head = ax.add_patch(Circle((centre[0] + dx, centre[1] + dy), float(radius), alpha=alpha,
                               **HEAD_STYLE))
    return {
        "body": segment(positions.hip, positions.shoulder, COLOURS["body"], 6.0),
        "arm": segment(positions.shoulder, positions.arm_tip, COLOURS["arm"], 3.0),
        "leg": segment(positions.hip, positions.leg_tip, COLOURS["leg"], 3.5),
        "head": head,
        "cg": ax.plot([dx], [dy], "o", color="k", ms=3, alpha=alpha)[0],
    }


def head_handle() -> Line2D:
    """A legend entry that looks like the head (:data:`HEAD_STYLE`), for any drawing of the body."""
    return Line2D([], [], ls="", marker="o", ms=7, mfc=HEAD_STYLE["facecolor"],
                  mec=HEAD_STYLE["edgecolor"], mew=HEAD_STYLE["linewidth"], label="head")


def _postures(body: Body, x: np.ndarray) -> list[SegmentPositions]:
    p = segment_positions(body, x)
    return [SegmentPositions(*(getattr(p, f)[i] for f in SegmentPositions.__dataclass_fields__))
            for i in range(len(x))]


def _nice_length(limit: float) -> float:
    """The largest of 1, 2, 2.5, 5 × 10^k (m) that is at most ``limit``."""
    exponent = math.floor(math.log10(limit))
    for mantissa in (5.0, 2.5, 2.0, 1.0):
        if mantissa * 10.0**exponent <= limit:
            return mantissa * 10.0**exponent
    return 10.0**exponent  # pragma: no cover


def _scale_bar(ax: Axes, drawn: NDArray, length: float) -> tuple[Line2D, Any]:
    """A horizontal bar of ``length`` m with its label, where no drawn point is.

    ``drawn`` are the drawn points (data, (N, 2)). Places along the bottom of
    the axes are tried from the left, then along the top; if all are taken,
    the y range is extended downwards to make room under the drawing.
    """
    sx, sy = _points_per_unit(ax)
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    margin_x, margin_y = 6.0 / sx, 4.0 / sy
    height = 15.0 / sy  # bar, gap and an 8-point label
    keep_x, keep_y = 4.0 / sx, 4.0 / sy  # half the widest line drawn
    lefts = np.arange(x0 + margin_x, x1 - margin_x - length, 0.25 * length)
    spots = [(left, y0 + margin_y) for left in lefts]
    spots += [(left, y1 - margin_y - height) for left in lefts]
    for left, bottom in spots:
        if not np.any((drawn[:, 0] > left - keep_x) & (drawn[:, 0] < left + length + keep_x)
                      & (drawn[:, 1] > bottom - keep_y)
                      & (drawn[:, 1] < bottom + height + keep_y)):
            break
    else:
        new_low = y0 - height - 2 * margin_y
        ax.set_ylim(new_low, y1)
        left, bottom = x0 + margin_x, new_low + margin_y
    bar, = ax.plot([left, left + length], [bottom, bottom], color="k", lw=2.0,
                   solid_capstyle="butt")
    label = ax.text(left + 0.5 * length, bottom + 3.0 / sy, f"{length:g} m", ha="center",
                    va="bottom", fontsize=8)
    return bar, label


def plot_filmstrip(plan, *, frames: int = 12, simulation: Simulation | None = None,
                   ax: Axes | None = None) -> Plot:
    """Fig. 5(c): the three-link figure at evenly spaced times, each frame about its fixed CG.

    The postures are simulated (:func:`~somersault.simulate` at the frame
    times, unless a ``simulation`` with those times is given) and drawn from
    :func:`~somersault.kinematics.segment_positions`, with the head
    (:func:`head_circle`) marking the shoulder end of the trunk. The frames
    are spaced evenly, as close as they can be without touching; the limits
    are those of the drawing, and a scale bar gives the length in metres.
    Each frame's time (s) and body angle θ (rad) label it below.

    Returns
    -------
    Plot
        Artists ``"frames"`` (one :func:`draw_body` dict per frame, its
        ``"cg"`` at height 0), ``"stamps"`` (the frames' labels),
        ``"scale_bar"`` (Line2D, data in m) and ``"scale_label"``, ``"legend"``.
    """
    times = np.linspace(0.0, plan.T, frames)
    if simulation is None:
        simulation = simulate(plan.body, plan.x0, plan, momentum=plan.momentum, t_eval=times)
    _, first = np.unique(simulation.t, return_index=True)
    t, x = simulation.t[first], simulation.x[first]
    postures = _postures(plan.body, x)
    outlines = body_outline(segment_positions(plan.body, x))  # (n, m, 2)
    low, high = outlines.min(axis=1), outlines.max(axis=1)
    height = float(high[:, 1].max() - low[:, 1].min())
    gap = 0.15 * height
    spacing = float(np.max(high[:-1, 0] - low[1:, 0])) + gap if len(t) > 1 else 0.0
    centres = np.arange(len(t)) * spacing
    pad = 0.03 * height
    x_limits = (centres[0] + low[0, 0] - pad, centres[-1] + high[-1, 0] + pad)
    y_limits = (float(low[:, 1].min()) - pad, float(high[:, 1].max()) + pad)
    own_figure = ax is None
    if own_figure:
        width = min(2.0 + 1.3 * len(t), 16.0)
        axes_height = (width - 0.8) * (y_limits[1] - y_limits[0]) / (x_limits[1] - x_limits[0])
        ax = _axes(None, (width, axes_height + 1.55))
    figures = [draw_body(ax, posture, (centre, 0.0)) for posture, centre in zip(postures, centres)]
    ax.set_aspect("equal")
    ax.set_xlim(*x_limits)
    ax.set_ylim(*y_limits)
    ax.set_xticks(centres, [f"t = {t[i]:.2f} s\n" + rf"$\theta$ = {x[i, 2]:.2f} rad"
                            for i in range(len(t))])
    stamps = ax.get_xticklabels()
    ax.tick_params(axis="x", length=0, labelsize=8)
    drawn = (outlines + np.column_stack([centres, np.zeros_like(centres)])[:, None, :]
             ).reshape(-1, 2)
    bar, bar_label = _scale_bar(ax, drawn, _nice_length(0.3 * max(spacing, height)))
    ax.set_xlabel("frames at equal time steps, each drawn about the fixed system CG")
    ax.set_ylabel("height about the CG [m]")
    ax.set_title(f"Fig. 5(c): the motion, {len(t)} frames over T = {plan.T:.3f} s")
    first_frame = figures[0]
    first_frame["body"].set_label("trunk")
    first_frame["arm"].set_label("arm")
    first_frame["leg"].set_label("leg")
    first_frame["cg"].set_label("system CG")
    handles = [first_frame["body"], head_handle(), first_frame["arm"], first_frame["leg"],
               first_frame["cg"]]
    legend = _legend_below(ax, handles, ncols=5)
    if own_figure:
        _fit_to_aspect(ax)
    return Plot(ax.figure, ax, {"frames": figures, "stamps": stamps, "scale_bar": bar,
                                "scale_label": bar_label, "legend": legend})


# -- methods compared ---------------------------------------------------------


def plot_comparison(plans: dict[str, Any], *, samples: int = 400,
                    figure: Figure | None = None) -> Plot:
    """Several motions between the same states: states and inputs on shared time axes, shape paths.

    Parameters
    ----------
    plans : dict
        Label → plan (any method), all from the same ``x0`` to the same target.
    figure : Figure, optional
        Drawn into (a new 11 × 7 inch figure by default).

    Returns
    -------
    Plot
        ``ax`` is the shape-plane axes; ``artists`` holds per label the lines
        ``"psi1"``, ``"psi2"``, ``"theta"``, ``"u1"``, ``"u2"``, ``"path"``, and
        ``"axes"`` the four axes.
    """
    figure = figure or Figure(figsize=(11.0, 7.0), dpi=100, layout="constrained")
    grid = figure.add_gridspec(3, 2, width_ratios=(1.5, 1.0))
    joints_ax = figure.add_subplot(grid[0, 0])
    theta_ax = figure.add_subplot(grid[1, 0], sharex=joints_ax)
    inputs_ax = figure.add_subplot(grid[2, 0], sharex=joints_ax)
    shape_ax = figure.add_subplot(grid[:, 1])
    artists: dict[str, Any] = {"axes": (joints_ax, theta_ax, inputs_ax, shape_ax)}
    styles = ("-", "--", ":", "-.")
    colours = ("tab:red", "tab:blue", "tab:green", "tab:purple")
    for index, (label, plan) in enumerate(plans.items()):
        simulation = simulate(plan.body, plan.x0, plan, momentum=plan.momentum,
                              t_eval=np.linspace(0.0, plan.T, samples))
        t, x, u = simulation.t, simulation.x, simulation.u
        style, colour = styles[index % 4], colours[index % 4]
        lines = {
            "psi1": joints_ax.plot(t, x[:, 0], style, color=colour, lw=1.6,
                                   label=LABELS["psi1"] + f", {label}")[0],
            "psi2": joints_ax.plot(t, x[:, 1], style, color=colour, lw=0.9, alpha=0.6,
                                   label=LABELS["psi2"] + f", {label}")[0],
            "theta": theta_ax.plot(t, x[:, 2], style, color=colour, lw=1.6,
                                   label=f"{label}, T = {plan.T:.4f} s")[0],
            "u1": inputs_ax.plot(t, u[:, 0], style, color=colour, lw=1.6,
                                 label=f"$u_1$, {label}")[0],
            "u2": inputs_ax.plot(t, u[:, 1], style, color=colour, lw=0.9, alpha=0.6,
                                 label=f"$u_2$, {label}")[0],
            "path": shape_ax.plot(x[:, 0], x[:, 1], style, color=colour, lw=1.8,
                                  label=label)[0],
        }
        shape_ax.plot([x[0, 0]], [x[0, 1]], "o", color=colour, ms=5)
        shape_ax.plot([x[-1, 0]], [x[-1, 1]], "s", color=colour, ms=5)
        artists[label] = lines
    joints_ax.set_ylabel("joint angle [rad]")
    theta_ax.set_ylabel(r"body angle $\theta$ [rad]")
    inputs_ax.set_ylabel("joint rate [rad/s]")
    inputs_ax.set_xlabel("time $t$ [s]")
    for ax in (joints_ax, theta_ax, inputs_ax):
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, borderaxespad=0.0)
    joints_ax.tick_params(labelbottom=False)
    theta_ax.tick_params(labelbottom=False)
    shape_ax.set_xlabel(LABELS["psi1"] + " [rad]")
    shape_ax.set_ylabel(LABELS["psi2"] + " [rad]")
    shape_ax.set_aspect("equal", adjustable="datalim")
    shape_ax.set_title("paths in the shape plane (o start, ■ end)", fontsize=10)
    shape_ax.legend(loc="best", fontsize=8)
    figure.suptitle("Time-optimal and two-switch motions compared (simulated)")
    return Plot(figure, shape_ax, artists)


# -- all of them ---------------------------------------------------------------


def paper_figures(plan: Plan, simulation: Simulation | None = None) -> dict[str, Plot]:
    """Figs. 2, 3, 4, 5(a), 5(b) and 5(c) for a two-switch plan, each on its own figure.

    Logs ``drawing <name>`` (INFO, logger ``somersault.figures``) before each.
    """
    if simulation is None:
        simulation = simulate(plan.body, plan.x0, plan, momentum=plan.momentum,
                              t_eval=np.linspace(0.0, plan.T, 400))
    switches = plan.switching_times
    extent = max(1.0, 1.2 * max(abs(plan.x0[0] - plan.target[0]),
                                abs(plan.x0[1] - plan.target[1])))
    makers = {
        "fig2_regions": lambda: plot_regions(plan, extent=extent),
        "fig3_h_functions": lambda: plot_h_functions(plan),
        "fig4_phase_portrait": lambda: plot_phase_portrait(plan),
        "fig5a_states": lambda: plot_states(simulation, switching_times=switches),
        "fig5b_inputs": lambda: plot_inputs(simulation, switching_times=switches),
        "fig5c_filmstrip": lambda: plot_filmstrip(plan),
    }
    return _drawn(makers)


def _drawn(makers: dict) -> dict[str, Plot]:
    figures = {}
    for name, make in makers.items():
        logger.info("drawing %s", name)
        figures[name] = make()
    return figures


def motion_figures(plan, simulation: Simulation | None = None, *,
                   others: Mapping[str, Any] | None = None) -> dict[str, Plot]:
    """The figures that make sense for ``plan``'s method.

    A two-switch plan gets :func:`paper_figures`. Any other motion gets its
    states, inputs and filmstrip (the Fig. 5 panels), and with ``others`` a
    comparison with them (:func:`plot_comparison`). Each figure is logged
    (INFO) as it is drawn.

    Parameters
    ----------
    plan : Plan
        The motion drawn.
    simulation : Simulation, optional
        ``plan`` simulated at the times drawn (400 evenly spaced by default).
    others : mapping of str to Plan, optional
        Other motions between the same states, by label, drawn beside a plan
        that is not two-switch in the ``"comparison"`` figure.
    """
    if plan.method == "bang-bang":
        return paper_figures(plan, simulation)
    if simulation is None:
        simulation = simulate(plan.body, plan.x0, plan, momentum=plan.momentum,
                              t_eval=np.linspace(0.0, plan.T, 400))
    switches = plan.switching_times
    figures = _drawn({
        "states": lambda: plot_states(simulation, switching_times=switches),
        "inputs": lambda: plot_inputs(simulation, switching_times=switches),
        "filmstrip": lambda: plot_filmstrip(plan),
    })
    for name, key in (("states", "Fig. 5(a)"), ("inputs", "Fig. 5(b)"), ("filmstrip", "Fig. 5(c)")):
        ax = figures[name].ax
        ax.set_title(ax.get_title().replace(key, f"{plan.method}, as {key}"), fontsize=10)
    if others:
        figures.update(_drawn({"comparison": lambda: plot_comparison(
            {plan.method: plan, **others})}))
    return figures

__dir__ = public_dir(__all__)
