r"""Dives: the flight sets the final time, and the body must land its entry posture exactly then.

A diver or a jumping robot does not choose T: takeoff speed and height fix the
flight. With the system CG leaving at vertical velocity v0 (up positive) and
dropping H from takeoff to entry under gravity g,

.. math::

    T_f = \frac{v_0 + \sqrt{v_0^2 + 2 g H}}{g}

(a 10 m platform with the CG about 1 m above it at takeoff and at entry is
H = 10). Uniform gravity exerts no torque about the CG, so the angular
momentum P0 about the CG, and with it eq. (3), is the same in flight as in
free space: the rotation does not care about the parabola (the MuJoCo check
with gravity on confirms it, :func:`verify_dive`).

A :class:`Dive` is given by the body, P0, u_max, the takeoff posture, the entry
joint angles and the number of somersaults: the target angle is the takeoff
angle plus that many turns along the momentum. :func:`plan_dive` plans it at
T_f with a method that takes a prescribed final time (``bang-bang`` at reduced
joint speed, ``min-effort``); :func:`feasible_range` gives the flight times
each method can meet and :func:`least_momentum` the least P0 that makes a dive
possible within its flight time.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._namespace import public_dir
from ._validation import (ANGLE_LIMIT, angle_vector, check_range, finite_scalar,
                          integer_option, momentum_value, positive_scalar, rate_bound)
from .body import Body
from .errors import (
    MISSING,
    InvalidInputError,
    OptimizationError,
    SomersaultError,
    UnreachableTargetError,
)
from .planners import Plan, plan
from .planners.bang_bang import LONGEST_PLAN, two_switch_range
from .simulation import simulate

__all__ = ["Flight", "Dive", "DivePlan", "DiveError", "plan_dive", "feasible_range",
           "least_momentum", "MomentumSolution", "verify_dive", "DIVE_METHODS",
           "HORIZONTAL_VELOCITY", "GRAVITY", "FLIGHT_RANGES", "MOMENTUM_TOLERANCES"]

logger = logging.getLogger(__name__)

GRAVITY = 9.81
"""m/s², the default gravity."""

HORIZONTAL_VELOCITY = 2.0
"""m/s, the default horizontal velocity of the CG: the paper's dive (P0 = 70 kg·m²/s,
u_max = 4 rad/s, 6 m/s up from 10 m) passes the platform's edge 1 m clear; from about
1.4 m/s down its legs would sweep through the platform
(:func:`somersault.animation.dive_scene`)."""

DIVE_METHODS = ("bang-bang", "min-effort")
"""Methods that plan for a prescribed final time."""


class DiveError(UnreachableTargetError):
    """A dive's flight time is outside what a method can meet; the message says what would help."""


#: Accepted magnitudes of the flight's numbers (low, high, unit), far beyond
#: any dive; the flight they give must also last at most LONGEST_PLAN.
FLIGHT_RANGES = {
    "takeoff_velocity": (0.0, 1e3, "m/s"),
    "drop": (0.0, 1e5, "m"),
    "gravity": (1e-3, 1e3, "m/s²"),
    "horizontal_velocity": (0.0, 1e3, "m/s"),
}


