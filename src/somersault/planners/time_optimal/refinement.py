"""Planners layer, time-optimal method, step 3: the exact switching times (and singular laws)."""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..._namespace import public_dir
from ...body import Body
from ...errors import OptimizationError
from ..casadi_model import (casadi_module, fixed_rate, free_joints, rk4, serialized,
                            solve_quietly, symbolic_model)
from .shooting import single_shooting, terminal_rows
from .structure import structure_text
from .transcription import Transcription

__all__ = ["Refined", "refine", "blips", "refine_without_blips", "refine_piecewise"]


MAX_ITERATIONS = 100
"""Iterations of the refinement's IPOPT before its last iterate is projected and polished."""

ACCEPTABLE_ITERATIONS = 5
"""Consecutive iterates within IPOPT's acceptable tolerance (1e-6) that end a refinement.

Fewer than IPOPT's default, 15: on a chattering structure T settles long
before the stationarity measure does, and the extra iterations change T only
in its last digits. Every answer is still checked by simulation and against
its transcription."""

HISTORY = 20
"""Limited-memory IPOPT's history in the refinement (IPOPT's default is 6).

A structure has up to about 20 arcs and 10 directions free of its end and
entry conditions: a history of six pairs cannot hold that reduced Hessian,
and the iteration creeps. The low-rank update is put into the KKT matrix
(``limited_memory_aug_solver`` ``"extended"``): one factorisation of a
slightly larger matrix instead of Sherman–Morrison's two backsolves per pair,
the same iterates. Iteration counts: benchmarks/README.md."""

PROJECTION_TOLERANCE = 1e-11
"""rad: how closely a projected refinement meets its end and entry conditions."""

STATIONARITY_TOLERANCE = 1e-8
"""The largest reduced gradient of T (per arc, of 1) a projected refinement may keep."""


PIECE = 0.01
"""s: the longest interval of the structured transcription."""

BLIP_INTERVALS = 1.5
"""Grid intervals: a bang arc shorter than this beside a singular arc may be spurious."""

INSERTION_TOLERANCE = 1e-6
"""How far below 0 a dropped arc's insertion derivative ∂T/∂τ may be (s/s)."""

REST_TOLERANCE = 1e-6
"""rad/s per rad: the largest |∇γ1| a refined rest may have at its entry."""


@dataclass(frozen=True)
class Refined:
    durations: NDArray
    kinds: tuple[tuple[str, str], ...]
    status: str
    terminal_multipliers: NDArray
    entry_multipliers: NDArray
    solve_time: float
    singular: str  # "law" or "piecewise"
    controls: tuple[NDArray | None, ...]  # per arc, "piecewise": (pieces, free joints) rates
    # Per arc, -∂L/∂τ at the answer (IPOPT's multipliers of the duration bounds; law only)
    duration_multipliers: NDArray | None = None
    # Per entry condition, the power k of P0 and u it scales with (see single_shooting)
    entry_powers: tuple[int, ...] = ()


