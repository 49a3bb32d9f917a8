r"""Planners layer: a proven lower bound on the minimum time of a request.

Any planned motion's T is an upper bound on the minimum time T* of its
request (same body, x0, target, u_max, P0). :func:`lower_bound` proves a
number below T*, so that ``[lower_bound(plan).T, plan.T]`` brackets the global
optimum, whichever basin a planner found.

The bound is a Lagrangian relaxation of the body angle's end condition,
certified by a subsolution of the Hamilton–Jacobi–Bellman inequality on the
shape plane. θ does not enter the dynamics (eq. 3), so for any number λ
(s/rad, the price of body rotation) and any Lipschitz function W(ψ) (s)
with

.. math::

    1 - \lambda\,(\gamma_1 + \gamma_2 u_1 + \gamma_3 u_2) + \nabla W \cdot u \ge 0
    \quad\text{for every shape } \psi \text{ a motion can pass and every } |u_i| \le u_m,

integrating along any motion from x0 to the target gives
``T >= λ Δθ + W(ψ0) − W(ψf)``: the bound, whatever the motion. The
condition is affine in u, so it is enough at the four corners of the rate
box: ``u s1 ∂W/∂ψ1 + u s2 ∂W/∂ψ2 + λ h_s(ψ) <= 1`` with
``h_s = γ1 − u_m (s1 γ2 + s2 γ3)``, s1, s2 = ±1.

A motion no longer than the plan's T stays where ``‖ψ − ψ0‖∞ + ‖ψ − ψf‖∞ <=
u_m T`` (and inside the joint ranges). That region is covered by a grid of
square cells of side h, each cut into two right triangles, and W is linear
on each triangle. On a triangle ∇W is constant and ``λ h_s`` differs from
its linear interpolant by at most ``|λ| M_s h² / 4`` (Waldron's bound for
linear interpolation on a simplex, R²/2 times the largest second directional
derivative M_s, with R = h/√2 the radius of the triangle's smallest enclosing
circle), so the condition at the triangle's three vertices with that margin
implies it on the whole triangle. The best λ and W for the grid solve one
linear programme (HiGHS, through :func:`scipy.optimize.linprog`): maximise
``λ Δθ + W(ψ0) − W(ψf)`` subject to those constraints.

The answer is then checked in plain arithmetic: if the solver's λ and W
break a constraint by v > 0, the bound is divided by 1 + v (the condition
then holds with 1 + v in place of 1), so a solver's tolerance never
overstates it. What remains assumed is M_s, the largest curvature of h_s over
the torus, found on a 1° grid from the analytic gradients of
:func:`~somersault.dynamics.gamma_gradients` by central differences, times
:data:`CURVATURE_ALLOWANCE`.

The relaxation prices body rotation at one rate λ wherever it happens, so
the bound cannot see that a short motion has no time to stay in the tuck,
where rotation is cheapest: it is the lower convex envelope of T*(Δθ), not
T* itself. On the paper's dive (1.5 somersaults, the method's T = 1.585 s)
it proves T* >= 1.307 s; on 3.5 somersaults (3.278 s), T* >= 2.977 s
(benchmarks/README.md lists more).

With ``layers=K`` W depends on θ too, piecewise linear between K + 1 layers
across the angles a motion can pass (:func:`_layered_certificate`): the
price −∂W/∂θ may then change with the shape and the angle, and the
condition ``1 + ∂W/∂θ θ̇ + ∇ψW·u >= 0`` bounds T by W(x0) − W(xf). That
is the same verification argument in three dimensions (with −∂W/∂θ held
>= 0); the bound rises with K, at the cost of a programme about 6 K times
as large: on the paper's dive at 0.2 rad, 1.400 s with K = 1 (4 s) and
1.504 s with K = 4 (37 s), 5.1 % below the method's T.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import time

import numpy as np

from .._namespace import public_dir
from ..body import JOINT_LIMIT_TOLERANCE
from .._validation import (check_plan, check_range, finite_scalar, integer_option,
                           momentum_value, positive_scalar, rate_bound)
from ..dynamics import gamma_gradients, gammas, momentum_map_coefficients, reaction_bound
from ..errors import InvalidInputError, OptimizationError

__all__ = ["LowerBound", "lower_bound", "SPACING", "MAX_CELLS", "CURVATURE_ALLOWANCE"]

SPACING = 0.2
"""Default side h of the grid's cells (rad). The bound's margin costs about
``λ M h² / 4`` of it (1.1 % on the paper's dive at 0.2 rad), while the linear
programme's time grows faster than 1/h² (on the paper's dive 0.5 s at 0.2 rad,
4 s at 0.1 rad and 100 s at 0.05 rad, for a bound higher by 0.8 % and 1.1 %)."""

MAX_CELLS = 5_000
"""Most cells the grid may have: a longer motion's region gets a coarser grid
(h grows until its cells fit), which keeps the linear programme to about 6 s
on the peer benchmark's cases (benchmarks/README.md; 17414 cells of a
3.5-somersault dive at 0.1 rad took 77 s); the bound is then lower but still
proven."""

CURVATURE_ALLOWANCE = 1.1
"""Factor on the largest curvature of h_s found on the 1° grid: the true
maximum between the samples is higher by the third derivative times the
spacing. Sampling down to 0.01° raised it by at most 0.01 % on the peer
benchmark's random bodies and 0.54 % on extreme ones (smallest over largest
inertia down to 5e-4; the sharpest peaks lie at ψ = 0 or π, on the grid);
10 % covers that with room."""


@dataclasses.dataclass(frozen=True)
class LowerBound:
    """A proven lower bound on the minimum time of a plan's request.

    Attributes
    ----------
    T : float
        No motion of the request is faster than this (s): ``T <= T*``. The
        certificate's value, or the joints' travel at full rate
        ``max |ψf − ψ0| / u_max`` where that is larger (on a coarse grid).
    upper : float
        The plan's T (s), an upper bound on T*.
    u_max : float
        The joint-speed bound of the request bounded (rad/s).
    multiplier : float
        λ, the price of body rotation (s/rad) of the certificate (with
        layers: −∂W/∂θ at the start).
    spacing : float
        Side h of the grid's cells (rad).
    cells : int
        Cells of the grid that cover the region a motion of at most
        ``upper`` can pass (with layers: prisms, a cell times a slab of θ).
    layers : int
        0, or the slabs of θ across which W is piecewise linear.
    violation : float
        The largest amount by which the solver's answer breaks a constraint
        (dimensionless); a positive one divided the bound by 1 + violation.
    solve_time : float
        Seconds taken.
    """

    T: float
    upper: float
    u_max: float
    multiplier: float
    spacing: float
    cells: int
    layers: int
    violation: float
    solve_time: float

    @property
    def gap(self) -> float:
        """``(upper − T) / upper``: how far the plan can be from the fastest motion."""
        return (self.upper - self.T) / self.upper if self.upper > 0 else 0.0

    def summary(self) -> dict:
        """The bound as plain values (JSON-ready)."""
        values = dataclasses.asdict(self)
        values["gap"] = self.gap
        return values

    def __str__(self) -> str:
        return "\n".join([f"lower bound T [s]      {self.T:.6f}",
                          f"plan's T [s]           {self.upper:.6f}",
                          f"u_max [rad/s]          {self.u_max:.6g}",
                          f"gap                    {100 * self.gap:.2f} %",
                          f"rotation price [s/rad] {self.multiplier:.6f}",
                          f"grid                   {self.cells} cells of {self.spacing:.4g} rad"
                          + (f", {self.layers} slabs of θ" if self.layers else "")])


def _curvatures(q, u_max: float) -> np.ndarray:
    """Largest second directional derivative of h_s over the torus, per sign pair (rad/s/rad²).

    Returned in the order (s1, s2) = (+, +), (+, −), (−, +), (−, −), each
    times :data:`CURVATURE_ALLOWANCE`.
    """
    grid = np.linspace(-np.pi, np.pi, 360, endpoint=False)
    psi1, psi2 = np.meshgrid(grid, grid, indexing="ij")
    step = 1e-5
    # Central differences of the analytic gradients: the Hessians of γ1, γ2, γ3.
    _, p1, p2 = gamma_gradients(q, psi1 + step, psi2)
    _, m1, m2 = gamma_gradients(q, psi1 - step, psi2)
    _, _, p22 = gamma_gradients(q, psi1, psi2 + step)
    _, _, m22 = gamma_gradients(q, psi1, psi2 - step)
    h11 = [(a - b) / (2 * step) for a, b in zip(p1, m1)]
    h12 = [(a - b) / (2 * step) for a, b in zip(p2, m2)]
    h22 = [(a - b) / (2 * step) for a, b in zip(p22, m22)]
    out = []
    for s1, s2 in _SIGNS:
        w = (1.0, -u_max * s1, -u_max * s2)  # h_s = γ1 − u (s1 γ2 + s2 γ3)
        a, b, c = (sum(wk * hk for wk, hk in zip(w, h)) for h in (h11, h12, h22))
        # Spectral norm of the symmetric [[a, b], [b, c]].
        out.append(np.max(np.abs((a + c) / 2) + np.hypot((a - c) / 2, b)))
    return CURVATURE_ALLOWANCE * np.array(out)


_SIGNS = ((1, 1), (1, -1), (-1, 1), (-1, -1))


def _region(p0, pf, reach, ranges, spacing, max_cells):
    """The grid covering the shapes a motion of ``reach = u_m T`` can pass.

    Returns the grid's origin (shape (2,)), its spacing, its node counts
    (2,), and the lower-left node indices (i, j) of the cells kept: those
    that can meet ``‖ψ − ψ0‖∞ + ‖ψ − ψf‖∞ <= reach`` (that sum changes by at
    most h from a cell's centre to its corners), at most ``max_cells`` of
    them (the spacing grows until they fit).
    """
    # A plan may pass a joint's end by JOINT_LIMIT_TOLERANCE: the grid reaches that far.
    low = np.maximum(np.maximum(p0, pf) - reach, [r[0] - JOINT_LIMIT_TOLERANCE for r in ranges])
    high = np.minimum(np.minimum(p0, pf) + reach, [r[1] + JOINT_LIMIT_TOLERANCE for r in ranges])
    span = np.maximum(high - low, 0.0)
    while True:
        counts = np.maximum(np.ceil(span / spacing).astype(int), 1) + 1
        i, j = np.meshgrid(np.arange(counts[0] - 1), np.arange(counts[1] - 1), indexing="ij")
        centre1, centre2 = low[0] + (i + 0.5) * spacing, low[1] + (j + 0.5) * spacing
        norm = (np.maximum(abs(centre1 - p0[0]), abs(centre2 - p0[1]))
                + np.maximum(abs(centre1 - pf[0]), abs(centre2 - pf[1])))
        keep = norm <= reach + spacing
        if np.count_nonzero(keep) <= max_cells:
            return low, spacing, counts, i[keep], j[keep]
        spacing *= 1.02 * math.sqrt(np.count_nonzero(keep) / max_cells)


def _triangles(ci, cj, counts):
    """The two triangles of each cell (i, j), as flat node indices.

    Lower-left (i, j), (i+1, j), (i, j+1) and upper-right (i+1, j+1),
    (i, j+1), (i+1, j); each as ``(vertices, (along1, along2))`` with
    ``along1 = (from, to)`` the nodes whose difference over h is ∂W/∂ψ1 on
    the triangle, ``along2`` the same for ∂W/∂ψ2.
    """
    flat = functools.partial(np.ravel_multi_index, dims=counts)
    a, b, c, d = flat((ci, cj)), flat((ci + 1, cj)), flat((ci, cj + 1)), flat((ci + 1, cj + 1))
    return [((a, b, c), ((a, b), (a, c))), ((d, c, b), ((c, d), (b, d)))]


def _barycentric(point, low, spacing, counts):
    """Node (i, j) pairs and weights of the triangle holding ``point``."""
    f = (np.asarray(point) - low) / spacing
    i = int(min(max(math.floor(f[0]), 0), counts[0] - 2))
    j = int(min(max(math.floor(f[1]), 0), counts[1] - 2))
    a, b = f[0] - i, f[1] - j
    if a + b <= 1.0:  # the lower-left triangle of the cell
        return [((i, j), 1.0 - a - b), ((i + 1, j), a), ((i, j + 1), b)]
    return [((i + 1, j + 1), a + b - 1.0), ((i, j + 1), 1.0 - a), ((i + 1, j), 1.0 - b)]


def _solve(cost, matrix, rhs, free, signed, x0, target, u_max, project=None):
    """Solve ``min cost·x, matrix x <= rhs`` (HiGHS) and read the bound it proves.

    ``free`` marks the variables left free (the others are 0), ``signed`` the
    indices of variables held >= 0; ``project(x)``, if given, makes the
    solver's x meet exactly the constraints that the violation below cannot
    stand for. Returns ``(x, bound, violation)``: the bound is −cost·x divided
    by 1 + the largest violation of a constraint where there is one, and at
    least the joints' travel time at full rate (a bound too, which a coarse
    grid may not reach).
    """
    from scipy.optimize import linprog  # noqa: PLC0415  (imported when used)

    bounds = [(None, None) if f else (0.0, 0.0) for f in free]
    for index in signed:
        bounds[index] = (0.0, None)
    answer = linprog(cost, A_ub=matrix, b_ub=rhs, bounds=bounds, method="highs-ipm")
    if answer.status != 0 or answer.x is None:
        raise OptimizationError(f"the lower bound's linear programme was not solved "
                                f"(HiGHS: {answer.message})")
    x = np.where(free, answer.x, 0.0)
    x[list(signed)] = answer.x[list(signed)]
    if project is not None:
        project(x)
    violation = float(np.max(matrix @ x - rhs))
    value = float(-(cost @ x))
    bound = value / (1.0 + violation) if violation > 0.0 else value
    return x, max(bound, float(np.max(np.abs(target[:2] - x0[:2]))) / u_max), violation


def lower_bound(plan, *, u_max: float | None = None, spacing: float = SPACING,
                max_cells: int = MAX_CELLS, layers: int = 0) -> LowerBound:
    """Prove a lower bound on the minimum time of ``plan``'s request.

    Parameters
    ----------
    plan : Plan
        Any plan (its T bounds the region searched; its body, x0, target,
        u_max and momentum pose the request). With ``modulo_2pi`` the bound
        is for the target angle the plan reached.
    u_max : float, optional
        The request's bound on the joint rates (rad/s), default the plan's;
        at least the plan's, whose motion is then one of the request's too. A
        two-switch plan at a final time has lowered its ``u_max``: pass the
        bound asked for to bound the request.
    spacing : float, default :data:`SPACING`
        Side of the grid's cells (rad), in [1e-3, 1]; a finer grid gives a
        higher bound and a larger linear programme.
    max_cells : int, default :data:`MAX_CELLS`
        Most cells of the grid, in [100, 10**6]; the spacing grows to fit.
    layers : int, default 0
        0: W on the shape plane and one price λ (fast). K in [1, 64]: W
        piecewise linear in θ too, between K + 1 layers across the angles a
        motion of at most the plan's T can pass, so that the price of
        rotation may change with the shape and the angle: a higher bound
        from a linear programme about 6 K times as large (on the paper's
        dive at 0.2 rad, 1.307 s with 0 layers in 0.5 s, 1.400 s with 1 in
        4 s, 1.504 s with 4 in 37 s, against the method's 1.585 s).

    Returns
    -------
    LowerBound

    Raises
    ------
    InvalidInputError
        If ``plan`` is not a plan (or its T, u_max or momentum is not a
        finite number in its range), or ``u_max``, ``spacing``,
        ``max_cells`` or ``layers`` is out of its range.
    OptimizationError
        If the linear programme is not solved.
    """
    return _certificate(plan, spacing, max_cells, u_max, layers)[0]


def _certificate(plan, spacing, max_cells, u_max=None, layers=0):
    """:func:`lower_bound` and its certificate: the grid and the W and λ it proves the bound by.

    Returns ``(bound, grid)`` with ``grid`` a dict of ``low`` (the origin, rad),
    ``spacing`` (rad), ``cells`` (the kept cells' lower-left node indices,
    shape (2, n)), ``W`` (s, shape of the nodes) and ``multiplier`` (s/rad);
    ``grid`` is None for a plan at its target. With layers, ``W`` has shape
    (layers + 1, nodes…) and ``grid`` also holds ``bottom`` and ``slab`` (the
    first layer's θ' and the layers' spacing, rad), ``sign`` (θ' = sign θ)
    and ``prisms`` (per slab, the kept cells' indices, shape (2, n)).
    """
    from scipy.sparse import coo_matrix  # noqa: PLC0415  (imported when used)

    check_plan("plan", plan)
    spacing = check_range("spacing", spacing, positive_scalar("spacing", spacing), 1e-3, 1.0,
                          "rad")
    max_cells = integer_option("max_cells", max_cells, 100, 10**6)
    layers = integer_option("layers", layers, 0, 64)
    T_up = finite_scalar("plan.T", plan.T)
    if T_up < 0.0:
        raise InvalidInputError("plan.T", plan.T, "must be >= 0")
    planned = rate_bound("plan.u_max", plan.u_max)
    momentum_value("plan.momentum", plan.momentum)
    if u_max is None:
        u_max = planned
    elif rate_bound("u_max", u_max) < planned:
        raise InvalidInputError("u_max", u_max, f"must be at least the plan's u_max "
                                                f"({planned:g} rad/s)")
    start = time.perf_counter()
    body, u_max = plan.body, float(u_max)
    x0, target = np.asarray(plan.x0, dtype=float), np.asarray(plan.target, dtype=float)
    rotation = target[2] - x0[2]
    if T_up <= 0.0:
        return LowerBound(0.0, T_up, u_max, 0.0, spacing, 0, layers, 0.0,
                          time.perf_counter() - start), None
    q = momentum_map_coefficients(body, plan.momentum)
    low, h, counts, ci, cj = _region(x0[:2], target[:2], u_max * T_up, body.joint_ranges,
                                     spacing, max_cells)
    nodes = counts[0] * counts[1]
    margin = _curvatures(q, u_max) * h * h / 4.0  # |λ| M_s R²/2 with R² = h²/2, per sign pair
    if layers:
        return _layered_certificate(plan, q, u_max, low, h, counts, ci, cj, margin, layers,
                                    start)
    lam_plus, lam_minus = nodes, nodes + 1
    rows, cols, vals = [], [], []
    count = ci.size
    row = 0
    for vertices, (w1, w2) in _triangles(ci, cj, counts):
        # h_s at the three vertices (eq. 2's drift less the reaction), per sign pair: the
        # constraint holds at every vertex if it holds with h_s's largest vertex value
        # against λ+ and its smallest against λ− (one of the two is 0 at the optimum).
        values = [gammas(q, low[0] + i * h, low[1] + j * h)
                  for i, j in (np.unravel_index(v, counts) for v in vertices)]
        for (s1, s2), e in zip(_SIGNS, margin):
            h_s = np.array([g1 - u_max * (s1 * g2 + s2 * g3) for g1, g2, g3 in values])
            index = row + np.arange(count)
            rows += [index] * 6
            cols += [w1[1], w1[0], w2[1], w2[0], np.full(count, lam_plus),
                     np.full(count, lam_minus)]
            k1, k2 = np.full(count, u_max * s1 / h), np.full(count, u_max * s2 / h)
            vals += [k1, -k1, k2, -k2, h_s.max(axis=0) + e, -h_s.min(axis=0) + e]
            row += count
    matrix = coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                        shape=(row, nodes + 2)).tocsr()
    rhs = np.ones(row)
    # Maximise λ Δθ + W(ψ0) − W(ψf) (linprog minimises); W is fixed to 0 at ψf's first node
    # (W is defined up to a constant).
    cost = np.zeros(nodes + 2)
    end = _barycentric(target[:2], low, h, counts)
    for (node, weight) in _barycentric(x0[:2], low, h, counts):
        cost[np.ravel_multi_index(node, counts)] -= weight
    for (node, weight) in end:
        cost[np.ravel_multi_index(node, counts)] += weight
    cost[lam_plus], cost[lam_minus] = -rotation, rotation
    free = np.zeros(nodes + 2, dtype=bool)
    free[matrix.indices] = True  # nodes outside every kept cell are fixed (unused)
    free[np.ravel_multi_index(end[0][0], counts)] = False
    x, bound, violation = _solve(cost, matrix, rhs, free, (nodes, nodes + 1), x0, target, u_max)
    multiplier = float(x[lam_plus] - x[lam_minus])
    grid = {"low": low, "spacing": h, "cells": np.stack((ci, cj)),
            "W": x[:nodes].reshape(counts), "multiplier": multiplier}
    return LowerBound(bound, T_up, u_max, multiplier, h, int(count), 0, violation,
                      time.perf_counter() - start), grid


def _layered_certificate(plan, q, u_max, low, h, counts, ci, cj, margin, layers, start):
    """:func:`_certificate` with W piecewise linear in θ too, between ``layers + 1`` layers.

    In θ' = σθ, σ the sign of the rotation (of P0 if there is none), the price
    λ = −∂W/∂θ' is held >= 0 at every node. On a prism (a triangle times a slab
    of θ') λ is then linear in ψ and >= 0, ∇ψW is affine in θ', and
    ``u s·∇ψW + λ σh_s <= 1`` holds on the whole prism if it holds at both of
    the slab's layers with λ at each of the triangle's vertices and σh_s at
    its largest vertex value plus the curvature margin. The layers span the
    θ' a motion of at most T_up can pass (|θ̇| <= |P0| / I_min + u_m times
    :func:`~somersault.dynamics.reaction_bound`, with 1 % to spare), and a prism is kept
    if ``d(x, x0) + d(x, xf) <= T_up`` can hold in it, d the time the joints'
    or the body's fastest rate needs between two states.
    """
    from scipy.sparse import coo_matrix  # noqa: PLC0415  (imported when used)

    body, T_up = plan.body, float(plan.T)
    x0, target = np.asarray(plan.x0, dtype=float), np.asarray(plan.target, dtype=float)
    rotation = target[2] - x0[2]
    sign = math.copysign(1.0, rotation if rotation != 0.0 else plan.momentum)
    theta0, theta_f = sign * x0[2], sign * target[2]
    rate = 1.01 * (abs(plan.momentum) / body.inertia_range[0] + u_max * reaction_bound(body))
    bottom = 0.5 * (theta0 + theta_f - rate * T_up)
    slab = rate * T_up / layers
    nodes = counts[0] * counts[1]
    centre1, centre2 = low[0] + (ci + 0.5) * h, low[1] + (cj + 0.5) * h
    ends = ((x0[0], x0[1], theta0), (target[0], target[1], theta_f))

    def travel(theta, end):  # a lower bound on the time between the prisms' centres and end
        return np.maximum(np.maximum(abs(centre1 - end[0]), abs(centre2 - end[1])) / u_max,
                          abs(theta - end[2]) / rate)

    slack = 2.0 * max(h / (2.0 * u_max), slab / (2.0 * rate))  # centre to corner, both ends
    rows, cols, vals, prisms = [], [], [], []
    row = 0
    used = np.zeros((layers + 1, nodes), dtype=bool)
    for k in range(layers):
        theta = bottom + (k + 0.5) * slab
        keep = travel(theta, ends[0]) + travel(theta, ends[1]) <= T_up + slack
        prisms.append(np.stack((ci[keep], cj[keep])))
        n = int(np.count_nonzero(keep))
        for vertices, (w1, w2) in _triangles(ci[keep], cj[keep], counts):
            for v in vertices:
                used[k, v] = used[k + 1, v] = True
            values = [gammas(q, low[0] + i * h, low[1] + j * h)
                      for i, j in (np.unravel_index(v, counts) for v in vertices)]
            for (s1, s2), e in zip(_SIGNS, margin):
                c = np.max([sign * (g1 - u_max * (s1 * g2 + s2 * g3)) for g1, g2, g3 in values],
                           axis=0) + e
                k1, k2 = np.full(n, u_max * s1 / h), np.full(n, u_max * s2 / h)
                for end in (k, k + 1):
                    for v in vertices:
                        index = row + np.arange(n)
                        rows += [index] * 6
                        cols += [end * nodes + w1[1], end * nodes + w1[0],
                                 end * nodes + w2[1], end * nodes + w2[0],
                                 k * nodes + v, (k + 1) * nodes + v]
                        vals += [k1, -k1, k2, -k2, c / slab, -c / slab]
                        row += n
    conditions = row
    for k in range(layers):  # λ >= 0: W on layer k + 1 <= W on layer k
        both = np.flatnonzero(used[k] & used[k + 1])
        index = row + np.arange(both.size)
        rows += [index, index]
        cols += [(k + 1) * nodes + both, k * nodes + both]
        vals += [np.ones(both.size), -np.ones(both.size)]
        row += both.size
    size = (layers + 1) * nodes
    matrix = coo_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
                        shape=(row, size)).tocsr()
    rhs = np.concatenate([np.ones(conditions), np.zeros(row - conditions)])

    def weights(point, theta):  # W at (ψ, θ') as (variable, weight) pairs
        f = (theta - bottom) / slab
        k = min(max(int(math.floor(f)), 0), layers - 1)
        for node, weight in _barycentric(point, low, h, counts):
            flat = int(np.ravel_multi_index(node, counts))
            yield k * nodes + flat, weight * (k + 1 - f)
            yield (k + 1) * nodes + flat, weight * (f - k)

    cost = np.zeros(size)
    for index, weight in weights(x0[:2], theta0):
        cost[index] -= weight
    for index, weight in weights(target[:2], theta_f):
        cost[index] += weight
    free = used.ravel().copy()
    free[max(weights(target[:2], theta_f), key=lambda pair: pair[1])[0]] = False  # W's constant

    def signed_prices(x):  # λ >= 0 exactly: the solver may leave W on layer k + 1 a hair above
        layered = x.reshape(layers + 1, nodes)  # layer k, which 1 + v does not cover
        for k in range(layers):
            both = used[k] & used[k + 1]
            layered[k + 1, both] = np.minimum(layered[k + 1, both], layered[k, both])

    x, bound, violation = _solve(cost, matrix, rhs, free, (), x0, target, u_max, signed_prices)
    W = x.reshape(layers + 1, *counts)
    k = min(max(int(math.floor((theta0 - bottom) / slab)), 0), layers - 1)
    price = sum(weight * (W[k][node] - W[k + 1][node])
                for node, weight in _barycentric(x0[:2], low, h, counts)) / slab
    grid = {"low": low, "spacing": h, "cells": np.stack((ci, cj)), "W": W,
            "multiplier": float(sign * price), "bottom": bottom, "slab": slab, "sign": sign,
            "prisms": prisms}
    return LowerBound(bound, T_up, u_max, float(sign * price), h, sum(p.shape[1] for p in prisms),
                      layers, violation, time.perf_counter() - start), grid


__dir__ = public_dir(__all__)