@dataclass(frozen=True)
class Flight:
    """Ballistic flight of the system CG from takeoff to entry.

    Parameters
    ----------
    takeoff_velocity : float
        Vertical velocity of the CG at takeoff (m/s), up positive, finite and >= 0.
    drop : float
        Height of the CG at takeoff above its height at entry (m), finite and >= 0.
    gravity : float
        g (m/s²), finite and > 0; default 9.81.
    horizontal_velocity : float
        Horizontal velocity of the CG (m/s), finite, either sign; default
        :data:`HORIZONTAL_VELOCITY`, with which the paper's dive from a
        platform clears it.

    Each magnitude must also lie in its :data:`FLIGHT_RANGES` entry.
    """

    takeoff_velocity: float = MISSING
    drop: float = MISSING
    gravity: float = GRAVITY
    horizontal_velocity: float = HORIZONTAL_VELOCITY

    def __post_init__(self) -> None:
        for name in ("takeoff_velocity", "drop"):
            if getattr(self, name) is MISSING:
                raise InvalidInputError(name, MISSING, "is required (m/s or m)")
        v0 = finite_scalar("takeoff_velocity", self.takeoff_velocity)
        if v0 < 0:
            raise InvalidInputError("takeoff_velocity", self.takeoff_velocity,
                                    "must be >= 0 m/s (up positive; a dive leaves upwards or "
                                    "level)")
        drop = finite_scalar("drop", self.drop)
        if drop < 0:
            raise InvalidInputError("drop", self.drop,
                                    "must be >= 0 m: the water is below the CG at takeoff")
        g = positive_scalar("gravity", self.gravity)
        vx = finite_scalar("horizontal_velocity", self.horizontal_velocity)
        if v0 == 0.0 and drop == 0.0:
            raise InvalidInputError("drop", self.drop,
                                    "and takeoff_velocity are both 0: the flight never leaves the "
                                    "water line, so it never reaches the water (give a drop or a "
                                    "takeoff velocity)")
        for name, value in (("takeoff_velocity", v0), ("drop", drop), ("gravity", g),
                            ("horizontal_velocity", vx)):
            low, high, unit = FLIGHT_RANGES[name]
            check_range(name, getattr(self, name), abs(value), low, high,
                        unit + (" in magnitude" if name == "horizontal_velocity" else ""))
            object.__setattr__(self, name, value)
        if self.flight_time > LONGEST_PLAN:
            raise InvalidInputError("drop", self.drop,
                                    f"with takeoff_velocity {v0:g} m/s and gravity {g:g} m/s² "
                                    f"gives a flight of {self.flight_time:.6g} s, longer than "
                                    f"any plan ({LONGEST_PLAN:g} s)")

    @property
    def flight_time(self) -> float:
        """T_f = (v0 + sqrt(v0² + 2 g H)) / g (s)."""
        v0, g = self.takeoff_velocity, self.gravity
        return (v0 + math.sqrt(v0 * v0 + 2.0 * g * self.drop)) / g

    @property
    def apex(self) -> float:
        """Largest height of the CG above takeoff (m)."""
        return self.takeoff_velocity**2 / (2.0 * self.gravity)

    def cg(self, t: ArrayLike) -> NDArray:
        """Position of the system CG relative to takeoff at time(s) ``t`` (m), shape (..., 2)."""
        t = np.asarray(t, dtype=float)
        return np.stack([self.horizontal_velocity * t,
                         self.takeoff_velocity * t - 0.5 * self.gravity * t * t], axis=-1)


@dataclass(frozen=True)
class Dive:
    """A dive: who, with how much spin, from which posture, into which, how many somersaults.

    Defaults are the paper's example: takeoff posture (−0.5, 0, −π/2), entry
    joints (0, 0), 1.5 somersaults, so the default target is (0, 0, 5π/2).

    Parameters
    ----------
    body : Body
    momentum : float
        P0 about the CG (kg·m²/s). The somersaults go its way (forwards for 0).
    u_max : float
        Joint speed bound (rad/s), > 0.
    flight : Flight
    takeoff_posture : (float, float, float)
        (ψ1, ψ2, θ) at takeoff (rad).
    entry_joints : (float, float)
        (ψ1, ψ2) at entry (rad).
    somersaults : float
        Number of whole or half turns, finite and >= 0.
    """

    body: Body = MISSING
    momentum: float = MISSING
    u_max: float = MISSING
    flight: Flight = MISSING
    takeoff_posture: tuple[float, float, float] = (-0.5, 0.0, -0.5 * math.pi)
    entry_joints: tuple[float, float] = (0.0, 0.0)
    somersaults: float = 1.5

    def __post_init__(self) -> None:
        for name in ("body", "momentum", "u_max", "flight"):
            if getattr(self, name) is MISSING:
                raise InvalidInputError(name, MISSING, "is required")
        if not isinstance(self.body, Body):
            raise InvalidInputError("body", self.body, "must be a somersault.Body")
        if not isinstance(self.flight, Flight):
            raise InvalidInputError("flight", self.flight, "must be a somersault.dive.Flight")
        object.__setattr__(self, "momentum", momentum_value("momentum", self.momentum))
        object.__setattr__(self, "u_max", rate_bound("u_max", self.u_max))
        object.__setattr__(self, "takeoff_posture",
                           angle_vector("takeoff_posture", self.takeoff_posture, 3))
        object.__setattr__(self, "entry_joints", angle_vector("entry_joints", self.entry_joints, 2))
        count = finite_scalar("somersaults", self.somersaults)
        if count < 0:
            raise InvalidInputError("somersaults", self.somersaults, "must be >= 0")
        object.__setattr__(self, "somersaults", count)
        if abs(self.target[2]) > ANGLE_LIMIT:
            raise InvalidInputError("somersaults", self.somersaults,
                                    f"puts the entry angle beyond ±{ANGLE_LIMIT:g} rad")

    @property
    def flight_time(self) -> float:
        """T_f of the flight (s)."""
        return self.flight.flight_time

    @property
    def target(self) -> tuple[float, float, float]:
        """Entry joints and the takeoff angle plus ``somersaults`` turns along the momentum."""
        direction = -1.0 if self.momentum < 0 else 1.0
        theta = self.takeoff_posture[2] + direction * 2.0 * math.pi * self.somersaults
        return (self.entry_joints[0], self.entry_joints[1], theta)


