"""Reachability by the two-switch plan, decided independently: a scan of eq. (34) by quadrature.

Targets are drawn on both sides of the drift. For each order of the last two arcs (s = −1,
"-+": η2 <= min(η1, 0); s = +1, "+-": η2 >= max(η1, 0)), the test decides from eq. (2)
alone whether eq. (34),

    r(η) = ∫_0^η [dθ/dη|_{u=s·u_m} − dθ/dη|_{u=−s·u_m}] dξ − (h_s(η1) − q3(t1)) = 0,

has a root on that order's side of its bound, and checks that the planner offers exactly the
orders that have one: an ``UnreachableTargetError`` only where neither has, and every plan it
returns lands in the independent simulation.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import event, given, note, settings
from scipy.integrate import quad

from somersault import UnreachableTargetError, plan
from somersault.dynamics import body_rate
from somersault.planners.bang_bang import LONGEST_PLAN, WIDEST_SWEEP

from .strategies import dive_problems
from .test_properties import _h_by_quad, _landing_tolerance, _simulated

#: Steps per turn of η of the scan, and Gauss–Legendre nodes per step.
#:
#: Between two scan points a and b the residual r moves by at most L·(b − a), L the largest
#: |dr/dη| (the largest |gap| below), so a root inside [a, b] needs |r(a)| + |r(b)| <= L·(b − a)
#: when r(a) and r(b) have one sign. Every step where that cannot be excluded is scanned
#: again, STEPS times finer, down to 2π/STEPS⁴ ≈ 1e-10 rad: "no root" below is a proof up to
#: the quadrature's rounding, not a sample. With 512 steps a turn (0.012 rad) and slopes L
#: from 0.07 to 343 over the drawn problems, a step is left open only where |r| is below
#: L·0.012 (at most about 4 rad); a few percent of the scans refine one level.
STEPS = 512
NODES, WEIGHTS = np.polynomial.legendre.leggauss(8)
DEPTH = 4


def _phase_one(body, x0, target, u_max, momentum):
    """Phase 1 from kinematics alone: joints at ±u_m towards each other until q1 = q2.

    Returns its duration t1, η1 = η(t1) and q3(t1) (θ by adaptive quadrature of eq. 2).
    """
    q1, q2 = x0[0] - target[0], x0[1] - target[1]
    u = np.array([u_max, -u_max]) if q2 > q1 else np.array([-u_max, u_max])
    t1 = abs(q2 - q1) / (2.0 * u_max)

    def rate(t):
        x = np.array([x0[0] + u[0] * t, x0[1] + u[1] * t, 0.0])
        return float(body_rate(body, x, u, momentum))
    rotation = quad(rate, 0.0, t1, epsabs=1e-14, epsrel=1e-13, limit=500)[0] if t1 else 0.0
    return t1, 0.5 * (q1 + q2), x0[2] - target[2] + rotation


class _Gap:
    """d/dη of h_s − h_{−s} along the surface through the target joints, from eq. (2)."""

    def __init__(self, body, phi, momentum, u_max, s):
        self.body, self.phi, self.momentum = body, np.asarray(phi, dtype=float), momentum
        self.u = s * u_max

    def __call__(self, xi):
        xi = np.asarray(xi, dtype=float)
        x = np.stack([self.phi[0] + xi, self.phi[1] + xi, np.zeros_like(xi)], axis=-1)
        ahead = body_rate(self.body, x, np.array([self.u, self.u]), self.momentum)
        back = body_rate(self.body, x, np.array([-self.u, -self.u]), self.momentum)
        return ahead / self.u - back / -self.u

    def steps(self, a, b, count):
        """Points a … b in ``count`` steps, the gap's integral over each step (8-point
        Gauss–Legendre), the largest |gap| sampled and the samples (count, 8)."""
        edges = np.linspace(a, b, count + 1)
        half = 0.5 * (edges[1:] - edges[:-1])
        nodes = 0.5 * (edges[1:] + edges[:-1])[:, None] + half[:, None] * NODES
        values = self(nodes)
        return edges, half * (values @ WEIGHTS), np.max(np.abs(values)), values


def _scan(gap, a, r_a, b, r_b, slope, depth):
    """'root', 'none' or 'undecided' for r on [a, b] (r_a, r_b its values at the ends)."""
    edges, pieces, _, _ = gap.steps(a, b, STEPS)
    r = r_a + np.concatenate([[0.0], np.cumsum(pieces)])
    r[-1] = r_b
    if np.any(r == 0.0) or np.any(np.sign(r[:-1]) != np.sign(r[1:])):
        return "root"
    open_steps = np.flatnonzero(np.abs(r[:-1]) + np.abs(r[1:]) <= slope * abs(edges[1] - edges[0]))
    if open_steps.size == 0:
        return "none"
    if depth == DEPTH:
        return "undecided"
    verdicts = {_scan(gap, edges[i], r[i], edges[i + 1], r[i + 1], slope, depth + 1)
                for i in open_steps}
    return "root" if "root" in verdicts else "undecided" if "undecided" in verdicts else "none"


def _reachable(body, x0, target, u_max, momentum, s):
    """True/False: eq. (34) has/has not a root on order s's side; None: undecided or out of
    the planner's accepted span (longer than LONGEST_PLAN, wider than WIDEST_SWEEP)."""
    t1, eta1, q3_t1 = _phase_one(body, x0, target, u_max, momentum)
    phi = target[:2]
    gap = _Gap(body, phi, momentum, u_max, s)
    R = _h_by_quad(body, phi, momentum, s * u_max, eta1) - q3_t1
    bound = min(eta1, 0.0) if s < 0 else max(eta1, 0.0)
    far = bound + s * 2.0 * math.pi
    r_bound = quad(gap, 0.0, bound, epsabs=1e-13, epsrel=1e-13, limit=1000)[0] - R
    edges, pieces, largest, values = gap.steps(bound, far, STEPS)
    # The gap is smooth at this resolution: neighbouring samples (4096 a turn) differ by
    # under 10 % of the largest, so between them it cannot exceed 1.5 × the largest sample.
    assert np.max(np.abs(np.diff(values.ravel()))) <= 0.1 * largest
    slope = 1.5 * largest
    turn = float(np.sum(pieces))  # ∫ of the gap over one turn, in the direction s
    # The scan's quadrature against scipy's adaptive one over the same turn.
    reference = quad(gap, bound, far, epsabs=1e-13, epsrel=1e-13, limit=1000)[0]
    assert abs(turn - reference) <= 1e-9 * (1.0 + abs(reference))
    r_far = r_bound + turn
    verdict = "root" if r_bound == 0.0 else _scan(gap, bound, r_bound, far, r_far, slope, 1)
    note(f"order {s:+d}: r(bound) = {r_bound:.6g}, over one turn {turn:.6g}, {verdict}")
    if verdict == "undecided":
        return None
    turns = 1.0
    if verdict == "none":
        # r(η + 2πs) = r(η) + turn (the posture is 2π-periodic in η): past the first turn
        # r keeps its sign if the turn adds to it, and reaches zero otherwise.
        if np.sign(turn) == np.sign(r_bound) or turn == 0.0:
            return False
        turns += math.ceil(max(abs(r_bound), abs(r_far)) / abs(turn))
    sweep = abs(bound) + 2.0 * math.pi * turns  # |η2| is at most this
    if sweep > 0.01 * WIDEST_SWEEP or t1 + (abs(eta1) + 2.0 * sweep) / u_max > 0.01 * LONGEST_PLAN:
        return None
    return True


@settings(max_examples=40)
@given(problem=dive_problems(both_sides=True))
def test_a_target_is_refused_exactly_when_eq_34_has_no_root_and_every_plan_lands(problem):
    body, x0, target, u_max, momentum = problem
    try:
        p = plan(body, x0, target, u_max=u_max, momentum=momentum)
    except UnreachableTargetError:
        p = None
    offered = set() if p is None else {c.sequence for c in (p, *p.alternatives)}
    ahead = (target[2] - x0[2]) * momentum > 0
    event(f"target {'ahead of' if ahead else 'behind'} the drift, "
          f"{'refused' if p is None else 'planned'}")
    for s, sequence in ((-1, "-+"), (1, "+-")):
        reachable = _reachable(body, x0, target, u_max, momentum, s)
        if reachable is None:
            event("an order undecided by the scan")
            continue
        assert (sequence in offered) == reachable, (sequence, offered)
    if p is not None:
        note(f"plan: {p}")
        result = _simulated(body, x0, p, momentum)
        assert np.max(np.abs(result.final_error)) <= _landing_tolerance(result)
