"""Every method's result is a somersault.Plan with one contract."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from somersault import Body, InvalidInputError, Plan, plan, simulate, verify
from somersault.controls import Arc
from somersault.dive import Dive, Flight, plan_dive

X0, TARGET = (-0.5, 0.0, -math.pi / 2), (0.0, 0.0, 2.5 * math.pi)
COMMON = ("method", "T", "x0", "target", "turns", "momentum", "u_max", "arcs")


@pytest.fixture(scope="module", params=["bang-bang", "min-effort", "time-optimal", "dive"])
def any_plan(request):
    body = Body.nam2003()
    if request.param == "dive":  # the paper's dive off 10 m, at reduced joint speed
        return plan_dive(Dive(body, 70.0, 4.0, Flight(takeoff_velocity=6.0, drop=10.0)))
    if request.param == "min-effort":
        return plan(body, X0, TARGET, u_max=4.0, momentum=70.0, method="min-effort",
                    final_time=2.0, intervals=30)
    if request.param == "time-optimal":  # a short motion: the falling cat turning half a radian
        return plan(body, (0.0, 0.0, 0.0), (0.0, 0.0, 0.5), u_max=4.0, momentum=0.0,
                    method="time-optimal")
    return plan(body, X0, TARGET, u_max=4.0, momentum=70.0)


def test_every_result_is_a_plan_with_the_common_fields(any_plan):
    assert isinstance(any_plan, Plan)
    arcs = any_plan.arcs
    assert all(isinstance(arc, Arc) for arc in arcs)
    assert arcs[0].t_start == 0.0 and arcs[-1].t_end == pytest.approx(any_plan.T, abs=1e-12)
    for before, after in zip(arcs, arcs[1:]):
        assert after.t_start == pytest.approx(before.t_end, abs=1e-12)
    assert any_plan.u(0.5 * any_plan.T).shape == (2,)
    np.testing.assert_allclose(any_plan.x(0.0), any_plan.x0, atol=1e-12)
    np.testing.assert_allclose(any_plan.x(any_plan.T), any_plan.target, atol=1e-7)


def test_the_summary_has_the_common_keys_and_is_json(any_plan):
    summary = any_plan.summary()
    assert tuple(summary)[:len(COMMON)] == COMMON
    assert summary["method"] == any_plan.method and summary["T"] == any_plan.T
    assert len(summary["arcs"]) == len(any_plan.arcs)
    assert json.loads(json.dumps(summary))["u_max"] == any_plan.u_max


def test_str_shows_the_rows(any_plan):
    text = str(any_plan)
    assert text.splitlines()[0].split() == ["method", any_plan.method]
    assert f"{any_plan.T:.6f}" in text and "target [rad]" in text
    assert len(text.splitlines()) == len(any_plan.rows())


def test_simulate_takes_the_plan_alone(any_plan):
    alone = any_plan.simulate()
    spelled_out = simulate(any_plan.body, any_plan.x0, any_plan, momentum=any_plan.momentum)
    np.testing.assert_allclose(alone.x[-1], spelled_out.x[-1], rtol=0, atol=1e-12)
    assert alone.max_final_error <= 1e-7
    np.testing.assert_allclose(simulate(any_plan).final_error, alone.final_error, atol=1e-12)


def test_verify_takes_the_plan_alone():
    pytest.importorskip("mujoco")
    two_switch = plan(Body.nam2003(), X0, TARGET, u_max=4.0, momentum=70.0)
    alone, spelled_out = two_switch.verify(), verify(two_switch.body, two_switch)
    np.testing.assert_allclose(alone.final_error, spelled_out.final_error, rtol=0, atol=1e-12)
    assert abs(alone.theta_error) <= 2e-5
    for by_name in (verify(plan=two_switch), verify(two_switch.body, plan=two_switch),
                    verify(body=two_switch.body, plan=two_switch)):
        np.testing.assert_allclose(by_name.final_error, alone.final_error, rtol=0, atol=1e-12)


@pytest.mark.parametrize("call, field", [
    (lambda p: simulate(p, p.x0), "x0"),
    (lambda p: simulate(p, momentum=70.0), "momentum"),
    (lambda p: simulate(p.body, p.x0, p), "momentum"),
    (lambda p: simulate(p.body, control=p, momentum=70.0), "x0"),
    (lambda p: simulate("a plan"), "body"),
    (lambda p: verify(p, p), "body"),
    (lambda p: verify(p.body, p, p), "args"),
    (lambda p: verify(Body.nam2003(), "a plan"), "plan"),
    (lambda p: verify(Body(M=50.0, m1=10.0, m2=20.0, l1=0.5, l2=0.5, r=0.3, J=1.0, J1=0.3,
                           J2=0.6), p), "body"),
])
def test_simulate_and_verify_name_what_is_wrong(call, field):
    two_switch = plan(Body.nam2003(), X0, TARGET, u_max=4.0, momentum=70.0)
    with pytest.raises(InvalidInputError) as info:
        call(two_switch)
    assert info.value.field == field
