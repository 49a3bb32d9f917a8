"""The paper's figures (Figs. 2–5c), drawn from the package's own functions.

Presentation only: the model, planners and simulation never import this
module. Every function takes an optional ``ax`` (a new figure is made if it
is None), draws on it and returns a :class:`Plot` holding the figure, the
axes and the artists it drew, by name. Every curve comes from the package's
functions (the plan's closed forms, :class:`~somersault.reduced.ReducedSystem`,
:func:`~somersault.simulate`, :mod:`~somersault.kinematics`); nothing is
re-derived here. They work on the Agg backend with no display.

Requires the ``figures`` extra (matplotlib).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .body import Body
from .kinematics import SegmentPositions, segment_positions
from .planners.bang_bang import Plan, initial_region, phase_one
from .simulation import Simulation, simulate

__all__ = [
    "Plot",
    "plot_regions",
    "plot_h_functions",
    "plot_phase_portrait",
    "plot_states",
    "plot_inputs",
    "plot_filmstrip",
    "draw_body",
    "plot_comparison",
    "paper_figures",
    "motion_figures",
]

#: Colours used throughout: arm, leg, body, and the two families of arcs.
COLOURS = {"q1": "tab:blue", "q2": "tab:orange", "q3": "tab:green",
           "I": "tab:blue", "II": "tab:red", "body": "0.15", "arm": "tab:blue",
           "leg": "tab:orange"}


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


def _legend_outside(ax: Axes):
    """A legend to the right of the axes, where it cannot hide data."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize=8, borderaxespad=0.0)


def _axes(ax: Axes | None, size: tuple[float, float] = (6.4, 4.8)) -> Axes:
    if ax is not None:
        return ax
    # A bare Figure, not pyplot: no global state, nothing to close, no display.
    figure = Figure(figsize=size, dpi=100, layout="constrained")
    return figure.add_subplot()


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
    """
    ax = _axes(ax, (8.4, 5.0))
    if samples is None:
        a, b = 0.8 * extent, 0.3 * extent
        samples = [(b, a), (-b, a), (-a, b), (-a, -b), (b, -a), (-b, -a), (a, b), (a, -b)]
    line = np.array([-extent, extent])
    surface, = ax.plot(line, line, color="k", lw=1.8, label="reduced-order surface q1 = q2 (ROS I)")
    boundary, = ax.plot(line, -line, color="0.5", lw=1.0, ls="--",
                        label="region boundary q1 + q2 = 0 (η(t1) = 0)")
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
                                            label=f"example x0 (Reg. {initial_region(q1, q2)})")
    ax.set_xlim(-extent, extent)
    ax.set_ylim(-extent, extent)
    ax.set_aspect("equal")
    ax.set_xlabel("q1 = ψ1 − φ1r [rad]")
    ax.set_ylabel("q2 = ψ2 − φ2r [rad]")
    ax.set_title("Fig. 2: phase 1 to the reduced-order surface")
    _legend_outside(ax)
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
    the jumps the correction removes are visible.
    """
    ax = _axes(ax)
    reduced = plan.reduced
    eta = np.linspace(*eta_range, 2001)
    artists = {}
    for name, W, direction in (("h1", reduced.W4, -1), ("h2", reduced.W5, 1)):
        colour = COLOURS["I" if direction < 0 else "II"]
        corrected = reduced.h(eta, direction)
        # h with the raw arctangent: the same closed form, minus the branch offsets kπ.
        offset = reduced.branch_arctan(eta) - reduced.raw_arctan(eta)
        raw = corrected - (2.0 * W - reduced.W3) / reduced.S * offset
        raw[1:][np.abs(np.diff(raw)) > 1.0] = np.nan  # do not join across the jumps
        artists[f"{name}_uncorrected"], = ax.plot(eta, raw, color=colour, lw=1.0, alpha=0.3,
                                                  label=f"{name} with plain arctan (eq. {16 if direction < 0 else 20})")
        artists[name], = ax.plot(eta, corrected, color=colour, lw=2.0,
                                 label=f"{name}(η), u = {'−' if direction < 0 else '+'}u_m, corrected (eq. 17)")
    for k in range(math.ceil(eta_range[0] / (2 * math.pi) - 0.5),
                   math.floor(eta_range[1] / (2 * math.pi) - 0.5) + 1):
        ax.axvline((2 * k + 1) * math.pi, color="0.8", lw=0.8, zorder=0)
    ax.set_xlabel("η = q1 = q2 [rad]")
    ax.set_ylabel("h(η) [rad]")
    ax.set_title("Fig. 3: trajectories of h1(η) and h2(η)")
    ax.legend(loc="upper left", fontsize=8, framealpha=0.95)
    return Plot(ax.figure, ax, artists)