@serialized
def refine(body: Body, x0, target, structure, *, u_max: float, momentum: float,
           held: tuple[int, ...] = (), max_iterations: int | None = None) -> Refined:
    """Switching-time optimisation over the exact piecewise dynamics (see the module docstring).

    Single shooting over the arcs: the variables are the arcs' durations; on
    bang arcs the joint angles are linear and θ is the Gauss–Legendre rule of
    the two-switch planner, on singular arcs RK4 follows the singular-arc law
    from an entry on its curve; a rest holds ψ at a stationary point of γ1,
    where θ turns at γ1(ψ).

    Parameters
    ----------
    structure : list of ((str, str), float)
        Arcs' kinds and initial durations (s), as from :func:`detect_structure`.
    held : tuple of int
        Arcs held at zero length (their ``duration_multipliers`` are then
        −∂L/∂τ of inserting them). An answer with such arcs is never
        projected (:func:`_projected` moves every duration).
    max_iterations : int, optional
        IPOPT's iterations before its last iterate is projected (default
        :data:`MAX_ITERATIONS`).

    Raises
    ------
    OptimizationError
        IPOPT did not converge (with its status).
    """
    ca = casadi_module()
    kinds = tuple(kind for kind, _ in structure)
    durations, equalities, rates, end_rates, drift_gradients, entry_powers, angles = (
        single_shooting(body, x0, target, structure, u_max=u_max, momentum=momentum))
    # With joint ranges, the angles at every arc's end (and singular step) are kept in them.
    ranged = [j for j, (low, high) in enumerate(body.joint_ranges)
              if math.isfinite(low) or math.isfinite(high)]
    in_range = ca.vertcat(*[angles[j, :].T for j in ranged])
    range_lower = np.concatenate([np.full(angles.shape[1], body.joint_ranges[j][0])
                                  for j in ranged] or [np.zeros(0)])
    range_upper = np.concatenate([np.full(angles.shape[1], body.joint_ranges[j][1])
                                  for j in ranged] or [np.zeros(0)])
    n_equal = equalities.numel()
    if len(kinds) - len(held) < n_equal:
        raise OptimizationError(f"the structure {structure_text(kinds)} has "
                                f"{len(kinds) - len(held)} arcs free to change, too few for its "
                                f"{n_equal} end and entry conditions")
    start = time.perf_counter()
    guess = np.array([d for _, d in structure])
    upper = np.full(len(kinds), np.inf)
    upper[list(held)] = guess[list(held)] = 0.0
    # The singular laws' rates usually stay well inside ±u_max: solve without
    # those bounds (fewer constraints, faster convergence) and impose them
    # only if the answer breaks them. If the start already breaks them, the
    # unbounded answer most likely does too: then the rates at each singular
    # arc's ends are bounded from the start, and every step's rates only if
    # the answer breaks the bound inside an arc.
    rates_at = ca.Function("rates", [durations], [rates])
    passes: tuple[str, ...] = ("free", "all") if rates.numel() else ("free",)
    if rates.numel() and not _within(np.asarray(rates_at(guess)).ravel(), u_max):
        passes = ("ends", "all")
    for bounds in passes:
        rate_rows = {"free": ca.MX(0, 1), "ends": end_rates, "all": rates}[bounds]
        constraints = ca.vertcat(equalities, rate_rows, in_range)
        n_rate = rate_rows.numel()
        solver = ca.nlpsol("refinement", "ipopt",
                           {"x": durations, "f": ca.sum1(durations), "g": constraints},
                           {"print_time": False,
                            "ipopt": {"print_level": 0, "sb": "yes",
                                      "max_iter": max_iterations or MAX_ITERATIONS, "tol": 1e-13,
                                      "constr_viol_tol": 1e-13,
                                      "acceptable_iter": ACCEPTABLE_ITERATIONS,
                                      "hessian_approximation": "limited-memory",
                                      "limited_memory_max_history": HISTORY,
                                      "limited_memory_aug_solver": "extended"}})
        solution = solve_quietly(
            solver, x0=guess, lbx=0.0, ubx=upper,
            lbg=np.concatenate([np.zeros(n_equal), np.full(n_rate, -u_max), range_lower]),
            ubg=np.concatenate([np.zeros(n_equal), np.full(n_rate, u_max), range_upper]))
        status = solver.stats()["return_status"]
        found = np.asarray(solution["x"]).ravel()
        multipliers = np.asarray(solution["lam_g"]).ravel()[:n_equal]
        bound_multipliers = np.asarray(solution["lam_x"]).ravel()
        if status not in ("Solve_Succeeded", "Solved_To_Acceptable_Level"):
            # A stalled solve is projected; if that fails too (the iterate is
            # far from the constraints, or the projection breaks the rate
            # bound), the structure is most likely wrong and the caller's
            # structured transcription takes over (a bounded retry would
            # find the same answer, more slowly).
            why = ""
            projected = None
            if status == "Maximum_Iterations_Exceeded" and not held:
                ends = ca.Function("ends", [durations],
                                   [equalities, ca.jacobian(equalities, durations), rates])
                projected, why = _projected(ends, found, u_max)
            if projected is None:
                raise OptimizationError(f"the switching-time refinement (singular-arc law) did "
                                        f"not converge: IPOPT status {status!r} for the "
                                        f"structure {structure_text(kinds)}{why}")
            found, multipliers = projected
            bound_multipliers = None
            status = (f"{status} (limited-memory IPOPT); Gauss-Newton onto the end conditions, "
                      f"Newton in their null space")
        if bounds == "all" or not rates.numel() or _within(np.asarray(rates_at(found)).ravel(),
                                                           u_max):
            break
        # After the unbounded pass, the bounded one starts again from the
        # grid's durations, whose rates kept the bound (that is why it came
        # first): the unbounded answer may have run far along a direction the
        # bound forbids (an arc shrunk to nothing, the rates well past u_max),
        # from where the bounded pass needs several times the iterations it
        # needs from the grid. After the pass with the ends' bounds, its answer
        # is the better start.
        if bounds == "ends":
            guess = found
    _check_rests(durations, drift_gradients, found, kinds)
    rows = terminal_rows(kinds)
    terminal = np.zeros(3)
    terminal[rows] = multipliers[:len(rows)]
    return Refined(durations=found, kinds=kinds, status=status,
                    terminal_multipliers=terminal, entry_multipliers=multipliers[len(rows):],
                    solve_time=time.perf_counter() - start, singular="law",
                    controls=(None,) * len(kinds), duration_multipliers=bound_multipliers,
                    entry_powers=entry_powers)


