"""Model layer: independent simulation of eq. (3), the check that every plan lands.

:func:`simulate` integrates the full three-state system with SciPy's DOP853,
one arc at a time, so that no step straddles a switch of the input. It knows
nothing about how a plan was made: it takes the arcs' inputs (or any
feedback law ``u(t, x)``) and the model, and reports where the body ends up.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._namespace import public_dir
from ._validation import (angle_vector, check_plan_body, finite_scalar, finite_vector, flag,
                          is_plan, is_sequence, momentum_value, positive_scalar, end_point_slack,
                          times_in_interval)
from .body import Body
from .controls import Arc
from .dynamics import point_rhs
from .quadrature import less_turns, shape_period
from .errors import MISSING, InvalidInputError, SomersaultError, quoted

__all__ = ["simulate", "Simulation", "SimulationError", "PERIODS_INTEGRATED", "QUADRATURE_RTOL",
           "LONGEST_SPAN"]


class SimulationError(SomersaultError):
    """The ODE solver failed (its message is included)."""


@dataclass(frozen=True)
class Simulation:
    """The result of :func:`simulate`.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Output times (s), non-decreasing. Each switching time appears twice:
        as the last sample of the arc that ends there and the first of the
        next, with the inputs before and after the switch.
    x : ndarray, shape (N, 3)
        States (ψ1, ψ2, θ), rad.
    u : ndarray, shape (N, 2)
        Inputs (ψ̇1, ψ̇2) applied at each sample, rad/s.
    target : ndarray, shape (3,) or None
        The state the motion was meant to reach.
    final_error : ndarray, shape (3,) or None
        ``x[-1] − target`` (rad), None without a target.
    nfev : int
        Number of evaluations of the right-hand side.
    """

    t: NDArray
    x: NDArray
    u: NDArray
    target: NDArray | None
    final_error: NDArray | None
    nfev: int

    @property
    def final_state(self) -> NDArray:
        """``x[-1]``, shape (3,)."""
        return self.x[-1]

    @property
    def sweep(self) -> float:
        """Largest distance of any state component from its start over the samples (rad).

        The scale of the motion: rounding alone errs in proportion to it.
        """
        return float(np.max(np.abs(self.x - self.x[0]))) if len(self.x) else 0.0

    @property
    def max_final_error(self) -> float:
        """Largest absolute component of :attr:`final_error` (rad); nan without a target."""
        if self.final_error is None:
            return float("nan")
        return float(np.max(np.abs(self.final_error)))


def simulate(body, x0: ArrayLike | None = None, control=None,
             t_span: Sequence[float] | None = None, *,
             momentum: float | None = None, target: ArrayLike | None = None,
             breakpoints: Sequence[float] = (), t_eval: ArrayLike | None = None,
             rtol: float = 1e-13, atol: float = 1e-14,
             allow_other_body: bool = False) -> Simulation:
    """Integrate eq. (3) under a plan or a feedback law.

    ``simulate(plan)`` runs a plan from its own start on its own body with
    its own momentum; ``simulate(body, x0, control, t_span, momentum=P0)``
    runs any control, a feedback law ``u(t, x)`` say, or a plan from another
    start.

    Parameters
    ----------
    body : Body or Plan
        The model to simulate: a plan's own body, unless ``allow_other_body``.
        A plan alone stands for ``(plan.body, plan.x0, plan, momentum=plan.momentum)``.
    x0 : array_like, shape (3,)
        Initial state (ψ1, ψ2, θ), rad (not with a plan alone).
    control : plan or callable
        Either an object with ``arcs`` (a sequence of
        :class:`~somersault.controls.Arc`, as every plan has), integrated
        arc by arc, or a function ``u(t, x) -> (u1, u2)`` in rad/s (not with
        a plan alone).
    t_span : (float, float), optional
        Start and end time (s). For a plan it defaults to the plan's interval
        and must lie inside it; for a callable it is required.
    momentum : float
        P0 (kg·m²/s); required unless ``body`` is a plan, whose momentum it is then.
    target : array_like, shape (3,), optional
        State to compare the final state with; defaults to a plan's ``target``.
    breakpoints : sequence of float, optional
        For a callable: times at which its output may jump. The integration
        restarts there.
    t_eval : array_like, optional
        Output times inside ``t_span``; by default the solver's own steps.
    allow_other_body : bool, default False
        Run a plan on a body other than the one it was made for, on purpose
        (to see what a model error costs); without it that is refused.
    rtol, atol : float
        Tolerances of DOP853. θ does not feed back into the dynamics, so its
        local errors simply add up, to about (steps × rtol × |θ|); the tight
        defaults keep the global error below 1e-8 rad even for plans that
        last tens of seconds.

    Notes
    -----
    An arc of constant rates that spans more than :data:`PERIODS_INTEGRATED`
    periods of the joints' motion is integrated over its first period and its
    last, partial one; the whole periods between turn the body by one period's
    angle each, since θ does not feed back (that angle by adaptive quadrature,
    to :data:`QUADRATURE_RTOL`). So the cost of a check does not grow with how
    far the joints travel (a fast bound, a weak drift), and its error grows
    only with the number of periods times 1e-14 of one period's turn. Without
    ``t_eval`` such an arc's output holds the solver's steps of those two
    periods only.

    Returns
    -------
    Simulation

    Raises
    ------
    InvalidInputError
        Bad ``x0``, ``t_span``, tolerances or target, a plan for another
        body (without ``allow_other_body``), a ``t_span`` outside a plan,
        ``t_eval`` times that are not finite or lie outside ``t_span``,
        ``breakpoints`` that are not a sequence of finite times, or a control
        that returns anything but two finite joint rates.
    SimulationError
        The solver failed.
    """
    if not isinstance(body, Body) and is_plan(body):
        body, x0, control, momentum = _plan_alone(body, x0, control, momentum)
    if not isinstance(body, Body):
        raise InvalidInputError("body", body, "must be a somersault.Body or a plan")
    for name, value in (("x0", x0), ("control", control), ("momentum", momentum)):
        if value is None:
            raise InvalidInputError(name, MISSING, "is required unless a plan is simulated "
                                    "alone: simulate(plan)")
    allow_other_body = flag("allow_other_body", allow_other_body)
    planned_for = getattr(control, "body", body)
    if isinstance(planned_for, Body) and not allow_other_body:
        check_plan_body(body, planned_for,
                        "pass allow_other_body=True to run it on another body on purpose")
    x0 = np.array(angle_vector("x0", x0, 3))
    momentum = momentum_value("momentum", momentum)
    rtol = positive_scalar("rtol", rtol)
    atol = positive_scalar("atol", atol)
    segments = _segments(control, t_span, breakpoints)
    if target is None:
        target = getattr(control, "target", None)
    target_array = None if target is None else np.array(angle_vector("target", target, 3))
    t_eval_array = None
    if t_eval is not None:
        t_eval_array = _check_t_eval(t_eval, segments[0][0], segments[-1][1])

    times, states, inputs = [], [], []
    nfev = 0
    state = x0
    joints = less_turns(x0[:2])  # the joint angles less their turns, kept from arc to arc
    model = point_rhs(body, momentum)
    for index, (t_start, t_end, law, rates) in enumerate(segments):
        last = index == len(segments) - 1

        def f(t: float, x: NDArray, law: Callable = law) -> NDArray:
            rates = _input(law, t, x)
            try:
                return model(x, rates)
            except ValueError as error:  # math.cos of an infinite angle
                raise SimulationError(f"the state became infinite at t = {t} s: {x}") from error

        local_eval = None
        if t_eval_array is not None:
            upper = t_eval_array <= t_end if last else t_eval_array < t_end
            local_eval = t_eval_array[(t_eval_array >= t_start) & upper]
            # Always keep the arc's end points so the next arc starts from there.
            local_eval = np.unique(np.concatenate([[t_start], local_eval, [t_end]]))
        if t_end == t_start:  # a motion of zero duration: nothing to integrate
            segment_t, segment_x = np.array([t_start]), state[None, :]
        elif rates is not None:
            segment_t, segment_x, count, joints = _constant_rates(
                f, t_start, t_end, state, joints, rates, local_eval, rtol, atol)
            nfev += count
        else:
            solution = _dop853(f, t_start, t_end, state, rtol, atol, t_eval=local_eval)
            nfev += solution.nfev
            segment_t, segment_x = solution.t, solution.y.T
            joints = less_turns(segment_x[-1][:2])
        state = segment_x[-1]
        if t_eval_array is not None:
            keep = np.isin(segment_t, t_eval_array)
            segment_t, segment_x = segment_t[keep], segment_x[keep]
        times.append(segment_t)
        states.append(segment_x)
        inputs.append(np.array([_input(law, t, x) for t, x in zip(segment_t, segment_x)])
                      .reshape(-1, 2))

    t = np.concatenate(times)
    x = np.concatenate(states)
    u = np.concatenate(inputs)
    final_error = None if target_array is None else state - target_array
    return Simulation(t=t, x=x, u=u, target=target_array, final_error=final_error, nfev=nfev)


def _plan_alone(plan, x0, control, momentum):
    """``simulate(plan)``'s arguments in full: the plan's body, start, arcs and momentum."""
    for name, value in (("x0", x0), ("control", control), ("momentum", momentum)):
        if value is not None:
            raise InvalidInputError(name, value, "must not be given with a plan alone: "
                                    "simulate(plan) starts at plan.x0 with plan.momentum; "
                                    "simulate(body, x0, plan, momentum=P0) runs it otherwise")
    return plan.body, plan.x0, plan, plan.momentum


#: s: the longest span simulated under a control function, as long as the longest plan.
LONGEST_SPAN = 1e5

#: An arc of constant rates longer than this many periods of the joints' motion
#: (:func:`~somersault.quadrature.shape_period`) is integrated over one period,
#: and the rest of its whole periods are carried over: the body angle does not
#: feed back into eq. (3), so each period turns the body by the same angle.
PERIODS_INTEGRATED = 3

#: Relative tolerance of the quadrature of one period's change of θ (near
#: ``scipy.integrate.quad``'s floor of 50 eps).
QUADRATURE_RTOL = 2e-14


def _dop853(f: Callable, t_start: float, t_end: float, state: NDArray, rtol: float, atol: float,
            **options):
    from scipy.integrate import solve_ivp  # noqa: PLC0415  (imported when used)

    solution = solve_ivp(f, (t_start, t_end), state, method="DOP853", rtol=rtol, atol=atol,
                         **options)
    if not solution.success:
        raise SimulationError(f"solve_ivp (DOP853) failed on [{t_start}, {t_end}] s: "
                              f"{solution.message}")
    return solution


def _constant_rates(f: Callable, t_start: float, t_end: float, state: NDArray, joints: NDArray,
                    rates, local_eval: NDArray | None, rtol: float, atol: float):
    """An arc of constant joint rates, integrated from its own start.

    Eq. (3) depends on the joint angles only through cosines and not at all
    on θ, so the arc is integrated from the joint angles less their whole
    turns (:func:`~somersault.quadrature.less_turns`) and θ = 0, and what was taken off is added
    back: DOP853's tolerances then bound the error relative to what the arc
    itself turns, and the integrand is evaluated at angles doubles resolve to
    1e-16 rad, not at thousands of radians. An arc of more than
    :data:`PERIODS_INTEGRATED` periods of the joints' motion is integrated
    over its first period and its last, partial one; the whole periods
    between are carried over with one period's turn by adaptive quadrature.
    ``joints`` are the start's joint angles less their turns, carried from
    arc to arc so that they keep their 1e-16 rad (``state`` holds them to the
    ulp of their size). Returns the output times and states (the solver's
    steps, or the states at ``local_eval``; inside the carried periods from
    the first period's dense output), the number of evaluations of the
    right-hand side, and the end's joint angles less their turns.
    """
    from scipy.integrate import quad  # noqa: PLC0415  (imported when used)

    u = np.array(rates, dtype=float)
    reference = np.array([*joints, 0.0])
    offset = state - reference  # whole turns of the joints, and θ at the start
    end_joints = less_turns(joints + u * (t_end - t_start))
    period = shape_period(rates)
    if period is None or t_end - t_start <= PERIODS_INTEGRATED * period:
        solution = _dop853(f, t_start, t_end, reference, rtol, atol, t_eval=local_eval)
        return solution.t, solution.y.T + offset, solution.nfev, end_joints
    whole = math.floor((t_end - t_start) / period)
    resume = t_start + whole * period
    first = _dop853(f, t_start, t_start + period, reference, rtol, atol,
                    dense_output=local_eval is not None)
    # One period's change of θ, as accurately as a double holds it: the whole
    # periods multiply its error. Adaptive quadrature of θ̇ along the joints'
    # straight line reaches 1e-14 relative where DOP853 stops at rtol; quad
    # reports trouble (roundoff near a nearly singular posture) in its full
    # output, not as a warning, and the landing check judges the outcome.
    line = np.array([*u, 0.0])
    turn, _, info, *_ = quad(lambda tau: f(t_start + tau, reference + line * tau)[2], 0.0,
                             period, epsabs=0.0, epsrel=QUADRATURE_RTOL, limit=200,
                             full_output=1)
    jump = np.array([u[0] * period, u[1] * period, turn])
    travelled = reference[:2] + u * (resume - t_start)
    restart = np.array([*less_turns(travelled), 0.0])
    rest = _dop853(f, resume, t_end, restart, rtol, atol,
                   t_eval=None if local_eval is None else local_eval[local_eval >= resume])
    rest_x = rest.y.T + offset + np.array([*(travelled - restart[:2]), whole * turn])
    count = first.nfev + info["neval"] + rest.nfev
    if local_eval is None:
        return (np.concatenate([first.t, rest.t]), np.concatenate([first.y.T + offset, rest_x]),
                count, end_joints)
    carried = local_eval[local_eval < resume]
    periods = np.minimum(np.floor((carried - t_start) / period), whole - 1)
    inside = first.sol(carried - periods * period).T + offset + periods[:, None] * jump
    return (np.concatenate([carried, rest.t]), np.concatenate([inside, rest_x]), count,
            end_joints)


def _input(law: Callable, t: float, x: NDArray) -> NDArray:
    given = law(t, x)
    try:
        u = np.asarray(given, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError("control", law, f"must return 2 joint rates (numbers), returned "
                                f"{quoted(given)} at t = {t} s") from None
    if u.shape != (2,):
        raise InvalidInputError("control", law,
                                f"must return 2 joint rates, returned shape {u.shape}")
    if not (math.isfinite(u[0]) and math.isfinite(u[1])):
        raise InvalidInputError("control", law, f"must return finite joint rates, returned "
                                f"{u.tolist()} at t = {t} s")
    return u


def _segments(control, t_span, breakpoints):
    """(t_start, t_end, law, constant rates or None) for each stretch with a smooth input."""
    arcs = getattr(control, "arcs", None)
    if arcs is not None:
        if (not is_sequence(arcs) or len(arcs) == 0
                or not all(isinstance(arc, Arc) for arc in arcs)):
            raise InvalidInputError("control", control, "must have arcs: a non-empty sequence of "
                                    "somersault.controls.Arc")
        start, end = arcs[0].t_start, arcs[-1].t_end
        if t_span is None:
            t_span = (start, end)
        t0, t1 = _check_span(t_span)
        slack = end_point_slack(start, end)
        if t0 < start - slack or t1 > end + slack:
            raise InvalidInputError("t_span", t_span,
                                    f"must lie inside the plan's interval [{start!r}, {end!r}] s")
        t0, t1 = min(max(t0, start), end), max(min(t1, end), start)
        pieces = [(max(arc.t_start, t0), min(arc.t_end, t1), arc.input,
                   None if arc.law is not None else arc.u) for arc in arcs]
        pieces = [piece for piece in pieces if piece[1] > piece[0]]
        if not pieces:  # a motion of zero duration
            pieces = [(t0, t1, arcs[-1].input, None)]
        return pieces
    if not callable(control):
        raise InvalidInputError("control", control,
                                "must be a plan (with arcs) or a function u(t, x)")
    if t_span is None:
        raise InvalidInputError("t_span", t_span, "is required when control is a function")
    t0, t1 = _check_span(t_span)
    if t1 - t0 > LONGEST_SPAN:
        raise InvalidInputError("t_span", t_span, f"must last at most {LONGEST_SPAN:g} s for a "
                                "control function (as long as any plan)")
    if not is_sequence(breakpoints):
        raise InvalidInputError("breakpoints", breakpoints, "must be a sequence of times (s)")
    times = [finite_scalar(f"breakpoints[{i}]", b) for i, b in enumerate(breakpoints)]
    cuts = sorted({t0, t1, *(b for b in times if t0 < b < t1)})
    return ([(a, b, control, None) for a, b in zip(cuts[:-1], cuts[1:])]
            or [(t0, t1, control, None)])


def _check_t_eval(t_eval, start: float, end: float) -> NDArray:
    """``t_eval`` sorted and flat, after checking its times are finite and in [start, end].

    Times within a few ulps of an end point are moved onto it.
    """
    return np.sort(times_in_interval("t_eval", t_eval, start, end, "t_span").ravel())


def _check_span(t_span) -> tuple[float, float]:
    t0, t1 = finite_vector("t_span", t_span, 2)
    if t1 < t0:
        raise InvalidInputError("t_span", t_span, "must satisfy t_span[0] <= t_span[1]")
    return t0, t1

__dir__ = public_dir(__all__)
