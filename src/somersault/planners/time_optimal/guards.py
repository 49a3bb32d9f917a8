"""Planners layer, time-optimal method: the range it plans, checked before any solve.

A request outside it (a bound beyond :data:`FASTEST_JOINTS`, a motion longer
than :data:`LONGEST_MOTION`, a target behind a drift the limbs cannot undo)
is refused with a message in the request's own units.
"""

from __future__ import annotations



from ..._namespace import public_dir
from ...body import Body
from ...errors import (MODULO_2PI_HINT, InvalidInputError, UnreachableTargetError)
from ...dynamics import reaction_bound

__all__ = ["WORKING_SPEED", "FASTEST_JOINTS", "LONGEST_MOTION", "REACTION_MARGIN",
           "working_scale"]


WORKING_SPEED = 4.0
"""rad/s: the one speed bound the method plans with; every request is planned as the
equivalent problem at it.

θ's drift is linear in P0, so (u_max, P0) and (u_max / c, P0 / c) are one
problem, its time stretched by c: with c = u_max / WORKING_SPEED the method
solves the working problem (WORKING_SPEED, P0 / c), in time τ = c·t (time
in units of 4 / u_max, which is u_max·t / 4), and lands the answer at the
request's bound. So one set of grids, steps and tolerances, in working
seconds (:data:`~.pipeline.COARSE_INTERVAL`, :data:`~.pipeline.FINE_INTERVAL`,
the shooting's steps), serves every speed bound, and the same request at
c·u_max and c·P0 takes exactly T / c. 4 rad/s is the paper's bound, at which
the grids were set."""

FASTEST_JOINTS = 1e3
"""rad/s: the largest u_max the method plans with.

Planned directly, the paper's dive at 1e4 rad/s stalled fatrop's restoration
phase for minutes. Through :data:`WORKING_SPEED` it plans, but the faster the
joints against the drift, the slower the working problem's drift P0 / c and
the longer and more intricate its motion: the paper's dive takes 33 s to plan
at 1e3 rad/s (working T 10.3 s); at 1e4 one run took 80 s, another had not
finished after 13 minutes. (A cat, P0 = 0, is the same problem at any bound,
but a bound on the ratio |P0| / u_max alone would not do: a cat turning far
needs as many joint cycles as a weak drift.)"""

LONGEST_MOTION = 30.0
"""s: the longest motion the method plans, in the working problem (u_max·T <= 120 rad).

Measured in the working problem (see :data:`WORKING_SPEED`): checked before
any solve against the joints' travel at its bound and (without
``modulo_2pi``) the target angle at the fastest the body can turn, and
against the basin search's 8-interval T before the finer multi-starts (at 30 s,
150 intervals, and the last one 300: the grids' sizes stay bounded)."""

def working_scale(u_max: float) -> float:
    """c = u_max / :data:`WORKING_SPEED`: the request's bound over the working problem's.

    The working problem is (u_max / c, P0 / c), its time c times the
    request's. For callers of :func:`transcribe` that want its grids to see
    the problem as :func:`plan_time_optimal` does.
    """
    return u_max / WORKING_SPEED