# -- Fig. 4 ------------------------------------------------------------------


def plot_phase_portrait(plan: Plan, *, constants: Sequence[float] | None = None,
                        ax: Axes | None = None) -> Plot:
    """Fig. 4: the (η, q3) phase portrait of the reduced system and the planned path.

    Families I (u = −u_m, moving left) and II (u = +u_m, moving right) are
    ``q3 = h(η) + C`` for a range of constants C; the two invariant manifolds
    through the origin (C = 0) are highlighted; the plan's path from
    (η(t1), q3(t1)) through the switch to the origin is drawn on top.
    """
    ax = _axes(ax, (9.6, 5.2))
    reduced = plan.reduced
    low = min(plan.eta1, plan.eta2, 0.0) - 1.0
    high = max(plan.eta1, plan.eta2, 0.0) + 1.0
    eta = np.linspace(low, high, 600)
    q_low = min(plan.q3_t1, float(reduced.h(plan.eta2, -plan.first_direction)), 0.0) - 1.0
    q_high = max(plan.q3_t1, 0.0) + 1.0
    if constants is None:
        spread = (q_high - q_low) + abs(float(reduced.h1(eta[0]))) + abs(float(reduced.h1(eta[-1])))
        constants = np.linspace(-spread, spread, 25)
    artists: dict[str, Any] = {"I": [], "II": []}
    for family, direction in (("I", -1), ("II", 1)):
        h = reduced.h(eta, direction)
        for C in constants:
            line, = ax.plot(eta, h + C, color=COLOURS[family], lw=0.6, alpha=0.35)
            artists[family].append(line)
            _direction_arrow(ax, eta, h + C, direction, COLOURS[family], (q_low, q_high))
    for family, direction in (("I", -1), ("II", 1)):
        artists[f"manifold_{family}"], = ax.plot(
            eta, reduced.h(eta, direction), color=COLOURS[family], lw=2.2,
            label=f"invariant manifold {family} through the origin (u = {'−' if direction < 0 else '+'}u_m)")
    times = np.linspace(plan.t1, plan.T, 400)
    states = plan.x(times)
    path_eta = states[:, 0] - plan.target[0]
    path_q3 = states[:, 2] - plan.target[2]
    artists["example"], = ax.plot(path_eta, path_q3, color="k", lw=2.5, label="planned path")
    switch = plan.x(plan.t2)
    points = ((plan.eta1, plan.q3_t1, "t1"), (switch[0] - plan.target[0],
                                             switch[2] - plan.target[2], "t2"), (0.0, 0.0, "T"))
    artists["points"], = ax.plot([p[0] for p in points], [p[1] for p in points], "o", color="k",
                                 ms=6, label="start (t1), switch (t2), origin (T)")
    artists["point_labels"] = [ax.annotate(label, (x, y), xytext=(6, 6), textcoords="offset points",
                                           fontsize=9, fontweight="bold")
                               for x, y, label in points]
    ax.set_xlim(low, high)
    ax.set_ylim(q_low, q_high)
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.axvline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("η = q1 = q2 [rad]")
    ax.set_ylabel("q3 = θ − θr [rad]")
    ax.set_title("Fig. 4: trajectories of q3 against η")
    _legend_outside(ax)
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


def _mark_switches(ax: Axes, switching_times: Sequence[float]) -> list:
    return [ax.axvline(t, color="0.5", lw=0.8, ls=":") for t in switching_times]


def plot_states(simulation: Simulation, *, switching_times: Sequence[float] = (),
                ax: Axes | None = None) -> Plot:
    """Fig. 5(a): q1, q2, q3 (state minus target) against time, switching times marked."""
    ax = _axes(ax)
    q = simulation.x - simulation.target
    artists = {}
    for i, name in enumerate(("q1", "q2", "q3")):
        artists[name], = ax.plot(simulation.t, q[:, i], color=COLOURS[name], lw=1.8,
                                 ls="--" if name == "q2" else "-",
                                 label=f"{name} = {('ψ1', 'ψ2', 'θ')[i]} − target")
    artists["switches"] = _mark_switches(ax, switching_times)
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("state error q [rad]")
    ax.set_title("Fig. 5(a): time evolution of the states (simulated)")
    ax.legend(loc="lower right", fontsize=8, framealpha=0.95)
    return Plot(ax.figure, ax, artists)


