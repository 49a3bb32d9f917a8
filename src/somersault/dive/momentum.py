"""Dives (above the verification layer): the least momentum that makes a dive possible."""

from __future__ import annotations

import logging
from dataclasses import dataclass


from .._namespace import public_dir
from .._validation import (check_range, finite_scalar,
                          integer_option, positive_scalar)
from ..errors import (
    InvalidInputError,
    SomersaultError,
)
from ..planners import plan

from .flight import Dive, DiveError, _check_dive

__all__ = ["least_momentum", "MomentumSolution", "MOMENTUM_TOLERANCES"]

logger = logging.getLogger("somersault.dive")


MOMENTUM_TOLERANCES = (1e-12, 0.5)


@dataclass(frozen=True)
class MomentumSolution:
    """The least angular momentum that makes a dive possible within its flight time.

    Attributes
    ----------
    momentum : float
        The least P0 found (kg·m²/s), with the dive's sign; the time-optimal T
        at this P0 is at most the flight time.
    minimum_time : float
        The time-optimal T at ``momentum`` (s).
    margin : float
        flight time − minimum_time (s), >= 0.
    infeasible_below : float or None
        A momentum (same sign) at which the dive was found not possible; the
        answer lies between the two, within ``tolerance`` relative. None when
        the dive is possible without any momentum.
    iterations : int
    """

    momentum: float
    minimum_time: float
    margin: float
    infeasible_below: float | None
    iterations: int


def least_momentum(dive: Dive, *, tolerance: float = 1e-3, largest_factor: float = 16.0,
                   intervals: int = 40) -> MomentumSolution:
    """The least |P0| (with the dive's sign) whose minimum time fits in the flight time.

    Each trial asks the time-optimal method's multi-start transcription (on
    ``intervals`` intervals, of the working problem the method plans, see
    :func:`~somersault.planners.time_optimal.working_scale`: its T can only
    be above the exact minimum, so a momentum it accepts is enough). A
    momentum of 0 is tried first (limbs alone can turn a body, slowly).
    Otherwise the search starts from the larger of |P0| and the momentum that
    would turn the stretched body through the dive's rotation in the flight
    time, doubling it (up to ``largest_factor`` times) until the dive is
    possible, and bisects down to ``tolerance`` (relative). The bisection
    assumes that more momentum never makes the dive harder between the
    bracketing momenta; the answer is confirmed, and its margin measured,
    with the full time-optimal method.

    Parameters
    ----------
    tolerance : float
        Relative tolerance of the bisection, in :data:`MOMENTUM_TOLERANCES`.
    largest_factor : float
        Largest multiple of the starting momentum tried, >= 1.
    intervals : int
        Intervals of each trial's transcription, 4 to 2000.

    Raises
    ------
    DiveError
        Not possible even with ``largest_factor`` times the starting momentum.
    InvalidInputError
        An option out of its range, or the dive's ``u_max`` above the
        time-optimal method's
        :data:`~somersault.planners.time_optimal.FASTEST_JOINTS`.
    """
    from ..planners.time_optimal import (  # noqa: PLC0415
        FASTEST_JOINTS, WORKING_SPEED, transcribe, working_scale)

    _check_dive(dive)
    if dive.u_max > FASTEST_JOINTS:
        raise InvalidInputError("u_max", dive.u_max, f"must be <= {FASTEST_JOINTS:g} rad/s for "
                                f"least_momentum (it confirms its answer with the time-optimal "
                                f"method)")

    tolerance = check_range("tolerance", tolerance, positive_scalar("tolerance", tolerance),
                            *MOMENTUM_TOLERANCES)
    largest_factor = finite_scalar("largest_factor", largest_factor)
    if largest_factor < 1.0:
        raise InvalidInputError("largest_factor", largest_factor, "must be >= 1")
    intervals = integer_option("intervals", intervals, 4, 2000)
    sign = -1.0 if dive.momentum < 0 else 1.0
    T_f = dive.flight_time
    target, x0 = dive.target, dive.takeoff_posture
    scale = working_scale(dive.u_max)  # the trials see the problem as plan() does
    iterations = 0

    def possible(magnitude: float) -> bool:
        nonlocal iterations
        iterations += 1
        logger.debug("least_momentum trial %d: |P0| = %.6g kg·m²/s, transcribed at "
                     "u_max = %.6g rad/s, P0 = %.6g kg·m²/s (the working problem)", iterations,
                     magnitude, WORKING_SPEED, sign * magnitude / scale)
        try:
            working = transcribe(dive.body, x0, target, u_max=WORKING_SPEED,
                                 momentum=sign * magnitude / scale, intervals=intervals)
            found = working.T <= T_f * scale
        except SomersaultError:
            found = False
        logger.info("least momentum, trial %d: |P0| = %.6g kg·m²/s is %s", iterations,
                    magnitude, "enough" if found else "not enough")
        return found

    def confirmed(magnitude: float, below: float | None) -> MomentumSolution:
        fastest = plan(dive.body, x0, target, u_max=dive.u_max, momentum=sign * magnitude,
                       method="time-optimal")
        return MomentumSolution(momentum=sign * magnitude, minimum_time=fastest.T,
                                margin=T_f - fastest.T,
                                infeasible_below=None if below is None else sign * below,
                                iterations=iterations)

    if possible(0.0):
        return confirmed(0.0, None)
    rotation = abs(target[2] - x0[2])
    steady = dive.body.inertia_range[1] * rotation / T_f  # the stretched body, turning steadily
    reference = max(abs(dive.momentum), steady, 1e-6)
    low, high = least_magnitude(possible, reference, largest_factor, tolerance)
    if low is None:
        raise DiveError(f"the dive is not possible within its flight time {T_f:.6g} s even "
                        f"with a momentum of {sign * high:.6g} kg·m²/s")
    return confirmed(high, low)


def least_magnitude(possible, reference: float, largest_factor: float, tolerance: float):
    """(low, high): the least magnitude ``possible`` accepts, bracketed to ``tolerance``.

    ``reference`` is tried first, then doubled until ``possible`` accepts it
    (up to ``largest_factor`` × ``reference``), and the bracket is bisected
    down until ``high − low <= tolerance · high``; ``possible`` is assumed
    monotone there. (None, the largest tried) if none up to that is accepted.
    """
    low, high = 0.0, reference
    while not possible(high):
        if high >= largest_factor * reference:
            return None, high
        low, high = high, 2.0 * high
    while high - low > tolerance * high:
        middle = 0.5 * (low + high)
        if possible(middle):
            high = middle
        else:
            low = middle
    return low, high


__dir__ = public_dir(__all__)
