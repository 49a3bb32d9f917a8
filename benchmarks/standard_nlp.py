"""The benchmarks' references for the time-optimal method, beside the library.

* :func:`transcribe_standard`: the textbook direct transcription, the baseline
  of the speed goals of ``bench_time_optimal.py``: states, controls and one T
  as variables, the same RK4 multiple shooting and initial guesses as
  :func:`somersault.planners.time_optimal.transcribe`, CasADi's automatic
  derivatives of the whole NLP, IPOPT.
* :func:`forget_bodies`: drop what a time-optimal plan builds for each body,
  so that a repeated plan pays its body's builds again, as a plan for a new
  body does (the basin search's NLP, shared by every body, stays).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from somersault.dynamics import momentum_map_coefficients
from somersault.planners import casadi_model
from somersault.planners.time_optimal import arcs, transcription
from somersault.planners.time_optimal.transcription import (_best_run, _bounds, _candidates,
                                                            _gap_constraints, _ipopt_options,
                                                            _ipopt_run, _rk4_interval)

__all__ = ["transcribe_standard", "forget_bodies", "standard_solver"]


@lru_cache(maxsize=4)
def standard_solver(intervals: int, substeps: int, tolerance: float,
                    coefficients: tuple[float, ...]):
    """The textbook NLP for one body, with parameters ``(x0, target, q12)``.

    ``coefficients`` are q0..q11 of
    :func:`~somersault.dynamics.momentum_map_coefficients`, built in; q12 =
    m0 P0 is a parameter (γ1 is linear in it).
    """
    ca = casadi_model.casadi_module()
    x, u, h, q12 = ca.SX.sym("x", 3), ca.SX.sym("u", 2), ca.SX.sym("h"), ca.SX.sym("q12")
    gamma_q = ca.vertcat(ca.DM(coefficients), q12)
    step = ca.Function("step", [x, u, h, q12],
                       [_rk4_interval(ca, x, u, h, gamma_q, substeps)])
    X = ca.MX.sym("X", 3, intervals + 1)
    U = ca.MX.sym("U", 2, intervals)
    T = ca.MX.sym("T")
    p = ca.MX.sym("p", 7)
    h_all = ca.repmat(T / (intervals * substeps), 1, intervals)
    following = step.map(intervals)(X[:, :-1], U, h_all, ca.repmat(p[6], 1, intervals))
    return ca.nlpsol("transcription", "ipopt",
                     {"x": ca.veccat(X, U, T), "f": T,
                      "g": _gap_constraints(ca, X, following, p), "p": p},
                     {"print_time": False, "ipopt": _ipopt_options(tolerance)})


def transcribe_standard(body, x0, target, *, u_max: float, momentum: float, intervals: int,
                        substeps: int = 1, guesses: int | None = None, seed: int = 0,
                        warm_start=None, tolerance: float = 1e-9):
    """:func:`~somersault.planners.time_optimal.transcribe` on the textbook NLP.

    The same starts, bounds and RK4 grid; the NLP built again on every call
    (as a new body would), before the runs are timed.
    """
    intervals, substeps = int(intervals), int(substeps)
    q = np.array(momentum_map_coefficients(body, momentum))
    candidates = _candidates(body, x0, target, u_max, momentum, intervals, guesses, seed,
                             warm_start)
    standard_solver.cache_clear()
    solver = standard_solver(intervals, substeps, float(tolerance), tuple(q[:12].tolist()))
    parameters = np.concatenate([np.asarray(x0, float), np.asarray(target, float), q[12:]])
    bounds = _bounds(intervals, float(u_max))

    def run(U, X, T):
        return _ipopt_run(solver, U, X, T, parameters, bounds, intervals)

    return _best_run(candidates, run, intervals)


def forget_bodies() -> None:
    """Clear the per-body caches of the time-optimal method (the basin search's NLP stays)."""
    for cache in (casadi_model.symbolic_model, casadi_model.arc_functions, arcs.arc_law,
                  transcription._stagewise_solver):
        cache.cache_clear()
