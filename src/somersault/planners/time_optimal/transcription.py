"""Planners layer, time-optimal step 1: direct transcription (CasADi, fatrop, IPOPT).

Direct multiple shooting of eq. (3) with RK4 (:func:`~somersault.planners.casadi_model.rk4`)
on N equal control intervals, posed to exploit its stage structure. Grids of
up to :data:`SHARED_STEPS` RK4 steps are solved by fatrop (a
structure-exploiting interior-point solver), the variables ordered stage by
stage, (x_k, T, u_k) for k = 0..N−1, then (x_N, T), with T repeated on every
stage and held equal by the dynamics, so that the Lagrangian's Hessian is
block diagonal; any run fatrop does not solve is run again by IPOPT. Finer
grids (and those reruns) are solved by IPOPT on the variables (X, U, T) with
exact derivatives assembled from one interval's Jacobian and Hessian (CasADi
functions mapped over the intervals): the iterates of CasADi's automatic
derivatives of the whole NLP, with less work per iteration and a shorter
build.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections import Counter
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from ..._namespace import public_dir
from ...body import Body
from ...dynamics import momentum_map_coefficients
from ...errors import InvalidInputError, OptimizationError, UnreachableTargetError
from ..casadi_model import casadi_module, rk4, serialized, solve_quietly, state_rate

__all__ = ["Transcription", "TranscriptionError", "transcribe"]


@dataclass(frozen=True)
class Transcription:
    """A direct transcription's answer.

    Attributes
    ----------
    intervals : int
        N, the number of equal control intervals.
    T : float
        Its minimum time (s).
    u : ndarray, shape (N, 2)
        Control on each interval (rad/s).
    x : ndarray, shape (N + 1, 3)
        States at the interval boundaries (rad).
    status : str
        The solver's return status of the best run: IPOPT's, ``"fatrop: Solve_Succeeded"``,
        or ``"fatrop: <its status>, then IPOPT: <IPOPT's>"`` for a run IPOPT repeated.
    guess : str
        Name of the initial guess that gave the best run.
    runs : tuple of (str, float, str)
        (guess, T, status) of every run.
    solve_time : float
        Seconds, all runs together.
    others : tuple of Transcription
        The other converged runs' answers (each with no ``others``), fastest first.
    """

    intervals: int
    T: float
    u: NDArray = field(repr=False)
    x: NDArray = field(repr=False)
    status: str
    guess: str
    runs: tuple[tuple[str, float, str], ...]
    solve_time: float
    others: tuple = field(default=(), repr=False, compare=False)


SHARED_STEPS = 64
"""RK4 steps (intervals × substeps) up to which one transcription NLP serves every body.