def plot_inputs(simulation: Simulation, *, switching_times: Sequence[float] = (),
                ax: Axes | None = None) -> Plot:
    """Fig. 5(b): the joint rates u1, u2 against time."""
    ax = _axes(ax)
    artists = {}
    for i, (name, colour) in enumerate((("u1", COLOURS["q1"]), ("u2", COLOURS["q2"]))):
        artists[name], = ax.plot(simulation.t, simulation.u[:, i], color=colour,
                                 lw=2.0 if i == 0 else 1.4, ls="-" if i == 0 else "--",
                                 drawstyle="steps-post", label=f"{name} = dψ{i + 1}/dt")
    artists["switches"] = _mark_switches(ax, switching_times)
    bound = float(np.max(np.abs(simulation.u))) or 1.0
    ax.set_ylim(-1.35 * bound, 1.35 * bound)
    ax.set_xlabel("time t [s]")
    ax.set_ylabel("joint rate u [rad/s]")
    ax.set_title("Fig. 5(b): time evolution of the control inputs")
    ax.legend(loc="upper right", fontsize=8, framealpha=0.95, ncols=2)
    return Plot(ax.figure, ax, artists)


# -- Fig. 5(c) ---------------------------------------------------------------


def draw_body(ax: Axes, positions: SegmentPositions, offset: Sequence[float] = (0.0, 0.0),
              *, alpha: float = 1.0) -> dict[str, Any]:
    """Draw one posture of the three-link figure (body, arm, leg) at ``offset`` (m).

    ``positions`` holds one posture (each point shape (2,)), as returned by
    :func:`~somersault.kinematics.segment_positions` for a single state.
    """
    dx, dy = offset

    def segment(a, b, colour, width):
        line, = ax.plot([a[0] + dx, b[0] + dx], [a[1] + dy, b[1] + dy], color=colour, lw=width,
                        solid_capstyle="round", alpha=alpha)
        return line

    return {
        "body": segment(positions.hip, positions.shoulder, COLOURS["body"], 6.0),
        "arm": segment(positions.shoulder, positions.arm_tip, COLOURS["arm"], 3.0),
        "leg": segment(positions.hip, positions.leg_tip, COLOURS["leg"], 3.5),
        "cg": ax.plot([dx], [dy], "o", color="k", ms=3, alpha=alpha)[0],
    }


def _postures(body: Body, x: np.ndarray) -> list[SegmentPositions]:
    p = segment_positions(body, x)
    return [SegmentPositions(*(getattr(p, f)[i] for f in SegmentPositions.__dataclass_fields__))
            for i in range(len(x))]


def plot_filmstrip(plan, *, frames: int = 12, simulation: Simulation | None = None,
                   ax: Axes | None = None) -> Plot:
    """Fig. 5(c): the three-link figure at evenly spaced times, each frame about its fixed CG.

    The postures are simulated (:func:`~somersault.simulate` at the frame
    times, unless a ``simulation`` with those times is given) and drawn from
    :func:`~somersault.kinematics.segment_positions`.
    """
    times = np.linspace(0.0, plan.T, frames)
    if simulation is None:
        simulation = simulate(plan.body, plan.x0, plan, momentum=plan.momentum, t_eval=times)
    _, first = np.unique(simulation.t, return_index=True)
    t, x = simulation.t[first], simulation.x[first]
    body = plan.body
    postures = _postures(body, x)
    radius = max(float(np.max(np.linalg.norm(np.array(
        [getattr(p, f) for f in SegmentPositions.__dataclass_fields__]), axis=-1)))
        for p in postures)
    spacing = 2.1 * radius
    ax = _axes(ax, (min(2.0 + 1.3 * len(t), 16.0), 3.0))
    figures = []
    stamps = []
    for i, posture in enumerate(postures):
        figures.append(draw_body(ax, posture, (i * spacing, 0.0)))
        stamps.append(ax.text(i * spacing, -1.12 * radius, f"t = {t[i]:.2f} s\nθ = {x[i, 2]:.2f}",
                              ha="center", va="top", fontsize=8))
    ax.set_aspect("equal")
    ax.set_xlim(-0.55 * spacing, (len(t) - 0.45) * spacing)
    ax.set_ylim(-1.75 * radius, 1.1 * radius)
    ax.set_xticks([])
    ax.set_xlabel("frames at equal time steps, each about the fixed system CG (•); θ in rad")
    ax.set_ylabel("height [m]")
    ax.set_title(f"Fig. 5(c): the motion, {len(t)} frames over T = {plan.T:.3f} s")
    first = figures[0]
    first["body"].set_label("body")
    first["arm"].set_label("arm")
    first["leg"].set_label("leg")
    first["cg"].set_label("system CG")
    _legend_outside(ax)
    return Plot(ax.figure, ax, {"frames": figures, "stamps": stamps})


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
                                   label=f"ψ1, {label}")[0],
            "psi2": joints_ax.plot(t, x[:, 1], style, color=colour, lw=0.9, alpha=0.6,
                                   label=f"ψ2, {label}")[0],
            "theta": theta_ax.plot(t, x[:, 2], style, color=colour, lw=1.6,
                                   label=f"{label}, T = {plan.T:.4f} s")[0],
            "u1": inputs_ax.plot(t, u[:, 0], style, color=colour, lw=1.6,
                                 label=f"u1, {label}")[0],
            "u2": inputs_ax.plot(t, u[:, 1], style, color=colour, lw=0.9, alpha=0.6,
                                 label=f"u2, {label}")[0],
            "path": shape_ax.plot(x[:, 0], x[:, 1], style, color=colour, lw=1.8,
                                  label=label)[0],
        }
        shape_ax.plot([x[0, 0]], [x[0, 1]], "o", color=colour, ms=5)
        shape_ax.plot([x[-1, 0]], [x[-1, 1]], "s", color=colour, ms=5)
        artists[label] = lines
    joints_ax.set_ylabel("joint angle [rad]")
    theta_ax.set_ylabel("body angle θ [rad]")
    inputs_ax.set_ylabel("joint rate [rad/s]")
    inputs_ax.set_xlabel("time t [s]")
    for ax in (joints_ax, theta_ax, inputs_ax):
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, borderaxespad=0.0)
    joints_ax.tick_params(labelbottom=False)
    theta_ax.tick_params(labelbottom=False)
    shape_ax.set_xlabel("ψ1 [rad]")
    shape_ax.set_ylabel("ψ2 [rad]")
    shape_ax.set_aspect("equal", adjustable="datalim")
    shape_ax.set_title("paths in the shape plane (o start, ■ end)", fontsize=10)
    shape_ax.legend(loc="best", fontsize=8)
    figure.suptitle("Time-optimal and two-switch motions compared (simulated)")
    return Plot(figure, shape_ax, artists)