def _check_rests(durations, drift_gradients, found: NDArray, kinds) -> None:
    """OptimizationError unless ∇γ1 vanishes (to :data:`REST_TOLERANCE`) where each rest starts.

    A rest entered along a singular curve has only ∇γ1 · ψ̇ = 0 imposed (see
    :func:`~.shooting.single_shooting`); it is a rest of the optimal control only where
    ∇γ1 = 0 (on it σ̇ = −λ3 ∇γ1). ``drift_gradients`` (MX of ``durations``)
    from :func:`~.shooting.single_shooting`, evaluated at ``found``.
    """
    if not drift_gradients.numel():
        return
    ca = casadi_module()
    gradient = np.asarray(ca.Function("drift", [durations], [drift_gradients])(found))
    if not np.max(np.abs(gradient)) <= REST_TOLERANCE:  # NaN too
        raise OptimizationError(
            f"the switching-time refinement (singular-arc law) put a rest where γ1 is not "
            f"stationary (|∇γ1| = {np.max(np.abs(gradient)):.1e} > {REST_TOLERANCE:.0e}) for "
            f"the structure {structure_text(kinds)}")


def blips(structure, interval: float) -> list[int]:
    """The indices of a structure's blips: short bang arcs a grid may have made up.

    A grid blurs a joint's direct entry into (or exit from) its singular arc
    at an instant between its nodes into a bang arc of an interval or so,
    the other way round from the next arc: + → − → S where the motion goes
    + → S. A blip is therefore a bang arc shorter than
    :data:`BLIP_INTERVALS` grid intervals (``interval``, s) beside a singular
    arc of one joint, across which only that joint changes: its kind on both
    sides, differently. A short arc between switches of two different joints
    (joint 1 switches, then joint 2 enters its singular arc) is not one: its
    length is set by two switching functions of their own, as in any
    chattering structure. Such an arc is wanted (held at zero, its insertion
    derivative is negative and T longer, or the refinement does not converge)
    or cannot be dropped (too few arcs left for the end conditions). A bang
    arc beside a rest is never a blip (both joints change across it), and
    neither are two short arcs side by side (S → + → − → S): held at zero
    together they would leave two arcs of one kind in a row, the second's
    entry condition a repeat of the first's, and their multipliers would mean
    nothing.
    """
    kinds = [kind for kind, _ in structure]
    found = []
    for i in range(1, len(kinds) - 1):
        before, arc, after = kinds[i - 1], kinds[i], kinds[i + 1]
        changed = [j for j in (0, 1) if before[j] != arc[j] or after[j] != arc[j]]
        if (all(k in "+-" for k in arc) and structure[i][1] < BLIP_INTERVALS * interval
                and len(changed) == 1 and before[changed[0]] != after[changed[0]]
                and "S" in (before[changed[0]], after[changed[0]])):
            found.append(i)
    return [i for i in found if i - 1 not in found and i + 1 not in found]


