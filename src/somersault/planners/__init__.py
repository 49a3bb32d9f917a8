"""Planners layer: the planning methods behind one entry point, :func:`plan`.

Each method lives in its own module and registers itself by name in
:data:`METHODS`; ``plan(..., method=name)`` validates the common arguments
and dispatches.
"""

from __future__ import annotations


from .._namespace import public_dir
from ..body import JOINT_LIMIT_TOLERANCE, Body
from .._validation import angle_vector, flag, momentum_value, positive_scalar, rate_bound
from ..errors import InvalidInputError, JointLimitError
from ._registry import METHODS, check_options, get_method, register
from . import bang_bang  # noqa: F401  (registers "bang-bang"; the others register when used)
from ._motion import Plan
from .bang_bang import LONGEST_PLAN, TwoSwitchPlan
from .bounds import LowerBound, lower_bound

__all__ = ["plan", "Plan", "TwoSwitchPlan", "METHODS", "register", "lower_bound", "LowerBound"]


def plan(body: Body, x0, target, *, u_max: float, momentum: float,
         modulo_2pi: bool = False, method: str = "bang-bang", final_time: float | None = None,
         **options):
    """Plan a motion of the free-flying body from ``x0`` to ``target``.

    Parameters
    ----------
    body : Body
        The three-link body.
    x0, target : array_like, shape (3,)
        Initial and target states (ψ1, ψ2, θ) in rad, each within ±1e6. The target angle is
        absolute: 1.5 somersaults from θ = −π/2 is θ = 5π/2 (docs/paper-notes.md §6).
    u_max : float
        Bound on each joint rate, |ψ̇i| <= u_max (rad/s), in [1e-6, 1e6].
    momentum : float
        Angular momentum P0 about the system's CG (kg·m²/s), either sign,
        |P0| <= 1e9.
    modulo_2pi : bool, default False
        If true, the target angle may be shifted by whole turns and the
        fastest reachable shift is planned (the paper's "−2π" remark).
    method : str, default ``"bang-bang"``
        A name in :data:`METHODS`: ``"bang-bang"`` is the paper's two-switch
        plan (:func:`somersault.planners.bang_bang.plan_bang_bang`),
        ``"time-optimal"`` the fastest motion
        (:mod:`somersault.planners.time_optimal`), ``"min-effort"`` the least
        ∫|u|² at a prescribed final time (:mod:`somersault.planners.min_effort`).
    final_time : float, optional
        Prescribed final time (s), in (0, 1e5]: for ``"bang-bang"`` the joint speed is
        lowered until the plan lands then; required by ``"min-effort"``; not an
        option of ``"time-optimal"``.
    **options
        Passed on to the method.

    Returns
    -------
    Plan
        A frozen result with the switching times, ``u(t)`` and ``x(t)``;
        the type depends on the method.

    Raises
    ------
    InvalidInputError
        A vector of the wrong length or with a non-finite entry (or an angle
        beyond ±1e6 rad), ``u_max`` or ``momentum`` or ``final_time`` out of
        its range, a ``modulo_2pi`` that is not a bool, an unknown method or
        an option the method does not take.
    UnreachableTargetError
        The method cannot reach the target (its message says why and what
        would help); :class:`~somersault.errors.NoDriftError` if the method
        needs a nonzero momentum; :class:`~somersault.errors.JointLimitError`
        if its motion would leave the body's joint ranges (``x0`` or
        ``target`` outside them is an InvalidInputError).

    Examples
    --------
    >>> import math, somersault
    >>> p = somersault.plan(somersault.Body.nam2003(), (-0.5, 0, -math.pi / 2),
    ...                     (0, 0, 2.5 * math.pi), u_max=4, momentum=70)
    >>> p.sequence, round(p.t1, 4), round(p.t2, 4), round(p.T, 4)
    ('-+', 0.0625, 0.9628, 1.9256)
    """
    if not isinstance(body, Body):
        raise InvalidInputError("body", body, "must be a somersault.Body")
    function = get_method(method)
    x0 = angle_vector("x0", x0, 3)
    target = angle_vector("target", target, 3)
    u_max = rate_bound("u_max", u_max)
    momentum = momentum_value("momentum", momentum)
    if final_time is not None:
        if method == "time-optimal":
            raise InvalidInputError("final_time", final_time,
                                    "is not an option of the time-optimal method (its T is the "
                                    "minimum time); use 'bang-bang' or 'min-effort'")
        final_time = positive_scalar("final_time", final_time)
        if final_time > LONGEST_PLAN:
            raise InvalidInputError("final_time", final_time, f"must be <= {LONGEST_PLAN:g} s")
        options["final_time"] = final_time
    modulo_2pi = flag("modulo_2pi", modulo_2pi)
    check_options(method, function, options)
    body.check_posture("x0", x0)
    body.check_posture("target", target)
    result = function(body, x0, target, u_max=u_max, momentum=momentum,
                      modulo_2pi=modulo_2pi, **options)
    if body.limited:
        _check_joint_limits(result, method)
    return result


#: The methods that keep to the joint ranges themselves (any other registered one is checked).
HONOURS_LIMITS = ("bang-bang", "min-effort", "time-optimal")


def _check_joint_limits(result, method: str) -> None:
    """Refuse a motion whose joints leave the body's ranges (JointLimitError).

    The two-switch planner picks its order within them, the min-effort and
    time-optimal transcriptions bound their nodes by them, and the
    time-optimal refinement its arcs' ends; this is the last check, on
    :data:`~._motion.ARC_SAMPLES` points of each arc, of every method.
    """
    excess, joint, angle = result.joint_excursion()
    if excess > JOINT_LIMIT_TOLERANCE:
        low, high = result.body.joint_ranges[joint - 1]
        why = (f"more than the {JOINT_LIMIT_TOLERANCE:g} rad its solution keeps to"
               if method in HONOURS_LIMITS else
               "this method does not treat joint limits as constraints ('bang-bang', "
               "'min-effort' and 'time-optimal' do)")
        raise JointLimitError(
            f"the {method} motion takes psi{joint} to {angle:.6g} rad, {excess:.3g} rad outside "
            f"psi{joint}_range [{low:g}, {high:g}] rad; {why}")

__dir__ = public_dir(__all__)