# -- all of them ---------------------------------------------------------------


def paper_figures(plan: Plan, simulation: Simulation | None = None) -> dict[str, Plot]:
    """Figs. 2, 3, 4, 5(a), 5(b) and 5(c) for a two-switch plan, each on its own figure."""
    if simulation is None:
        simulation = simulate(plan.body, plan.x0, plan, momentum=plan.momentum,
                              t_eval=np.linspace(0.0, plan.T, 400))
    switches = plan.switching_times
    return {
        "fig2_regions": plot_regions(plan, extent=max(1.0, 1.2 * max(
            abs(plan.x0[0] - plan.target[0]), abs(plan.x0[1] - plan.target[1])))),
        "fig3_h_functions": plot_h_functions(plan),
        "fig4_phase_portrait": plot_phase_portrait(plan),
        "fig5a_states": plot_states(simulation, switching_times=switches),
        "fig5b_inputs": plot_inputs(simulation, switching_times=switches),
        "fig5c_filmstrip": plot_filmstrip(plan),
    }


def motion_figures(plan, simulation: Simulation | None = None) -> dict[str, Plot]:
    """The figures that make sense for ``plan``'s method.

    A two-switch plan gets :func:`paper_figures`. Any other motion gets its
    states, inputs and filmstrip (the Fig. 5 panels), and a comparison with the
    two-switch plan between the same states where that exists.
    """
    if plan.method == "bang-bang":
        return paper_figures(plan, simulation)
    from .errors import UnreachableTargetError  # noqa: PLC0415
    from .planners import plan as make_plan  # noqa: PLC0415

    if simulation is None:
        simulation = simulate(plan.body, plan.x0, plan, momentum=plan.momentum,
                              t_eval=np.linspace(0.0, plan.T, 400))
    switches = plan.switching_times
    figures = {
        "states": plot_states(simulation, switching_times=switches),
        "inputs": plot_inputs(simulation, switching_times=switches),
        "filmstrip": plot_filmstrip(plan),
    }
    for name, key in (("states", "Fig. 5(a)"), ("inputs", "Fig. 5(b)"), ("filmstrip", "Fig. 5(c)")):
        ax = figures[name].ax
        ax.set_title(ax.get_title().replace(key, f"{plan.method}, as {key}"), fontsize=10)
    try:
        two_switch = make_plan(plan.body, plan.x0, plan.target, u_max=plan.u_max,
                               momentum=plan.momentum)
    except UnreachableTargetError:
        two_switch = None
    if two_switch is not None:
        figures["comparison"] = plot_comparison({plan.method: plan, "two-switch": two_switch})
    return figures
