"""The proven lower bound on a request's minimum time: its certificate, against the plans."""

from __future__ import annotations

import json
import math
import types

import numpy as np
import pytest

import somersault
from somersault import Body, InvalidInputError, lower_bound, plan
from somersault.body import JOINT_LIMIT_TOLERANCE
from somersault.dynamics import gammas, momentum_map_coefficients
from somersault._validation import PLAN_ATTRIBUTES
from somersault.paper import EXAMPLE
from somersault.planners.bounds import _certificate, _curvatures

X0, TARGET = EXAMPLE.x0, EXAMPLE.target


@pytest.fixture(scope="module")
def two_switch():
    return plan(EXAMPLE.body(), X0, TARGET, u_max=4.0, momentum=70.0)


def _interpolant(grid, points, W):
    """W's linear interpolant at ``points`` (n, 2) and its gradient, from the node values
    ``W(i, j)``: on the lower-left triangle of a point's cell where the point's coordinates
    in the cell sum to at most 1, else on the upper-right one."""
    h = grid["spacing"]
    f = (points - grid["low"]) / h
    i, j = np.floor(f).astype(int).T
    a, b = (f - np.floor(f)).T
    lower = a + b <= 1.0
    w00, w10, w01, w11 = W(i, j), W(i + 1, j), W(i, j + 1), W(i + 1, j + 1)
    value = np.where(lower, w00 * (1 - a - b) + w10 * a + w01 * b,
                     w11 * (a + b - 1) + w01 * (1 - a) + w10 * (1 - b))
    return (value, np.where(lower, w10 - w00, w11 - w01) / h,
            np.where(lower, w01 - w00, w11 - w10) / h)


def _condition(plan_, grid, points):
    """1 − λ f + ∇W · u at its worst over the rate box, at ``points`` (shape (n, 2)).

    Written from the bound's definition, not from its linear programme: W is read
    as the linear interpolant on the triangle holding each point (the lower-left
    triangle of its cell where the cell's coordinates sum to at most 1).
    """
    q = momentum_map_coefficients(plan_.body, plan_.momentum)
    lam = grid["multiplier"]
    _, dW1, dW2 = _interpolant(grid, points, lambda i, j: grid["W"][i, j])
    g1, g2, g3 = gammas(q, points[:, 0], points[:, 1])
    u = plan_.u_max
    return 1.0 - lam * g1 - u * (np.abs(dW1 - lam * g2) + np.abs(dW2 - lam * g3))


def _points_in_cells(grid, per_cell, rng):
    """Random points in every kept cell, and the cells' corners and edge midpoints."""
    h, low = grid["spacing"], grid["low"]
    corners = grid["cells"].T * h + low
    # The lower-left triangle's vertices and edge midpoints, and (a hair across the
    # diagonal) the upper-right triangle's.
    offsets = np.concatenate([rng.uniform(0.0, 1.0, (per_cell, 2)),
                              [[0, 0], [1, 0], [0, 1], [0.5, 0], [0, 0.5], [0.5, 0.5],
                               [1, 1], [1, 2e-9], [2e-9, 1], [1, 0.5], [0.5, 1]]])
    # Stay a hair inside the cell, so that every point is read in the cell it was drawn in.
    offsets = np.clip(offsets, 1e-9, 1 - 1e-9)
    return (corners[:, None, :] + h * offsets[None, :, :]).reshape(-1, 2)


