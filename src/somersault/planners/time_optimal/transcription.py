"""Step 1: direct transcription with CasADi and IPOPT, from several initial guesses."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray

from ...body import Body
from ...errors import OptimizationError, UnreachableTargetError
from ._model import casadi_module, gamma_coefficients, gamma_expression

__all__ = ["Transcription", "transcribe"]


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
        IPOPT's return status of the best run.
    guess : str
        Name of the initial guess that gave the best run.
    runs : tuple of (str, float, str)
        (guess, T, status) of every run.
    solve_time : float
        Seconds, all runs together.
    """

    intervals: int
    T: float
    u: NDArray = field(repr=False)
    x: NDArray = field(repr=False)
    status: str
    guess: str
    runs: tuple[tuple[str, float, str], ...]
    solve_time: float


SHARED_STEPS = 64
"""RK4 steps (intervals × substeps) up to which one transcription NLP serves every body.

Such a grid (the basin search's, a dive's bisection's) takes the body's γ
coefficients as parameters and is expanded into scalar expressions: built
once per process (80 ms for 8 intervals of two steps, 190 ms for 32), it
solves in about 0.75 of the time of a body's own NLP. On finer grids the
coefficients are numbers built into each body's NLP (20–40 ms to build):
symbolic, they make an IPOPT iteration 1.3–1.4 times dearer (120 and 400
intervals), and expanding a grid of 120 intervals takes half a second."""


@lru_cache(maxsize=16)
def _transcription_solver(intervals: int, substeps: int, tolerance: float,
                          coefficients: tuple[float, ...] | None):
    """The transcription NLP, with parameters x0, target and the drift (or all of γ).

    ``coefficients`` are q0..q11 of :func:`~._model.gamma_coefficients` (the
    body), built in; the parameters are then ``(x0, target, q12)`` with
    q12 = m0 P0, since γ1 is linear in P0 (one solver serves every momentum,
    as the bisection of a dive's least momentum needs). With ``None`` the
    parameters are ``(x0, target, q)`` and one solver serves every body.
    """
    ca = casadi_module()
    x = ca.SX.sym("x", 3)
    u = ca.SX.sym("u", 2)
    h = ca.SX.sym("h")
    q = ca.SX.sym("q", 13) if coefficients is None else ca.SX.sym("q12")
    gamma_q = q if coefficients is None else ca.vertcat(ca.DM(coefficients), q)

    def rhs(state):
        g = gamma_expression(ca, state[:2], gamma_q)
        return ca.vertcat(u[0], u[1], g[0] + g[1] * u[0] + g[2] * u[1])  # eq. (3)

    state = x
    for _ in range(substeps):  # RK4
        k1 = rhs(state)
        k2 = rhs(state + 0.5 * h * k1)
        k3 = rhs(state + 0.5 * h * k2)
        k4 = rhs(state + h * k3)
        state = state + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    step = ca.Function("step", [x, u, h, q], [state])
    X = ca.MX.sym("X", 3, intervals + 1)
    U = ca.MX.sym("U", 2, intervals)
    T = ca.MX.sym("T")
    p = ca.MX.sym("p", 6 + q.numel())
    h_all = ca.repmat(T / (intervals * substeps), 1, intervals)
    following = step.map(intervals)(X[:, :-1], U, h_all, ca.repmat(p[6:], 1, intervals))
    constraints = ca.vertcat(X[:, 0] - p[:3], ca.vec(X[:, 1:] - following), X[:, -1] - p[3:6])
    return ca.nlpsol("transcription", "ipopt",
                     {"x": ca.veccat(X, U, T), "f": T, "g": constraints, "p": p},
                     {"print_time": False, "expand": coefficients is None,
                      "ipopt": {"print_level": 0, "sb": "yes", "max_iter": 3000,
                                "tol": tolerance}})


def _bounds(intervals: int, u_max: float):
    n = 3 * (intervals + 1) + 2 * intervals + 1
    lower, upper = np.full(n, -np.inf), np.full(n, np.inf)
    lower[3 * (intervals + 1):-1] = -u_max
    upper[3 * (intervals + 1):-1] = u_max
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


def _resampled(transcription: Transcription, intervals: int):
    """A transcription's answer on a finer grid, as an initial guess (name, U, X, T)."""
    coarse = transcription.intervals
    fine_t = (np.arange(intervals) + 0.5) / intervals
    U = transcription.u[np.minimum((fine_t * coarse).astype(int), coarse - 1)].T
    grid = np.linspace(0.0, 1.0, coarse + 1)
    X = np.array([np.interp(np.linspace(0.0, 1.0, intervals + 1), grid, transcription.x[:, i])
                  for i in range(3)])
    return (f"{transcription.guess}, refined from N = {coarse}", U, X, transcription.T)


def transcribe(body: Body, x0, target, *, u_max: float, momentum: float, intervals: int = 30,
               substeps: int = 2, guesses: int | None = None, seed: int = 0,
               warm_start: Transcription | None = None, tolerance: float = 1e-9) -> Transcription:
    """Minimum-time direct transcription from several initial guesses (CasADi, IPOPT).

    Parameters
    ----------
    body, x0, target, u_max, momentum
        As for :func:`somersault.plan` (``target`` absolute).
    intervals : int
        N equal control intervals; RK4 with ``substeps`` steps on each.
    guesses : int, optional
        Use only the first ``guesses`` initial guesses (default: all, up to 7).
    seed : int
        Seed of the random guesses.
    warm_start : Transcription, optional
        Start from this (coarser) answer alone instead of the initial guesses.
    tolerance : float
        IPOPT's convergence tolerance.

    Raises
    ------
    OptimizationError
        No run converged (the message lists each run's IPOPT status).
    """
    q = gamma_coefficients(body, momentum)
    shared = int(intervals) * int(substeps) <= SHARED_STEPS
    solver = _transcription_solver(int(intervals), int(substeps), float(tolerance),
                                   None if shared else tuple(q[:12].tolist()))
    lower, upper = _bounds(int(intervals), float(u_max))
    if warm_start is not None:
        candidates = [_resampled(warm_start, intervals)]
    else:
        candidates = _initial_guesses(body, x0, target, u_max, momentum, intervals, seed)
    if guesses is not None:
        candidates = candidates[:guesses]
    parameters = np.concatenate([np.asarray(x0, float), np.asarray(target, float),
                                 q if shared else q[12:]])
    runs, best = [], None
    start = time.perf_counter()
    for name, U, X, T in candidates:
        w0 = np.concatenate([X.ravel(order="F"), U.ravel(order="F"), [T]])
        solution = solver(x0=w0, lbx=lower, ubx=upper, lbg=0.0, ubg=0.0, p=parameters)
        status = solver.stats()["return_status"]
        w = np.asarray(solution["x"]).ravel()
        runs.append((name, float(w[-1]), status))
        if status in ("Solve_Succeeded", "Solved_To_Acceptable_Level") and (
                best is None or w[-1] < best[1][-1]):
            best = (name, w, status)
    elapsed = time.perf_counter() - start
    if best is None:
        raise OptimizationError(
            "the transcription did not converge from any initial guess: "
            + "; ".join(f"{name}: {status}" for name, _, status in runs))
    name, w, status = best
    n_x = 3 * (intervals + 1)
    return Transcription(
        intervals=intervals, T=float(w[-1]),
        u=w[n_x:n_x + 2 * intervals].reshape(intervals, 2),
        x=w[:n_x].reshape(intervals + 1, 3), status=status, guess=name, runs=tuple(runs),
        solve_time=elapsed)


# -- step 2: the switching structure ------------------------------------------------