Such a grid (the basin search's) takes the body's γ coefficients as
parameters and is expanded into scalar expressions (SX), built once per
process and solved by fatrop. On finer grids the coefficients are numbers
built into each body's NLP: symbolic, they make an IPOPT iteration dearer,
and expanding a fine grid takes long (benchmarks/README.md)."""

_CONVERGED = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


def _rk4_interval(ca, state, u, h, gamma_q, substeps: int):
    """The state after ``substeps`` RK4 steps of length ``h`` of eq. (3) under rates ``u``."""
    return rk4(lambda point: state_rate(ca, point, u, gamma_q), state, h, substeps)


def _gap_constraints(ca, X, following, p):
    """g of the (X, U, T) layout: start (3), each interval's gap (3), end (3)."""
    return ca.vertcat(X[:, 0] - p[:3], ca.vec(X[:, 1:] - following), X[:, -1] - p[3:6])


def _ipopt_options(tolerance: float) -> dict:
    return {"print_level": 0, "sb": "yes", "max_iter": 3000, "tol": tolerance}


def _stage(ca, intervals: int, substeps: int, gamma_q):
    """One interval of fatrop's stage layout: z = (x, T, u) -> (x', T) (SX)."""
    z = ca.SX.sym("z", 6)
    h = z[3] / (intervals * substeps)
    return z, ca.vertcat(_rk4_interval(ca, z[:3], z[4:], h, gamma_q, substeps), z[3])


def _structured_constraints(ca, W, following, p, intervals: int):
    """g of fatrop's layout: start (3), each interval's gap in (x_{k+1}, T_{k+1}) (4), end (3)."""
    stages = ca.reshape(W[:6 * intervals], 6, intervals)
    after = ca.horzcat(stages[:4, 1:], W[6 * intervals:])
    return ca.vertcat(stages[:3, 0] - p[:3], ca.vec(after - following),
                      W[6 * intervals:6 * intervals + 3] - p[3:6])


FATROP_ITERATIONS = 3000
"""fatrop's iteration limit on the basin search's grids (beyond it IPOPT reruns the guess)."""


@lru_cache(maxsize=8)
def _fatrop_solver(intervals: int, substeps: int, tolerance: float, iterations: int,
                   bounded: tuple[bool, bool] = (False, False)):
    """The stage-ordered NLP of a small grid for fatrop, for every body (SX).

    Parameters ``(x0, target, q)`` with the 13 numbers of
    :func:`~somersault.dynamics.momentum_map_coefficients`. ``bounded``
    (which joints have a range) only keys the cache: fatrop's memory, set up
    by a solver's first solve, depends on which variables have finite bounds,
    and one solver serving both kinds of body gave answers that depended on
    what it had solved before (by 1e-8 of T, the basin search's tolerance).
    """
    ca = casadi_module()
    q = ca.SX.sym("q", 13)
    z, following = _stage(ca, intervals, substeps, q)
    # Common subexpressions merged (ca.cse): 26 % fewer instructions, the basin
    # search 15 % faster. (Not on the fine grid: there the merge costs more, in
    # each body's build, than it saves in its iterations.)
    stage = ca.Function("stage", [z, q], [ca.cse(following)])
    W = ca.SX.sym("w", 6 * intervals + 4)
    p = ca.SX.sym("p", 19)
    stages = ca.reshape(W[:6 * intervals], 6, intervals)
    following = ca.horzcat(*[stage(stages[:, k], p[6:]) for k in range(intervals)])
    g = _structured_constraints(ca, W, following, p, intervals)
    return ca.nlpsol("transcription", "fatrop", {"x": W, "f": W[3], "g": g, "p": p},
                     {"print_time": False, "structure_detection": "auto",
                      "equality": [True] * g.numel(),
                      "fatrop": {"print_level": 0, "max_iter": iterations, "tol": tolerance}})


def _block_sparsity(ca, rows, cols, shape):
    """The sparsity of entries (rows, cols) and the order that lists them column-major."""
    rows, cols = np.asarray(rows), np.asarray(cols)
    order = np.lexsort((rows, cols))
    return ca.Sparsity.triplet(shape[0], shape[1], rows[order].tolist(),
                               cols[order].tolist()), order.tolist()


@lru_cache(maxsize=16)
def _stagewise_solver(intervals: int, substeps: int, tolerance: float,
                      coefficients: tuple[float, ...]):
    """The NLP on (X, U, T) for IPOPT, exact derivatives from one interval's.

    The NLP of the textbook transcription (states, controls and one T), so
    IPOPT takes the steps it takes with CasADi's automatic derivatives of
    the whole NLP (to rounding). The Jacobian of the constraints
    and the Hessian of the Lagrangian (the objective T is linear and the gap
    x_{k+1} − F(x_k, u_k, T) is nonlinear in (x_k, u_k, T) alone) are the
    interval's Jacobian of F and Hessian of −μ_kᵀF, mapped over the intervals
    and put in place by one fixed permutation of their nonzeros (the
    Hessian's T-T entry summed). Parameters ``(x0, target, q12)``.
    """
    ca = casadi_module()
    N = intervals
    q12 = ca.SX.sym("q12")
    x, u, T, mu = ca.SX.sym("x", 3), ca.SX.sym("u", 2), ca.SX.sym("T"), ca.SX.sym("mu", 3)
    z = ca.vertcat(x, u, T)
    following = _rk4_interval(ca, x, u, T / (N * substeps),
                              ca.vertcat(ca.DM(coefficients), q12), substeps)
    jacobian = ca.jacobian(following, z)
    hessian = ca.triu(ca.hessian(-ca.dot(mu, following), z)[0])
    h_rows, h_cols = np.array(hessian.sparsity().row()), np.array(hessian.sparsity().get_col())
    corner = (h_rows == 5) & (h_cols == 5)  # T-T: every interval adds to one entry
    h_nz = ca.vertcat(*hessian.nonzeros())
    stage = ca.Function("stage", [x, u, T, q12], [following])
    stage_jacobian = ca.Function("stage_jacobian", [x, u, T, q12],
                                 [following, ca.vertcat(*jacobian.nonzeros())])
    stage_hessian = ca.Function("stage_hessian", [x, u, T, mu, q12], [
        h_nz[np.flatnonzero(~corner).tolist()], ca.sum1(h_nz[np.flatnonzero(corner).tolist()])])

    n_x = 3 * (N + 1)
    n_w, n_g = n_x + 2 * N + 1, n_x + 3
    W, p = ca.MX.sym("w", n_w), ca.MX.sym("p", 7)
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", n_g)
    X, U = ca.reshape(W[:n_x], 3, N + 1), ca.reshape(W[n_x:-1], 2, N)
    arguments = (X[:, :-1], U, ca.repmat(W[-1], 1, N))
    drift = ca.repmat(p[6], 1, N)

    # Global index of each of an interval's (x, u, T), interval k in row k.
    k = np.arange(N)[:, None]
    index = np.hstack([3 * k + np.arange(3), n_x + 2 * k + np.arange(2), np.full((N, 1), n_w - 1)])
    j_rows, j_cols = np.array(jacobian.sparsity().row()), np.array(jacobian.sparsity().get_col())
    rows = np.concatenate([np.arange(3), (3 + 3 * k + j_rows).ravel(),
                           (3 + 3 * k + np.arange(3)).ravel(), n_x + np.arange(3)])
    cols = np.concatenate([np.arange(3), index[:, j_cols].ravel(),
                           (3 * (k + 1) + np.arange(3)).ravel(), 3 * N + np.arange(3)])
    J_sparsity, J_order = _block_sparsity(ca, rows, cols, (n_g, n_w))
    following, J_stage = stage_jacobian.map(N)(*arguments, drift)
    J_values = ca.vertcat(ca.DM.ones(3), -ca.vec(J_stage), ca.DM.ones(3 * N + 3))
    jac_g = ca.Function("jac_g", [W, p], [_gap_constraints(ca, X, following, p),
                                         ca.sparsity_cast(J_values[J_order], J_sparsity)],
                        ["x", "p"], ["g", "jac_g_x"])
    rows = np.concatenate([index[:, h_rows[~corner]].ravel(), [n_w - 1]])
    cols = np.concatenate([index[:, h_cols[~corner]].ravel(), [n_w - 1]])
    H_sparsity, H_order = _block_sparsity(ca, rows, cols, (n_w, n_w))
    H_stage, H_corner = stage_hessian.map(N)(*arguments, ca.reshape(lam_g[3:3 + 3 * N], 3, N),
                                            drift)
    H_values = ca.vertcat(ca.vec(H_stage), ca.sum2(H_corner))
    hess_lag = ca.Function("hess_lag", [W, p, lam_f, lam_g],
                           [ca.sparsity_cast(H_values[H_order], H_sparsity)],
                           ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
    g = _gap_constraints(ca, X, stage.map(N)(*arguments, drift), p)
    return ca.nlpsol("transcription", "ipopt", {"x": W, "f": W[-1], "g": g, "p": p},
                     {"print_time": False, "calc_lam_p": False, "jac_g": jac_g,
                      "hess_lag": hess_lag, "ipopt": _ipopt_options(tolerance)})


def _structured_point(U, X, T):
    """(U (2, N), X (3, N+1), T) in fatrop's stage layout."""
    N = U.shape[1]
    stages = np.vstack([X[:, :N], np.full((1, N), T), U])
    return np.concatenate([stages.ravel(order="F"), X[:, N], [T]])


def _structured_bounds(intervals: int, u_max: float, ranges=((-np.inf, np.inf),) * 2):
    """Bounds in fatrop's layout: |u| <= u_max on every stage, T_0 >= 1e-9, ψ in ``ranges``."""
    n = 6 * intervals + 4
    lower, upper = np.full(n, -np.inf), np.full(n, np.inf)
    for j in (4, 5):
        lower[j:6 * intervals:6], upper[j:6 * intervals:6] = -u_max, u_max
    for j, (low, high) in enumerate(ranges):  # the stages' states, then the last one
        lower[j:6 * intervals:6], upper[j:6 * intervals:6] = low, high
        lower[6 * intervals + j], upper[6 * intervals + j] = low, high
    lower[3] = 1e-9
    return lower, upper


def _bounds(intervals: int, u_max: float, ranges=((-np.inf, np.inf),) * 2):
    """Bounds on (X, U, T): |u| <= u_max, T >= 1e-9, the joint angles at every node in ``ranges``.

    The joints' rates are constant on each interval, so their angles are
    linear there: bounded at the nodes, they keep the ranges throughout.
    """
    n_x = 3 * (intervals + 1)
    lower, upper = np.full(n_x + 2 * intervals + 1, -np.inf), np.full(n_x + 2 * intervals + 1,
                                                                       np.inf)
    for j, (low, high) in enumerate(ranges):
        lower[j:n_x:3], upper[j:n_x:3] = low, high
    lower[n_x:-1] = -u_max
    upper[n_x:-1] = u_max
    lower[-1] = 1e-9
    return lower, upper


def _initial_guesses(body: Body, x0, target, u_max: float, momentum: float, intervals: int,
                     seed: int = 0):
    """(name, U (2, N), X (3, N+1), T) initial guesses for the transcription."""
    from ..bang_bang import plan_bang_bang  # noqa: PLC0415  (a sibling method)

    x0, target = np.asarray(x0, float), np.asarray(target, float)
    line = np.linspace(x0, target, intervals + 1).T
    guesses = []
    T_guess = 1.0 + np.max(np.abs(target[:2] - x0[:2])) / u_max
    if momentum != 0.0:
        try:
            two_switch = plan_bang_bang(body, tuple(x0), tuple(target), u_max=u_max,
                                        momentum=momentum)
        except UnreachableTargetError:
            two_switch = None
        if two_switch is not None and two_switch.T > 0:
            t = np.linspace(0.0, two_switch.T, intervals + 1)
            middle = 0.5 * (t[:-1] + t[1:])
            guesses.append(("two-switch plan", two_switch.u(middle).T, two_switch.x(t).T,
                            two_switch.T))
            T_guess = two_switch.T
    half = intervals // 2
    for s1 in (1.0, -1.0):
        for s2 in (1.0, -1.0):
            U = np.empty((2, intervals))
            U[0, :half], U[0, half:] = s1 * u_max, -s1 * u_max
            U[1, :half], U[1, half:] = s2 * u_max, -s2 * u_max
            guesses.append((f"two arcs ({'+' if s1 > 0 else '-'}{'-' if s1 > 0 else '+'}, "
                            f"{'+' if s2 > 0 else '-'}{'-' if s2 > 0 else '+'})", U, line, T_guess))
    rng = np.random.default_rng(seed)
    for index in range(2):
        guesses.append((f"random {index}", rng.uniform(-u_max, u_max, (2, intervals)), line,
                        T_guess * rng.uniform(0.8, 1.2)))
    return guesses


def _bang_guesses(x0, target, u_max: float, T: float, intervals: int, count: int,
                  seed: int):
    """``count`` seeded random bang-bang starts (name, U (2, N), X (3, N+1), T).

    Each joint starts at a random bound and switches at n instants drawn
    uniformly over the motion, n from 1 to one per radian of its travel at
    the bound (u_max·T): the joint cycles of a long motion, in every number
    and phase, which starts of two arcs or of random rates per interval do
    not have (these settle into the nearest basin of few cycles).
    """
    x0, target = np.asarray(x0, float), np.asarray(target, float)
    line = np.linspace(x0, target, intervals + 1).T
    middle = (np.arange(intervals) + 0.5) / intervals
    most = max(1, math.ceil(u_max * T))
    rng = np.random.default_rng([seed, intervals])
    guesses = []
    for index in range(count):
        U = np.empty((2, intervals))
        for joint in (0, 1):
            switches = np.sort(rng.uniform(0.0, 1.0, rng.integers(1, most + 1)))
            U[joint] = rng.choice((-u_max, u_max)) * (-1.0) ** np.searchsorted(switches, middle)
        guesses.append((f"bang-bang {index}", U, line, T * rng.uniform(0.95, 1.05)))
    return guesses


def _resampled(transcription: Transcription, intervals: int):
    """A transcription's answer on a finer grid, as an initial guess (name, U, X, T)."""
    coarse = transcription.intervals
    fine_t = (np.arange(intervals) + 0.5) / intervals
    U = transcription.u[np.minimum((fine_t * coarse).astype(int), coarse - 1)].T
    grid = np.linspace(0.0, 1.0, coarse + 1)
    X = np.array([np.interp(np.linspace(0.0, 1.0, intervals + 1), grid, transcription.x[:, i])
                  for i in range(3)])
    return (f"{transcription.guess}, refined from N = {coarse}", U, X, transcription.T)


def _ipopt_run(solver, U, X, T, parameters, bounds, intervals: int):
    """(status, T, u (N, 2), x (N+1, 3)) of IPOPT on the (X, U, T) layout from (U, X, T)."""
    n_x = 3 * (intervals + 1)
    w0 = np.concatenate([X.ravel(order="F"), U.ravel(order="F"), [T]])
    w = _solve(solver, w0, *bounds, parameters)
    return (solver.stats()["return_status"], float(w[-1]),
            w[n_x:n_x + 2 * intervals].reshape(intervals, 2), w[:n_x].reshape(intervals + 1, 3))


def _best_run(candidates, run, intervals: int) -> Transcription:
    """The fastest converged of ``run(U, X, T)`` over the (name, U, X, T) ``candidates``."""
    runs, converged = [], []
    start = time.perf_counter()
    for name, U, X, T in candidates:
        status, T_run, u, x = run(U, X, T)
        runs.append((name, float(T_run), status))
        if status.endswith(_CONVERGED):
            converged.append((float(T_run), len(runs), name, status, u, x))
    elapsed = time.perf_counter() - start
    if not converged:
        raise TranscriptionError(tuple(runs), intervals)
    answers = [Transcription(intervals=intervals, T=T_run, u=u, x=x, status=status, guess=name,
                             runs=tuple(runs), solve_time=elapsed)
               for T_run, _, name, status, u, x in sorted(converged, key=lambda c: c[:2])]
    return dataclasses.replace(answers[0], others=tuple(answers[1:]))


def _candidates(body: Body, x0, target, u_max: float, momentum: float, intervals: int,
                guesses: int | None, seed: int, warm_start, bang_starts: int = 0,
                duration: float | None = None):
    """The (name, U, X, T) starts of :func:`transcribe`."""
    if isinstance(warm_start, Transcription):
        warm_start = (warm_start,)
    if warm_start is not None:
        if not warm_start:
            raise InvalidInputError("warm_start", warm_start,
                                    "must hold at least one Transcription (or be None)")
        candidates = [_resampled(start, intervals) for start in warm_start]
    else:
        candidates = _initial_guesses(body, x0, target, u_max, momentum, intervals, seed)
    if bang_starts:
        T = duration if duration is not None else candidates[0][3]
        candidates += _bang_guesses(x0, target, u_max, T, intervals, bang_starts, seed)
    return candidates if guesses is None else candidates[:guesses]


@serialized
def transcribe(body: Body, x0, target, *, u_max: float, momentum: float, intervals: int = 30,
               substeps: int = 2, guesses: int | None = None, seed: int = 0,
               warm_start: Transcription | tuple[Transcription, ...] | None = None,
               bang_starts: int = 0, duration: float | None = None,
               tolerance: float = 1e-9) -> Transcription:
    """Minimum-time direct transcription from several initial guesses (CasADi; fatrop, IPOPT).

    fatrop on grids of up to :data:`SHARED_STEPS` RK4 steps, IPOPT with
    stage-wise derivatives on finer ones and for the runs fatrop does not
    solve (see the module docstring).

    Parameters
    ----------
    body, x0, target, u_max, momentum
        As for :func:`somersault.plan` (``target`` absolute).
    intervals : int
        N equal control intervals; RK4 with ``substeps`` steps on each.
    guesses : int, optional
        Use only the first ``guesses`` starts (default: all; the seven initial
        guesses, or the warm starts, then the bang-bang starts).
    seed : int
        Seed of the random guesses.
    warm_start : Transcription or tuple of Transcription, optional
        Start from these (coarser) answers, resampled, instead of the initial
        guesses.
    bang_starts : int
        Also start from this many seeded random bang-bang inputs
        (:func:`_bang_guesses`).
    duration : float, optional
        T of the bang-bang starts (s), which sets how often they may switch;
        default that of the first warm start or initial guess.
    tolerance : float
        The solver's convergence tolerance.

    Raises
    ------
    OptimizationError
        No run converged (the message lists each run's status).
    """
    intervals, substeps = int(intervals), int(substeps)
    q = np.array(momentum_map_coefficients(body, momentum))
    candidates = _candidates(body, x0, target, u_max, momentum, intervals, guesses, seed,
                             warm_start, int(bang_starts), duration)
    ends = np.concatenate([np.asarray(x0, float), np.asarray(target, float)])
    ranges = body.joint_ranges
    bounds = _bounds(intervals, float(u_max), ranges)
    fatrop = (_fatrop_solver(intervals, substeps, float(tolerance), FATROP_ITERATIONS,
                             tuple(bool(np.isfinite(r).any()) for r in ranges))
              if intervals * substeps <= SHARED_STEPS else None)
    if fatrop is not None:
        fatrop_lower, fatrop_upper = _structured_bounds(intervals, float(u_max), ranges)

    def stagewise():
        return _stagewise_solver(intervals, substeps, float(tolerance), tuple(q[:12].tolist()))

    if fatrop is None:
        stagewise()  # built before the runs are timed

    def run(U, X, T):
        # An initial guess's joints (a straight line, a plan that ignores the
        # ranges) are put inside the ranges, where the interior-point solvers start.
        X = np.vstack([np.clip(X[:2], *np.array(ranges).T[:, :, None]), X[2:]])
        note = ""
        if fatrop is not None:
            w = _solve(fatrop, _structured_point(U, X, T), fatrop_lower, fatrop_upper,
                       np.concatenate([ends, q]))
            if fatrop.stats()["success"]:
                return ("fatrop: Solve_Succeeded",) + _structured_answer(w, intervals)
            note = f"fatrop: {_fatrop_status(fatrop.stats())}, then IPOPT: "
        # On a small grid built only when fatrop fails (lru_cache keeps it).
        status, *answer = _ipopt_run(stagewise(), U, X, T, np.concatenate([ends, q[12:]]),
                                     bounds, intervals)
        return (note + status, *answer)

    return _best_run(candidates, run, intervals)


class TranscriptionError(OptimizationError):
    """No run of a transcription converged; its message counts each solver status.

    Attributes
    ----------
    runs : tuple of (str, float, str)
        (initial guess, T, status) of each run.
    infeasible : bool
        Every run ended with IPOPT's local infeasibility
        (``Infeasible_Problem_Detected``): no motion of this grid reaches
        the target from any of the initial guesses.
    """

    def __init__(self, runs, intervals: int):
        self.runs = runs
        self.intervals = intervals
        statuses = [status for _, _, status in runs]
        self.infeasible = bool(statuses) and all(status.endswith(_INFEASIBLE)
                                                 for status in statuses)
        counts = Counter(statuses)
        super().__init__(
            f"the transcription on {intervals} intervals did not converge from any initial "
            f"guess ({len(runs)} runs): "
            + "; ".join(f"{status} ({count} of {len(runs)})" for status, count in counts.items()))


_INFEASIBLE = "Infeasible_Problem_Detected"
"""IPOPT's status for a problem it finds locally infeasible."""


_FATROP_STATUS = ("Success", "MaxIterExceeded", "StopAtTinyStep", "StopAtAcceptablePoint",
                  "LocalInfeasibility", "FeasiblePointFound", "DivergingIterates",
                  "ErrorInStepComputation", "InvalidOption", "InternalError")
"""fatrop's return flags, in order (CasADi reports the number)."""


def _fatrop_status(stats) -> str:
    flag = stats.get("return_status")
    if isinstance(flag, (int, np.integer)) and 0 <= flag < len(_FATROP_STATUS):
        return _FATROP_STATUS[flag]
    return f"return flag {flag}"


def _solve(solver, w0, lower, upper, parameters) -> NDArray:
    """The solver's primal answer from ``w0`` (bounds, g = 0, parameters)."""
    solution = solve_quietly(solver, x0=w0, lbx=lower, ubx=upper, lbg=0.0, ubg=0.0,
                             p=parameters)
    return np.asarray(solution["x"]).ravel()


def _structured_answer(w, intervals: int):
    """(T, u (N, 2), x (N+1, 3)) of a point in fatrop's stage layout."""
    stages = w[:6 * intervals].reshape(intervals, 6)
    return (float(w[3]), stages[:, 4:].copy(),
            np.vstack([stages[:, :3], w[6 * intervals:6 * intervals + 3]]))


# -- step 2: the switching structure ------------------------------------------------

__dir__ = public_dir(__all__)