def _check_scale(body: Body, x0, target, u_max: float, momentum: float, scale: float,
                 modulo_2pi: bool) -> None:
    """InvalidInputError for a request outside the method's range.

    ``u_max`` above :data:`FASTEST_JOINTS`; or a target so far from the start
    that any motion to it lasts longer than :data:`LONGEST_MOTION` in the
    working problem (``u_max / scale``, see :data:`WORKING_SPEED`): the
    joints' travel over u_max, or (without ``modulo_2pi``) the target angle
    over the fastest the body can turn, |P0| / I_min + u_max · max(|γ2| + |γ3|)
    (:func:`~somersault.dynamics.reaction_bound`, times :data:`REACTION_MARGIN`).
    """
    if u_max > FASTEST_JOINTS:
        raise InvalidInputError("u_max", u_max,
                                f"must be <= {FASTEST_JOINTS:g} rad/s for the time-optimal method; "
                                f"faster joints make its motions slow to find")
    # The durations in the working problem's seconds (u_max / scale, P0 / scale).
    travel = _joint_travel(x0, target)
    reasons = [(travel / (u_max / scale),
                f"its joints need >= {{duration}} to travel {travel:.3g} rad")]
    if not modulo_2pi:
        turn = abs(target[2] - x0[2])
        fastest = abs(momentum) / body.inertia_range[0] + _limbs_rate(body, u_max)
        working = abs(momentum / scale) / body.inertia_range[0] + _limbs_rate(body,
                                                                             u_max / scale)
        reasons.append((turn / working, f"its body needs >= {{duration}} to turn {turn:.3g} rad "
                                        f"at <= {fastest:.4g} rad/s"))
    needed, why = max(reasons, key=lambda reason: reason[0])
    if needed > LONGEST_MOTION:
        raise InvalidInputError("target", tuple(target),
                                f"is too far from x0 for the time-optimal method, which plans "
                                f"motions of up to {LONGEST_MOTION:g} s at {u_max / scale:g} "
                                f"rad/s: {why.format(duration=_duration(needed, u_max, scale))}")


def _joint_travel(x0, target) -> float:
    """rad: the larger joint's travel from ``x0``'s posture to ``target``'s."""
    return max(abs(target[0] - x0[0]), abs(target[1] - x0[1]))


def _limbs_rate(body: Body, u_max: float) -> float:
    """rad/s: the most the limbs can turn the body, u_max · max(|γ2| + |γ3|), 1 % added."""
    return u_max * reaction_bound(body) * REACTION_MARGIN


def _duration(work: float, u_max: float, scale: float) -> str:
    """A working problem's duration in a message: the request's seconds, the working ones beside."""
    if scale == 1.0:
        return f"{work:.3g} s"
    return f"{work / scale:.3g} s ({work:.3g} s at the working u_max = {u_max / scale:g} rad/s)"


REACTION_MARGIN = 1.01
"""The factor on :func:`~somersault.dynamics.reaction_bound` in :func:`_check_drift_reach`.

The bound is a maximum found on a grid and polished; the factor keeps a
peak between grid points from making a reachable target look out of reach."""


def _check_drift_reach(body: Body, x0, target, u_max: float, momentum: float) -> None:
    """UnreachableTargetError where the drift outruns anything the limbs can do.

    θ̇ = γ1 + γ2 u1 + γ3 u2 with γ1 = P0 / I(ψ): its sign is P0's whenever
    |P0| / I_max > u_max · max(|γ2| + |γ3|), and then the body turns at
    least that difference (rad/s) the drift's way, for as long as the
    joints need to reach the target's posture (at least their travel over
    u_max). A target angle behind that is out of reach of every motion, with
    no solve. (With ``modulo_2pi`` a shift by whole turns can always put the
    target ahead far enough: not checked.)
    """
    if momentum == 0.0:
        return
    drift = abs(momentum) / body.inertia_range[1]
    reaction = _limbs_rate(body, u_max)
    slowest = drift - reaction
    if slowest <= 0.0:
        return
    sign = 1.0 if momentum > 0 else -1.0
    ahead = sign * (target[2] - x0[2])
    joints = _joint_travel(x0, target) / u_max
    if ahead < slowest * joints:
        way, back = ("forwards", "backwards") if momentum > 0 else ("backwards", "forwards")
        where = (f"the target angle lies {-ahead:.4g} rad {back}" if ahead < 0.0 else
                 f"in the >= {joints:.4g} s its joints need it turns >= "
                 f"{slowest * joints:.4g} rad, past the target angle {ahead:.4g} rad {way}")
        raise UnreachableTargetError(
            f"no motion with |u| <= u_max = {u_max:g} rad/s reaches the target: at P0 = "
            f"{momentum:g} kg·m²/s the body always turns {way}, at >= {slowest:.4g} rad/s, and "
            f"{where}; {MODULO_2PI_HINT}")


__dir__ = public_dir(__all__)
