"""Property-based checks of the two-switch plan over random bodies, momenta and postures."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import event, given, note, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.optimize import brentq

from somersault import UnreachableTargetError, plan, simulate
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

    def residual(eta):
        return (_h_by_quad(p.body, phi, p.momentum, u_first, eta)
                - _h_by_quad(p.body, phi, p.momentum, -u_first, eta) - R)

    bound = min(p.eta1, 0.0) if s < 0 else max(p.eta1, 0.0)
    near, far = bound, bound + s * 2.0 * math.pi
    if residual(near) == 0.0:
        return near
    while np.sign(residual(far)) == np.sign(residual(near)):
        near, far = far, far + s * 2.0 * math.pi
    return brentq(residual, near, far, xtol=1e-14, rtol=1e-15)


def _plan_or_none(problem, modulo_2pi=False):
    body, x0, target, u_max, momentum = problem
    try:
        return plan(body, x0, target, u_max=u_max, momentum=momentum, modulo_2pi=modulo_2pi)
    except UnreachableTargetError:
        return None


@settings(max_examples=150)
@given(problem=dive_problems())
def test_every_plan_that_exists_lands_on_its_target_in_simulation(problem):
    p = _plan_or_none(problem)
    if p is None:
        return
    body, x0, target, u_max, momentum = problem
    note(f"plan: {p}")
    event(f"region {p.region}, order {p.sequence}")
    result = simulate(body, x0, p, momentum=momentum)
    assert np.max(np.abs(result.final_error)) <= 1e-8
    np.testing.assert_allclose(p.x(result.t), result.x, rtol=0, atol=1e-8)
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
def test_modulo_2pi_always_plans_and_lands(problem):
    p = _plan_or_none(problem, modulo_2pi=True)
    body, x0, target, u_max, momentum = problem
    assert (p.target[2] - target[2]) / (2 * math.pi) == pytest.approx(p.turns, abs=1e-12)
    fixed = _plan_or_none(problem)
    if fixed is not None:
        assert p.T <= fixed.T + 1e-12
    result = simulate(body, x0, p, momentum=momentum)
    assert np.max(np.abs(result.final_error)) <= 1e-8


@settings(max_examples=60)
@given(body=bodies(), momentum=momenta(), u_max=st.floats(0.5, 10.0),
       state=st.tuples(st.floats(-3, 3), st.floats(-3, 3), st.floats(-10, 10)))
def test_a_state_already_at_its_target_gives_T_zero(body, momentum, u_max, state):
    p = plan(body, state, state, u_max=u_max, momentum=momentum)
    assert p.T == 0.0


@settings(max_examples=60)
@given(problem=dive_problems())
def test_the_faster_order_is_returned(problem):
    p = _plan_or_none(problem)
    if p is None:
        return
    assert all(p.T <= alternative.T for alternative in p.alternatives)
    for candidate in (p, *p.alternatives):
        s = candidate.first_direction
        bound = min(candidate.eta1, 0.0) if s < 0 else max(candidate.eta1, 0.0)
        assert s * (candidate.eta2 - bound) >= 0.0
        assert candidate.T == pytest.approx(
            candidate.t1 + (abs(candidate.eta1 - candidate.eta2) + abs(candidate.eta2))
            / candidate.u_max, rel=1e-14)