@serialized
def refine_without_blips(body: Body, x0, target, structure, interval: float, *,
                         u_max: float, momentum: float) -> Refined | None:
    """The refinement of a structure without its blips, if none of them is wanted.

    Kept in the structure, a blip (see :func:`blips`) shrinks to (nearly)
    nothing along a nearly flat direction of T: the reduced Hessian's least
    eigenvalue lies along it, and the refinement creeps for many iterations,
    or stops at its limit and falls back on the piecewise refinement.
    Without the blips the same motion takes a fraction of the iterations
    (benchmarks/README.md).

    The whole structure is refined with its blips held at zero length (the
    structure without them, in effect), and the answer kept only if it is a
    Karush–Kuhn–Tucker point of the whole structure with the blips' bounds
    active: with ν the multipliers of the end and entry conditions, each
    blip's derivative ``∂L/∂τ = 1 + J_τᵀ ν`` (IPOPT's multiplier of its held
    bound, negated) must be >= −:data:`INSERTION_TOLERANCE` (a blip of
    length ε would shorten T by no more than that times ε).

    Returns
    -------
    Refined or None
        None if the structure has no blip, or if a blip is wanted; otherwise
        the refinement of the structure without them (its status says so).

    Raises
    ------
    OptimizationError
        The refinement without the blips did not converge.
    """
    kinds = [kind for kind, _ in structure]
    held = tuple(blips(structure, interval))
    if not held:
        return None
    # Held at zero length, the answer is the refinement without them, and
    # IPOPT's multiplier of a blip's bound is −∂L/∂τ = −(1 + J_τᵀν) of inserting it.
    refined = refine(body, x0, target, structure, u_max=u_max, momentum=momentum, held=held)
    derivatives = -refined.duration_multipliers[list(held)]
    if not np.all(derivatives >= -INSERTION_TOLERANCE):  # NaN too
        return None
    named = ", ".join(f"{structure_text([kinds[i]])} (arc {i + 1})" for i in held)
    plural = "s" if len(held) > 1 else ""
    return dataclasses.replace(
        refined, status=f"{refined.status}; without the blip{plural} {named} beside a singular "
        f"arc, insertion derivative{plural} {', '.join(f'{d:.1e}' for d in derivatives)}")


def _within(rates: NDArray, u_max: float) -> bool:
    """Whether the singular laws' rates (all substeps) keep within ±u_max."""
    return not rates.size or float(np.max(np.abs(rates))) <= u_max * (1 + 1e-12)


def _projected(ends, durations: NDArray, u_max: float):
    """The durations moved onto the end and entry conditions and polished.

    For a refinement whose limited-memory IPOPT stalls short of its dual
    tolerance. ``ends(d) -> (values, Jacobian, singular rates)`` of the
    equality constraints. Gauss–Newton steps of least norm put the durations
    on the constraints (to :data:`PROJECTION_TOLERANCE`); then Newton steps in
    the constraints' null space, with the reduced Hessian of the Lagrangian by
    differences of its exact gradient, drive the reduced gradient of T to
    zero, each step halved until, projected again, it keeps the durations
    non-negative and does not lengthen T. Kept only if the reduced gradient
    ``max |1 + Jᵀν|`` ends below :data:`STATIONARITY_TOLERANCE`, with the
    singular rates within ±u_max. The multipliers solve 1 + Jᵀν = 0 by least
    squares (no active bound).

    Returns
    -------
    ((durations, multipliers) or None, str)
        The answer, or None and the reason (for the error message).
    """
    d = _onto(ends, durations)
    if d is None:
        return None, ": its last iterate cannot be projected onto the end conditions"
    at_d = _reduced_gradient(ends, d)
    for _ in range(6):
        gradient, multipliers, jacobian, _ = at_d
        from scipy.linalg import null_space  # noqa: PLC0415  (imported when used)

        basis = null_space(jacobian)
        if not basis.size or np.max(np.abs(gradient)) <= 1e-13:
            break
        h = 1e-7
        columns = []
        for z in basis.T:
            _, shifted, _ = _finite(ends(d + h * z))
            columns.append(basis.T @ (shifted.T - jacobian.T) @ multipliers / h)
        reduced = np.array(columns).T
        reduced = 0.5 * (reduced + reduced.T)
        try:
            step = -basis @ np.linalg.solve(reduced, basis.T @ gradient)
        except np.linalg.LinAlgError:
            break
        for _ in range(8):  # halve the step until it is admissible
            moved = _onto(ends, d + step)
            if moved is not None and np.all(moved >= 0.0) and moved.sum() <= d.sum():
                break
            step = 0.5 * step
        else:
            break
        d = moved
        at_d = _reduced_gradient(ends, d)
    gradient, multipliers, _, rates = at_d
    if np.any(d < 0.0):
        return None, ": its projection has a negative duration"
    if not _within(rates.ravel(), u_max):
        return None, ": its projection breaks the rate bound of a singular arc"
    if np.max(np.abs(gradient)) > STATIONARITY_TOLERANCE:
        return None, (f": its projection is not stationary (reduced gradient "
                      f"{np.max(np.abs(gradient)):.1e})")
    return (d, multipliers), ""