@pytest.mark.parametrize("momentum, spacing", [(70.0, 0.2), (-70.0, 0.3)])
def test_the_certificate_holds_everywhere_between_its_vertices(momentum, spacing):
    """The linear programme imposes the condition at the vertices with a curvature margin;
    on dense random points of every cell the condition must hold as written."""
    target = TARGET if momentum > 0 else (TARGET[0], TARGET[1], X0[2] - 3 * math.pi)
    motion = plan(EXAMPLE.body(), X0, target, u_max=4.0, momentum=momentum)
    bound, grid = _certificate(motion, spacing, somersault.planners.bounds.MAX_CELLS)
    points = _points_in_cells(grid, 40, np.random.default_rng(5))
    worst = _condition(motion, grid, points).min()
    assert worst >= -max(bound.violation, 0.0) - 1e-12
    # The condition is tight to its margin somewhere (at a vertex of an active constraint:
    # the programme pushed W and λ that far), and the multiplier prices rotation the way
    # the drift turns the body.
    q = momentum_map_coefficients(motion.body, momentum)
    margin = abs(bound.multiplier) * _curvatures(q, 4.0).max() * grid["spacing"] ** 2 / 4
    assert worst <= margin + 1e-9
    assert math.copysign(1.0, bound.multiplier) == math.copysign(1.0, momentum)
    # The bound is the certificate's λ Δθ + W(ψ0) − W(ψf), by the same interpolation.
    ends = np.array([X0[:2], target[:2]])
    values = _interpolant(grid, ends, lambda i, j: grid["W"][i, j])[0]
    value = bound.multiplier * (target[2] - X0[2]) + values[0] - values[1]
    assert value / (1 + max(bound.violation, 0.0)) > np.max(np.abs(ends[1] - ends[0])) / 4.0
    assert bound.T == pytest.approx(value / (1 + max(bound.violation, 0.0)), rel=1e-9)


@pytest.mark.parametrize("method", ["bang-bang", "time-optimal"])
def test_the_grid_covers_the_whole_motion(method):
    """The certificate must hold wherever a motion goes: the planned motion's shapes lie in
    the kept cells, and so do those of the faster motion when the slower plan poses it."""
    motion = plan(EXAMPLE.body(), X0, TARGET, u_max=4.0, momentum=70.0, method=method)
    _, grid = _certificate(motion, 0.2, 5000)
    kept = {tuple(cell) for cell in grid["cells"].T}
    faster = plan(EXAMPLE.body(), X0, TARGET, u_max=4.0, momentum=70.0, method="time-optimal")
    for shapes in (motion, faster):
        psi = np.asarray(shapes.x(np.linspace(0.0, shapes.T, 2001)))[:, :2]
        cells = np.floor((psi - grid["low"]) / grid["spacing"]).astype(int)
        assert all(tuple(cell) in kept for cell in cells)


def _layered_condition(plan_, grid, points, thetas):
    """1 + ∂W/∂θ' θ̇' + ∇ψW · u at its worst over the rate box, at ``points`` (n, 2) and θ'.

    θ' = σθ, θ̇' = σ(γ1 + γ2 u1 + γ3 u2); W is read as the linear interpolant on
    the triangle holding each point, linear in θ' between the two layers around it.
    """
    q = momentum_map_coefficients(plan_.body, plan_.momentum)
    W, sign = grid["W"], grid["sign"]
    level = (thetas - grid["bottom"]) / grid["slab"]
    k = np.floor(level).astype(int)
    s = level - k
    v0, a1, a2 = _interpolant(grid, points, lambda i, j: W[k, i, j])
    v1, b1, b2 = _interpolant(grid, points, lambda i, j: W[k + 1, i, j])
    dtheta = (v1 - v0) / grid["slab"]
    d1, d2 = (1 - s) * a1 + s * b1, (1 - s) * a2 + s * b2
    g1, g2, g3 = (sign * g for g in gammas(q, points[:, 0], points[:, 1]))
    u = plan_.u_max
    return 1 + dtheta * g1 - u * (np.abs(d1 + dtheta * g2) + np.abs(d2 + dtheta * g3))