@dataclass(frozen=True)
class DivePlan(Plan):
    """A planned dive: a :class:`~somersault.Plan` from the takeoff posture to the entry.

    Attributes
    ----------
    body, x0, target, momentum, T
        The dive's body, takeoff posture, entry target and momentum; T is the
        flight time.
    u_max : float
        The dive's joint speed bound (rad/s); the motion's own, lower for a
        two-switch plan at reduced speed, is ``plan.u_max``.
    dive : Dive
    plan : Plan
        The motion (a two-switch plan at reduced speed, or a
        :class:`~somersault.planners.min_effort.MinEffortPlan`); its T is the
        flight time. ``method``, ``arcs``, ``u(t)`` and ``x(t)`` are its.
    peak_joint_speed : float
        Largest |ψ̇i| of the motion (rad/s).
    final_error : ndarray, shape (3,)
        Independent simulation's state at the flight time minus the target (rad).
    """

    dive: Dive
    plan: Plan
    peak_joint_speed: float
    final_error: NDArray = field(repr=False)

    @property
    def method(self) -> str:  # the motion's method
        return self.plan.method

    @property
    def arcs(self):
        return self.plan.arcs

    def u(self, t):
        return self.plan.u(t)

    def x(self, t):
        return self.plan.x(t)

    def _details(self) -> dict:
        return {"flight_time": self.dive.flight_time, "peak_joint_speed": self.peak_joint_speed,
                "final_error": [float(e) for e in self.final_error],
                "somersaults": self.dive.somersaults,
                "takeoff_velocity": self.dive.flight.takeoff_velocity,
                "drop": self.dive.flight.drop, "gravity": self.dive.flight.gravity,
                "motion": {key: value for key, value in self.plan.summary().items()
                           if key not in ("x0", "target", "momentum", "arcs")}}

    def _rows(self) -> list[tuple[str, str]]:
        return [("flight time [s]", f"{self.dive.flight_time:.6f}"),
                ("peak joint speed [rad/s]", f"{self.peak_joint_speed:.6f}"),
                *self.plan._rows()]


def _peak_speed(motion) -> float:
    return float(max(max(abs(arc.u[0]), abs(arc.u[1])) for arc in motion.arcs))


def plan_dive(dive: Dive, *, method: str = "bang-bang", **options) -> DivePlan:
    """Plan ``dive`` to land its target exactly at the flight time.

    Parameters
    ----------
    method : {"bang-bang", "min-effort"}
        ``bang-bang``: the two-switch plan at the lowest joint speed that lands
        at T_f; ``min-effort``: the least ∫|u|² at T_f (CasADi).
    **options
        Passed to the method.

    Raises
    ------
    DiveError
        The method cannot meet T_f (out of reach, or its optimiser found the
        problem infeasible); the message gives the method's feasible range and
        what would change T_f or the range.
    """
    _check_dive(dive)
    if method not in DIVE_METHODS:
        raise InvalidInputError("method", method,
                                f"must be one of {list(DIVE_METHODS)} for a dive (a method "
                                "that meets a prescribed final time)")
    if "final_time" in options:
        raise InvalidInputError("final_time", options["final_time"],
                                "is not an option of plan_dive: the flight sets it "
                                f"(T_f = {dive.flight_time:.6g} s)")
    T_f = dive.flight_time
    try:
        motion = plan(dive.body, dive.takeoff_posture, dive.target, u_max=dive.u_max,
                      momentum=dive.momentum, method=method, final_time=T_f, **options)
    except (UnreachableTargetError, OptimizationError) as error:
        raise DiveError(_advice(dive, method, error)) from None
    result = simulate(dive.body, dive.takeoff_posture, motion, momentum=dive.momentum,
                      target=dive.target)
    return DivePlan(body=dive.body, x0=dive.takeoff_posture, target=motion.target,
                    momentum=dive.momentum, u_max=dive.u_max, T=motion.T, dive=dive,
                    plan=motion, peak_joint_speed=_peak_speed(motion),
                    final_error=result.final_error)


def feasible_range(dive: Dive, method: str = "bang-bang") -> tuple[float, float | None]:
    """The flight times (s) ``method`` can meet for this dive: (lower, upper or None).

    ``bang-bang``: the smallest and largest T of the two-switch plan over joint
    speeds from 0.1 % to 100 % of u_max. ``min-effort``: from the minimum time
    of the time-optimal method up to the longest motion found
    (:func:`~somersault.planners.min_effort.longest_time`), or None where a
    loop of the joints can hold the body against its drift
    (:func:`~somersault.planners.min_effort.holding_loop`) and the body can
    wait indefinitely.
    """
    _check_dive(dive)
    x0, target = dive.takeoff_posture, dive.target
    if method == "bang-bang":
        return two_switch_range(dive.body, x0, target, u_max=dive.u_max, momentum=dive.momentum)
    if method == "min-effort":
        return _minimum_time(dive), _longest_flight(dive)
    raise InvalidInputError("method", method, f"must be one of {list(DIVE_METHODS)}")