def _reduced_gradient(ends, d: NDArray):
    """(1 + Jᵀν, ν, J, singular rates) at ``d``, with ν the least-squares multipliers."""
    _, jacobian, rates = _finite(ends(d))
    multipliers = _multipliers(jacobian)
    return 1.0 + jacobian.T @ multipliers, multipliers, jacobian, rates


def _multipliers(jacobian: NDArray) -> NDArray:
    """ν of the stationarity of T = Σ durations, 1 + Jᵀν = 0, by least squares (no bound active)."""
    return np.linalg.lstsq(jacobian.T, -np.ones(jacobian.shape[1]), rcond=None)[0]


def _finite(outputs):
    """``ends``'s outputs as arrays; OptimizationError if any is not finite."""
    arrays = tuple(np.asarray(v).copy() for v in outputs)
    if not all(np.all(np.isfinite(a)) for a in arrays):
        raise OptimizationError("the switching-time refinement's end conditions are not "
                                "finite at its last iterate")
    return arrays


def _onto(ends, durations: NDArray):
    """Gauss–Newton steps of least norm onto ``ends(d)[0] = 0``, or None if they stall."""
    d, best = durations.copy(), None
    for _ in range(8):
        values, jacobian, _ = _finite(ends(d))
        miss = float(np.max(np.abs(values)))
        if best is not None and miss >= best[0]:
            break  # no longer converging (a vanishing arc makes the Jacobian singular)
        best = (miss, d)
        if miss <= PROJECTION_TOLERANCE:
            break
        d = d + np.linalg.lstsq(jacobian, -values.ravel(), rcond=None)[0]
    return best[1] if best[0] <= PROJECTION_TOLERANCE else None