@pytest.mark.parametrize("momentum, layers", [(70.0, 3), (-70.0, 1)])
def test_the_layered_certificate_holds_everywhere_in_its_prisms(momentum, layers):
    """With W piecewise linear in θ too, the condition holds on dense random points of
    every kept prism, and the bound beats the one of a single price on the same grid."""
    target = TARGET if momentum > 0 else (TARGET[0], TARGET[1], X0[2] - 3 * math.pi)
    motion = plan(EXAMPLE.body(), X0, target, u_max=4.0, momentum=momentum)
    bound, grid = _certificate(motion, 0.4, 5000, None, layers)
    assert bound.layers == layers and grid["sign"] == math.copysign(1.0, momentum)
    rng = np.random.default_rng(7)
    worst = math.inf
    for k, cells in enumerate(grid["prisms"]):
        points = _points_in_cells({"spacing": grid["spacing"], "low": grid["low"],
                                   "cells": cells}, 20, rng)
        for where in (1e-9, rng.uniform(0, 1), 1 - 1e-9):  # the slab's ends and inside it
            thetas = np.full(len(points), grid["bottom"] + (k + where) * grid["slab"])
            worst = min(worst, _layered_condition(motion, grid, points, thetas).min())
    assert worst >= -max(bound.violation, 0.0) - 1e-12
    # The argument needs the price −∂W/∂θ' >= 0 exactly at every node of a kept prism.
    for k, (i, j) in enumerate(grid["prisms"]):
        for di, dj in ((0, 0), (1, 0), (0, 1), (1, 1)):
            assert np.all(grid["W"][k + 1, i + di, j + dj] <= grid["W"][k, i + di, j + dj])
    single = lower_bound(motion, spacing=0.4)
    assert bound.spacing == single.spacing
    assert single.T < bound.T <= plan(EXAMPLE.body(), X0, target, u_max=4.0, momentum=momentum,
                                      method="time-optimal").T
    # The price at the start prices rotation the way the drift turns the body.
    assert math.copysign(1.0, bound.multiplier) == math.copysign(1.0, momentum)


def test_the_bound_lies_below_the_fastest_motion_found(two_switch):
    """Whichever plan poses it, the bound is below the time-optimal method's T, and above
    the joints' travel time and the drift's bound."""
    fastest = plan(EXAMPLE.body(), X0, TARGET, u_max=4.0, momentum=70.0, method="time-optimal")
    from_paper = lower_bound(two_switch)
    from_fastest = lower_bound(fastest)
    for bound in (from_paper, from_fastest):
        assert bound.T <= fastest.T
        # 1.307 s at the default spacing against T* = 1.585 s: the relaxation's gap.
        assert bound.T >= 0.8 * fastest.T
    assert from_paper.upper == two_switch.T and from_fastest.upper == fastest.T
    assert from_fastest.gap == pytest.approx(1 - from_fastest.T / fastest.T)
    travel = max(abs(t - s) for s, t in zip(X0[:2], TARGET[:2])) / 4.0
    body = EXAMPLE.body()
    fastest_turn = (70.0 / body.inertia_range[0]
                    + 4.0 * somersault.dynamics.reaction_bound(body))
    assert from_fastest.T > max(travel, (TARGET[2] - X0[2]) / fastest_turn)


def test_the_bound_stays_within_the_joint_ranges():
    """With ranges the region is cut to them; the certificate holds there, below the plan."""
    body = Body(**{k: getattr(EXAMPLE.body(), k) for k in ("M", "m1", "m2", "l1", "l2", "J",
                                                           "J1", "J2", "r")},
                psi1_range=(-3.8, 3.8), psi2_range=(-3.8, 3.8))
    motion = plan(body, X0, TARGET, u_max=4.0, momentum=70.0)
    bound, grid = _certificate(motion, 0.2, 5000)
    points = _points_in_cells(grid, 10, np.random.default_rng(6))
    end = 3.8 + JOINT_LIMIT_TOLERANCE  # as far as a plan may pass a joint's end
    inside = np.all(np.abs(points) <= end, axis=1)  # a last cell may overhang an end
    assert _condition(motion, grid, points[inside]).min() >= -max(bound.violation, 0) - 1e-12
    # Without the ranges the region would reach 4 T = 7.9 rad below the start: it is cut at
    # the ranges' lower ends (above, the reach of T cuts it first) and never passes them.
    corners = grid["cells"].T * grid["spacing"] + grid["low"]
    assert corners.min(axis=0) == pytest.approx([-end, -end], abs=1e-12)
    assert np.all(corners.max(axis=0) < end)
    assert bound.T <= motion.T