def _minimum_time(dive: Dive) -> float:
    """The lower end of the min-effort range: the time-optimal T (s)."""
    logger.info("feasible range: the minimum time (time-optimal)")
    return plan(dive.body, dive.takeoff_posture, dive.target, u_max=dive.u_max,
                momentum=dive.momentum, method="time-optimal").T


def _longest_flight(dive: Dive) -> float | None:
    """The upper end of the min-effort range (s), None where the body can wait indefinitely."""
    from .planners.min_effort import holding_loop, longest_time  # noqa: PLC0415

    if holding_loop(dive.body, u_max=dive.u_max, momentum=dive.momentum).holds:
        return None
    return longest_time(dive.body, dive.takeoff_posture, dive.target, u_max=dive.u_max,
                        momentum=dive.momentum)


def _check_dive(dive: object) -> None:
    if not isinstance(dive, Dive):
        raise InvalidInputError("dive", dive, "must be a somersault.dive.Dive")


def _advice(dive: Dive, method: str, error: Exception) -> str:
    T_f = dive.flight_time
    try:
        if method == "min-effort":  # the upper end costs seconds: only where it can matter
            low = _minimum_time(dive)
            high = _longest_flight(dive) if T_f >= low else math.inf
        else:
            low, high = feasible_range(dive, method)
    except SomersaultError as failure:
        return (f"flight time {T_f:.6g} s cannot be met by the {method} method ({error}); "
                f"its feasible range could not be computed either ({failure})")
    upper = "no upper end" if high is None else "…" if high == math.inf else f"{high:.6g} s"
    if T_f < low:
        fix = ("the flight is too short: a larger drop or takeoff velocity lengthens it, more "
               "momentum or a faster joint bound shortens the motion"
               + ("; the min-effort method reaches down to the minimum time"
                  if method == "bang-bang" else ""))
    elif high is not None and T_f > high:
        fix = ("the flight is too long: a smaller drop or takeoff velocity shortens it, less "
               "momentum lets the body turn more slowly"
               + ("; the min-effort method can wait longer" if method == "bang-bang" else ""))
    else:
        return (f"flight time {T_f:.6g} s lies inside the {method} method's range "
                f"[{low:.6g} s, {upper}] for this dive, but the method failed: {error}")
    return (f"flight time {T_f:.6g} s is outside the {method} method's range [{low:.6g} s, "
            f"{upper}] for this dive: {fix}")


#: Accepted relative tolerances of :func:`least_momentum`'s bisection: below 1e-12 the
#: bisection would outlast the doubles that tell two momenta apart.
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
    from .planners.time_optimal import FASTEST_JOINTS, transcribe, working_scale  # noqa: PLC0415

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
                     magnitude, dive.u_max / scale, sign * magnitude / scale)
        try:
            working = transcribe(dive.body, x0, target, u_max=dive.u_max / scale,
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
    low, high = 0.0, reference
    while not possible(high):
        if high >= largest_factor * reference:
            raise DiveError(f"the dive is not possible within its flight time {T_f:.6g} s even "
                            f"with a momentum of {sign * high:.6g} kg·m²/s")
        low, high = high, 2.0 * high
    while high - low > tolerance * high:
        middle = 0.5 * (low + high)
        if possible(middle):
            high = middle
        else:
            low = middle
    return confirmed(high, low)


def verify_dive(dive_plan: DivePlan, **settings):
    """Run a planned dive in MuJoCo with gravity on and the takeoff velocity.

    Returns
    -------
    verification : somersault.Verification
    cg_deviation : float
        Largest distance of MuJoCo's system CG from the flight's parabola (m).
    """
    from .verification import verify  # noqa: PLC0415

    if not isinstance(dive_plan, DivePlan):
        raise InvalidInputError("dive_plan", dive_plan, "must be a somersault.dive.DivePlan")
    flight = dive_plan.dive.flight
    result = verify(dive_plan.dive.body, dive_plan.plan, gravity=flight.gravity,
                    takeoff_velocity=(flight.horizontal_velocity, flight.takeoff_velocity),
                    **settings)
    deviation = float(np.max(np.linalg.norm(result.cg - flight.cg(result.t), axis=-1)))
    return result, deviation

__dir__ = public_dir(__all__)