@serialized
def refine_piecewise(body: Body, x0, target, structure, transcription: Transcription, *,
                     u_max: float, momentum: float) -> Refined:
    """The structure as a transcription with free arc durations (the robust fallback).

    Each arc of the structure gets its own equal intervals (at most
    :data:`PIECE` long), whose lengths follow the arc's free duration: the
    switching times are exact, the bang joints are fixed at ±u_max, and a
    singular joint takes a free constant rate on each of its arc's intervals.
    Started from ``transcription``.
    """
    ca = casadi_module()
    model = symbolic_model(body, float(momentum))
    kinds = tuple(kind for kind, _ in structure)
    counts = [max(2, math.ceil(duration / PIECE)) for _, duration in structure]
    N, K, substeps = sum(counts), len(kinds), 2
    owner = np.repeat(np.arange(K), counts)
    x = ca.SX.sym("x", 3)
    u = ca.SX.sym("u", 2)
    h = ca.SX.sym("h")
    step = ca.Function("step", [x, u, h], [rk4(lambda point: model.rhs(point, u), x, h, substeps)])
    X = ca.MX.sym("X", 3, N + 1)
    U = ca.MX.sym("U", 2, N)
    durations = ca.MX.sym("durations", K)
    following = step.map(N)(X[:, :-1], U, interval_steps(durations, counts, substeps))
    constraints = ca.vertcat(X[:, 0] - ca.DM(np.asarray(x0, float)),
                             ca.vec(X[:, 1:] - following),
                             X[:, -1] - ca.DM(np.asarray(target, float)))
    solver = ca.nlpsol("structured", "ipopt",
                       {"x": ca.veccat(X, U, durations), "f": ca.sum1(durations),
                        "g": constraints},
                       {"print_time": False,
                        "ipopt": {"print_level": 0, "sb": "yes", "max_iter": 3000,
                                  "tol": 1e-12,
                                  # the answer's joints keep to their ranges, not 1e-8 beyond
                                  "bound_relax_factor": 1e-12 if body.limited else 1e-8}})
    lower_u, upper_u = np.full((2, N), -u_max), np.full((2, N), u_max)
    for i, k in enumerate(owner):
        for j in (0, 1):
            rate = fixed_rate(kinds[k][j], u_max)
            if rate is not None:
                lower_u[j, i] = upper_u[j, i] = rate
    times = np.concatenate([[0.0], np.cumsum([d / n for (_, d), n in zip(structure, counts)
                                              for _ in range(n)])])
    grid = np.linspace(0.0, transcription.T, transcription.intervals + 1)
    X0 = np.array([np.interp(times, grid, transcription.x[:, i]) for i in range(3)])
    middle = 0.5 * (times[:-1] + times[1:])
    U0 = transcription.u[np.minimum((middle / transcription.T * transcription.intervals)
                                    .astype(int), transcription.intervals - 1)].T
    U0 = np.clip(U0, lower_u, upper_u)
    w0 = np.concatenate([X0.ravel(order="F"), U0.ravel(order="F"), [d for _, d in structure]])
    n_x = 3 * (N + 1)
    # The joints' angles at the nodes within their ranges (linear between them;
    # the transcription's, interpolated, start there).
    lower_x, upper_x = np.full((3, N + 1), -np.inf), np.full((3, N + 1), np.inf)
    for j, (low, high) in enumerate(body.joint_ranges):
        lower_x[j], upper_x[j] = low, high
    lower = np.concatenate([lower_x.ravel(order="F"), lower_u.ravel(order="F"), np.zeros(K)])
    upper = np.concatenate([upper_x.ravel(order="F"), upper_u.ravel(order="F"),
                            np.full(K, np.inf)])
    start = time.perf_counter()
    solution = solve_quietly(solver, x0=w0, lbx=lower, ubx=upper, lbg=0.0, ubg=0.0)
    elapsed = time.perf_counter() - start
    status = solver.stats()["return_status"]
    if status not in ("Solve_Succeeded", "Solved_To_Acceptable_Level"):
        raise OptimizationError(f"the structured transcription did not converge: IPOPT status "
                                f"{status!r} for the structure {structure_text(kinds)}")
    w = np.asarray(solution["x"]).ravel()
    U_opt = w[n_x:n_x + 2 * N].reshape(N, 2)
    controls, first = [], 0
    for k, n in enumerate(counts):
        free = free_joints(kinds[k])
        controls.append(U_opt[first:first + n][:, free] if free else None)
        first += n
    multipliers = np.asarray(solution["lam_g"]).ravel()
    return Refined(durations=w[-K:], kinds=kinds, status=status,
                    terminal_multipliers=multipliers[-3:], entry_multipliers=np.zeros(0),
                    solve_time=elapsed, singular="piecewise", controls=tuple(controls))


def interval_steps(durations, counts, substeps: int):
    """The RK4 step of each interval of the structured transcription, shape (1, N).

    ``durations`` (K,) CasADi symbols; arc k has ``counts[k]`` equal intervals
    of ``substeps`` steps each. Each step depends on its own arc's duration
    only (an index, not a product with a K x N matrix, which would couple every
    interval to every duration: a dense Jacobian and Hessian, and minutes of
    IPOPT for a structure of a hundred arcs).
    """
    ca = casadi_module()
    owner = np.repeat(np.arange(len(counts)), counts)
    each = ca.reshape(durations[owner.tolist()], 1, owner.size)  # (1, N) even for one arc
    return each * ca.DM(1.0 / (np.asarray(counts)[owner] * substeps)).T


__dir__ = public_dir(__all__)
