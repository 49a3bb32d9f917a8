"""Figures (the presentation layer): the paper's Figs. 2–5(b), from a two-switch plan."""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np
from matplotlib.axes import Axes

from .._namespace import public_dir
from ..planners.bang_bang import TwoSwitchPlan, initial_region, phase_one
from ..simulation import Simulation

from .style import (COLOURS, LABELS, MOST_SWITCH_LABELS, Plot, _axes, _fit_to_aspect, _free_offset,
                    _legend_below, _parameters)

__all__ = ["plot_regions", "plot_h_functions", "plot_phase_portrait", "plot_states",
           "plot_inputs"]


# -- Fig. 2 ------------------------------------------------------------------


def plot_regions(plan: TwoSwitchPlan | None = None, *,
                 samples: Sequence[tuple[float, float]] | None = None, extent: float = 1.0,
                 ax: Axes | None = None) -> Plot:
    """Fig. 2: the (q1, q2) plane, the reduced-order surface and phase 1.

    Parameters
    ----------
    plan : TwoSwitchPlan, optional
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


def plot_h_functions(plan: TwoSwitchPlan, *,
                     eta_range: tuple[float, float] = (-2 * math.pi, 2 * math.pi),
                     ax: Axes | None = None) -> Plot:
    """Fig. 3: h1(η) and h2(η) (eqs. 16, 20) after the branch correction of eq. (17).

    The same functions with the uncorrected arctangent are drawn faintly, so
    the jumps the correction removes are visible. The title states the
    plan's P0 (kg·m²/s) and u_m (rad/s), on which both functions depend.

    Parameters
    ----------
    plan : TwoSwitchPlan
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


def plot_phase_portrait(plan: TwoSwitchPlan, *, constants: Sequence[float] | None = None,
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


__dir__ = public_dir(__all__)