def test_the_bound_scales_with_the_speed_bound(two_switch):
    """At c u_max and c P0 the request is the same motion c times as fast: bound / c."""
    c = 2.5
    faster = plan(EXAMPLE.body(), X0, TARGET, u_max=4.0 * c, momentum=70.0 * c)
    slow, fast = lower_bound(two_switch), lower_bound(faster)
    assert fast.spacing == slow.spacing and fast.cells == slow.cells
    # The linear programmes are the same up to the scale, solved to HiGHS's tolerance.
    assert fast.T == pytest.approx(slow.T / c, rel=1e-7)
    assert fast.multiplier == pytest.approx(slow.multiplier / c, rel=1e-5)


def test_a_plan_bounds_a_request_of_a_higher_speed_bound(two_switch):
    """A two-switch plan at a final time lowers its speed; bounded at the speed asked for,
    the bound lies below the fastest motion at that speed, and a lower speed is refused."""
    slowed = plan(EXAMPLE.body(), X0, TARGET, u_max=4.0, momentum=70.0, final_time=2.9)
    assert slowed.u_max < 1.0
    fastest = plan(EXAMPLE.body(), X0, TARGET, u_max=4.0, momentum=70.0, method="time-optimal")
    asked = lower_bound(slowed, u_max=4.0)
    assert asked.u_max == 4.0 and asked.T <= fastest.T
    assert lower_bound(slowed).T > fastest.T  # its own, slower request
    with pytest.raises(InvalidInputError) as info:
        lower_bound(two_switch, u_max=3.9)
    assert info.value.field == "u_max" and "at least the plan's u_max (4 rad/s)" in str(info.value)


@pytest.mark.parametrize("field, value", [("T", math.nan), ("T", math.inf), ("T", -1.0),
                                          ("u_max", 0.0), ("u_max", math.nan),
                                          ("momentum", math.nan)])
def test_a_plan_with_a_bad_number_is_refused(two_switch, field, value):
    forged = types.SimpleNamespace(**{name: getattr(two_switch, name)
                                      for name in PLAN_ATTRIBUTES})
    setattr(forged, field, value)
    with pytest.raises(InvalidInputError) as info:
        lower_bound(forged)
    assert info.value.field == f"plan.{field}"


def test_a_plan_at_its_target_is_bounded_by_zero():
    at_target = plan(EXAMPLE.body(), X0, X0, u_max=4.0, momentum=70.0, method="time-optimal")
    assert at_target.T == 0.0
    assert lower_bound(at_target).T == 0.0


def test_the_bound_reads_as_values_and_text(two_switch):
    bound = lower_bound(two_switch, spacing=0.3)
    values = json.loads(json.dumps(bound.summary()))
    assert values["T"] == pytest.approx(bound.T) and values["gap"] == pytest.approx(bound.gap)
    assert values["spacing"] == pytest.approx(0.3)
    text = str(bound)
    assert f"{bound.T:.6f}" in text and "cells of 0.3 rad" in text


def test_a_long_motion_gets_a_coarser_grid_within_the_cap(two_switch):
    bound = lower_bound(two_switch, spacing=0.05, max_cells=500)
    assert bound.spacing > 0.05 and bound.cells <= 500
    assert bound.T <= two_switch.T


@pytest.mark.parametrize("field, value", [
    ("plan", (1.0, 2.0)), ("spacing", 0.0), ("spacing", -0.1), ("spacing", math.nan),
    ("spacing", 2.0), ("spacing", "0.1"), ("max_cells", 50), ("max_cells", True),
    ("max_cells", 2.5), ("max_cells", 10**7), ("layers", -1), ("layers", 65), ("layers", 1.0),
    ("layers", True)])
def test_bad_input_names_its_field(two_switch, field, value):
    arguments = {"plan": two_switch, "spacing": 0.2, "max_cells": 5000, "layers": 0,
                 field: value}
    with pytest.raises(InvalidInputError) as info:
        lower_bound(arguments.pop("plan"), **arguments)
    assert info.value.field == field
