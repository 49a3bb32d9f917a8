"""Property-based checks of the two-switch plan over random bodies, momenta and postures."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import event, example, given, note, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.optimize import brentq

from somersault import Body, UnreachableTargetError, plan, simulate
from somersault.dynamics import body_rate

from .strategies import bodies, dive_problems, momenta


def _h_by_quad(body, phi, momentum, u, eta):
    """∫_0^η dq3/dη along an arc with both joints at rate u, straight from eq. (2)."""
    def slope(p):
        x = np.array([phi[0] + p, phi[1] + p, 0.0])
        return float(body_rate(body, x, np.array([u, u]), momentum)) / u
    return quad(slope, 0.0, eta, epsabs=1e-13, epsrel=1e-13, limit=1000)[0]


def _q3_t1_by_quad(p):
    """q3(t1) from an adaptive quadrature of phase 1 (independent of the planner's rule)."""
    u = np.array(p.phase_one_input)
    x0 = np.array(p.x0)

    def rate(t):
        return float(body_rate(p.body, np.array([x0[0] + u[0] * t, x0[1] + u[1] * t, 0.0]), u,
                               p.momentum))
    rotation = quad(rate, 0.0, p.t1, epsabs=1e-14, epsrel=1e-13, limit=500)[0] if p.t1 else 0.0
    return x0[2] - p.target[2] + rotation


def _eta2_by_brentq(p):
    """Root of eq. (34), h_s(η) − h_{−s}(η) = h_s(η1) − q3(t1), on the plan's side of its bound."""
    s = p.first_direction
    phi = p.target[:2]
    u_first = s * p.u_max
    R = _h_by_quad(p.body, phi, p.momentum, u_first, p.eta1) - _q3_t1_by_quad(p)
    both = np.array([[u_first, u_first], [-u_first, -u_first]])

    def gap(xi):  # d/dη of h_s − h_{−s}: both arcs' slopes dθ/dη from eq. (2) in one call
        x = np.array([phi[0] + xi, phi[1] + xi, 0.0])
        rates = body_rate(p.body, x, both, p.momentum)
        return float(rates[0] / u_first - rates[1] / -u_first)

    def integral(start, eta):
        return quad(gap, start, eta, epsabs=1e-13, epsrel=1e-13, limit=1000)[0]

    bound = min(p.eta1, 0.0) if s < 0 else max(p.eta1, 0.0)
    near, far = bound, bound + s * 2.0 * math.pi
    at_near = integral(0.0, near) - R  # the residual at near; brentq integrates from there
    if at_near == 0.0:
        return near

    def residual(eta):
        return at_near + integral(near, eta)

    while np.sign(residual(far)) == np.sign(at_near):
        near, at_near, far = far, residual(far), far + s * 2.0 * math.pi
    return brentq(residual, near, far, xtol=1e-14, rtol=1e-15)


def _plan_or_none(problem, modulo_2pi=False):
    body, x0, target, u_max, momentum = problem
    try:
        return plan(body, x0, target, u_max=u_max, momentum=momentum, modulo_2pi=modulo_2pi)
    except UnreachableTargetError:
        return None


def _simulated(body, x0, p, momentum):
    """The independent simulation, as accurate as DOP853 allows (rtol 3e-14, atol 1e-16).

    At the default rtol (1e-13) its own error adds up over long motions: on
    the 28.9 s motion below (a slow drift, P0 = -5) it misses by 3.3e-8 rad,
    at 3e-14 by 8e-12. On a 71.6 s motion (joints travelling 250 rad), rtol 3e-14 with
    atol 1e-15 misses by 2.2e-8 rad, with atol 1e-16 by 2.9e-12: the plans land, the
    simulation at its default tolerances cannot tell to 1e-8 over such motions.
    """
    return simulate(body, x0, p, momentum=momentum, rtol=3e-14, atol=1e-16)


def _landing_tolerance(result) -> float:
    """1e-8 rad, plus 1e-10 of the largest angle the motion reaches.

    Double-precision integration over ~10⁴ steps resolves an angle to about
    1e-10 of its size: on a 115.7 s motion (Hypothesis, seed 25) θ reaches
    300 rad and the plan and its simulation differ by 1.2e-8 rad (4e-11 of
    it). Motions of a few turns keep 1e-8 to within a few percent.
    """
    return 1e-8 + 1e-10 * float(np.max(np.abs(result.x)))


LONG_SLOW_MOTION = (  # found by Hypothesis in a fresh clone (no example database)
    Body(M=68.875, m1=27.3984375, m2=37.70511424905145, l1=0.5, l2=0.728998783454633,
         r=0.20949369793983108, J=3.0, J1=0.015625, J2=0.0),
    (-0.7987731507113939, -0.5803515301248303, 0.5), (0.0, 0.001953125, -4.5),
    9.706412279866257, -5.0)
LONG_SPINNING_JOINTS = (  # found by Hypothesis (seed 25): 71.6 s, the joints travel 250 rad
    Body(M=5.0, m1=7.0, m2=18.0, l1=1.125, l2=1.40625, r=0.333984375, J=1.0, J1=1.0,
         J2=0.4375), (-1.5, 1.40625, 0.0), (0.0, 0.0, 10.0), 7.0, 5.0)


@settings(max_examples=150)
@given(problem=dive_problems())
@example(problem=LONG_SLOW_MOTION)
@example(problem=LONG_SPINNING_JOINTS)
def test_every_plan_that_exists_lands_on_its_target_in_simulation(problem):
    p = _plan_or_none(problem)
    if p is None:
        return
    body, x0, target, u_max, momentum = problem
    note(f"plan: {p}")
    event(f"region {p.region}, order {p.sequence}")
    result = _simulated(body, x0, p, momentum)
    assert np.max(np.abs(result.final_error)) <= _landing_tolerance(result)
    np.testing.assert_allclose(p.x(result.t), result.x, rtol=0, atol=_landing_tolerance(result))
    # Bang-bang throughout: every input is at ±u_max (or 0 in an empty phase 1).
    assert np.all(np.isin(np.abs(result.u), [0.0, u_max]))


@settings(max_examples=40)
@given(problem=dive_problems())
def test_eta2_agrees_with_root_finding_on_eq_34(problem):
    p = _plan_or_none(problem, modulo_2pi=True)
    assert p is not None  # with whole-turn shifts allowed every target is reachable
    for candidate in (p, *p.alternatives):
        assert candidate.eta2 == pytest.approx(_eta2_by_brentq(candidate), rel=0, abs=1e-10)


@settings(max_examples=60)
@given(problem=dive_problems())
@example(problem=LONG_SLOW_MOTION)
def test_modulo_2pi_always_plans_and_lands(problem):
    p = _plan_or_none(problem, modulo_2pi=True)
    body, x0, target, u_max, momentum = problem
    assert (p.target[2] - target[2]) / (2 * math.pi) == pytest.approx(p.turns, abs=1e-12)
    fixed = _plan_or_none(problem)
    if fixed is not None:
        assert p.T <= fixed.T + 1e-12
    result = _simulated(body, x0, p, momentum)
    assert np.max(np.abs(result.final_error)) <= _landing_tolerance(result)


@settings(max_examples=60)
@given(body=bodies(), momentum=momenta(), u_max=st.floats(0.5, 10.0),
       state=st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-10, 10)))
def test_a_state_already_at_its_target_gives_T_zero(body, momentum, u_max, state):
    p = plan(body, state, state, u_max=u_max, momentum=momentum)
    assert p.T == 0.0


@settings(max_examples=40)
@given(problem=dive_problems())
def test_the_faster_order_is_returned_and_the_slower_lands_too(problem):
    p = _plan_or_none(problem)
    event("refused" if p is None else f"{len(p.alternatives)} alternative(s)")
    if p is None or not p.alternatives:
        return
    body, x0, target, u_max, momentum = problem
    (alternative,) = p.alternatives
    assert {p.sequence, alternative.sequence} == {"-+", "+-"}
    note(f"alternative: {alternative}")
    # The alternative is a plan in its own right: its arcs, simulated over (0, T), land on
    # the requested target, so that its T is a true duration to compare the returned one with.
    result = _simulated(body, x0, alternative, momentum)
    assert np.max(np.abs(result.final_state - np.array(target))) <= _landing_tolerance(result)
    assert p.T <= alternative.T
