"""The paper's two-switch plan: printed numbers, simulation, regions, orders, errors."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import somersault
from somersault import (Body, InvalidInputError, NoDriftError, UnreachableTargetError, plan,
                        simulate)
from somersault.paper import EXAMPLE, compare_with_paper
from somersault.planners.bang_bang import WIDEST_SWEEP, initial_region, two_switch_time

X0 = EXAMPLE.x0
TARGET = EXAMPLE.target


def test_the_papers_switching_times_to_the_printed_digits(paper_plan):
    assert paper_plan.sequence == "-+"
    assert round(paper_plan.t1, 4) == 0.0625
    assert round(paper_plan.t2, 4) == 0.9628
    assert round(paper_plan.T, 4) == 1.9256
    assert paper_plan.region == 2  # "Let us assume the initial states lie in Reg. 2"
    # docs/paper-notes.md §5: T = 2 t2 is structural here, since u_m t1 = |η(t1)| = 0.25.
    assert paper_plan.eta1 == -0.25
    assert paper_plan.T == pytest.approx(2 * paper_plan.t2, rel=1e-14)


def test_the_fitted_inertia_range_reproduces_the_table():
    """J in [1.0537, 1.0545] kg·m² reproduces the table; the wider [1.0533, 1.0549] does not.

    At its ends T rounds to 1.9255 and 1.9257 (docs/paper-notes.md §5).
    """
    def table(J):
        body = dataclasses.replace(somersault.Body.nam2003(), J=J)
        p = plan(body, X0, TARGET, u_max=4.0, momentum=70.0)
        return round(p.t1, 4), round(p.t2, 4), round(p.T, 4)

    printed = (0.0625, 0.9628, 1.9256)
    for J in (1.0537, 1.054, 1.0545):
        assert table(J) == printed
    assert table(1.0533) == (0.0625, 0.9628, 1.9255)
    assert table(1.0549) == (0.0625, 0.9628, 1.9257)


def test_the_paper_example_simulates_onto_the_target(paper_plan, nam2003):
    result = simulate(nam2003, X0, paper_plan, momentum=70.0)
    assert np.max(np.abs(result.final_error)) <= 1e-9
    np.testing.assert_allclose(paper_plan.x(result.t), result.x, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(result.target, TARGET)


def test_compare_with_paper_agrees_on_every_row():
    _, _, rows = compare_with_paper()
    assert [row.quantity for row in rows] == ["t1", "t2", "T", "q1(T)", "q2(T)", "q3(T)"]
    assert all(row.agrees for row in rows)


def test_the_alternative_order_is_kept_and_slower(paper_plan, nam2003):
    (alternative,) = paper_plan.alternatives
    assert alternative.sequence == "+-"
    assert alternative.T > paper_plan.T
    assert alternative.eta2 >= max(alternative.eta1, 0.0)
    result = simulate(nam2003, X0, alternative, momentum=70.0)
    assert np.max(np.abs(result.final_error)) <= 1e-9


def test_input_is_piecewise_constant_and_vectorised(paper_plan):
    u_m = 4.0
    t1, t2, T = paper_plan.t1, paper_plan.t2, paper_plan.T
    np.testing.assert_array_equal(paper_plan.u(0.5 * t1), [u_m, -u_m])  # eq. (6), region 2
    np.testing.assert_array_equal(paper_plan.u(0.5 * (t1 + t2)), [-u_m, -u_m])
    np.testing.assert_array_equal(paper_plan.u(0.5 * (t2 + T)), [u_m, u_m])
    times = np.linspace(0.0, T, 11)
    assert paper_plan.u(times).shape == (11, 2)
    assert paper_plan.x(times).shape == (11, 3)
    assert paper_plan.x(0.3).shape == (3,)
    # Right-continuous at the switches; the state is continuous there.
    np.testing.assert_array_equal(paper_plan.u(t2), [u_m, u_m])
    before, after = paper_plan.x([t2 * (1 - 1e-12), t2])
    np.testing.assert_allclose(before, after, atol=1e-10)
    np.testing.assert_allclose(paper_plan.x(0.0), X0, atol=1e-15)
    np.testing.assert_allclose(paper_plan.x(T), TARGET, atol=1e-15)
    arcs = paper_plan.arcs
    assert [arc.kind for arc in arcs] == [("+", "-"), ("-", "-"), ("+", "+")]
    assert arcs[0].t_end == arcs[1].t_start == t1 and arcs[2].t_end == T


@pytest.mark.parametrize("t", [-1e-9, 2.0, math.nan])
def test_times_outside_the_plan_are_refused(paper_plan, t):
    with pytest.raises(InvalidInputError, match="t must lie in"):
        paper_plan.x(t)
    with pytest.raises(InvalidInputError, match="t must lie in"):
        paper_plan.u(t)


@pytest.mark.parametrize("q, region", [((0.1, 0.5), 1), ((-0.5, 0.1), 2), ((0.1, -0.5), 3),
                                       ((0.5, 0.1), 4), ((0.3, 0.3), 0), ((-0.3, 0.3), 1),
                                       ((0.3, -0.3), 4)])
def test_regions_of_fig_2(q, region):
    assert initial_region(*q) == region


@pytest.mark.parametrize("q12", [(0.1, 0.5), (-0.5, 0.1), (0.1, -0.5), (0.5, 0.1), (0.3, 0.3),
                                 (-0.3, 0.3), (0.3, -0.3)])
def test_every_region_reaches_the_target(nam2003, q12):
    target = (0.2, -0.3, 2.5 * math.pi)
    x0 = (target[0] + q12[0], target[1] + q12[1], -0.5 * math.pi)
    p = plan(nam2003, x0, target, u_max=4.0, momentum=70.0)
    direction = np.sign(q12[1] - q12[0])
    np.testing.assert_array_equal(p.phase_one_input, [direction * 4.0, -direction * 4.0])
    assert p.t1 == pytest.approx(abs(q12[1] - q12[0]) / 8.0)
    result = simulate(nam2003, x0, p, momentum=70.0)
    assert np.max(np.abs(result.final_error)) <= 1e-9


def test_negative_momentum_mirrors_the_motion(nam2003):
    forward = plan(nam2003, X0, TARGET, u_max=4.0, momentum=70.0)
    mirrored_x0 = tuple(-v for v in X0)
    mirrored_target = tuple(-v for v in TARGET)
    backward = plan(nam2003, mirrored_x0, mirrored_target, u_max=4.0, momentum=-70.0)
    assert backward.T == pytest.approx(forward.T, rel=1e-13)
    assert backward.sequence == ("+-" if forward.sequence == "-+" else "-+")
    times = np.linspace(0, forward.T, 50)
    np.testing.assert_allclose(backward.x(times), -forward.x(times), atol=1e-12)
    result = simulate(nam2003, mirrored_x0, backward, momentum=-70.0)
    assert np.max(np.abs(result.final_error)) <= 1e-9


def test_a_state_at_its_target_needs_no_time(nam2003):
    p = plan(nam2003, (0.4, -0.2, 1.0), (0.4, -0.2, 1.0), u_max=4.0, momentum=70.0)
    assert p.T == 0.0 and p.t1 == 0.0 and p.t2 == 0.0
    result = simulate(nam2003, p.x0, p, momentum=70.0)
    np.testing.assert_array_equal(result.final_error, 0.0)


def test_a_target_behind_the_drift_is_unreachable_and_the_message_says_what_helps(nam2003):
    # Half a turn *against* the momentum.
    with pytest.raises(UnreachableTargetError) as info:
        plan(nam2003, (0.0, 0.0, 0.0), (0.0, 0.0, -math.pi), u_max=4.0, momentum=70.0)
    message = str(info.value)
    assert "not reachable by a two-switch plan" in message
    assert "larger theta" in message
    assert "modulo_2pi=True" in message and "--modulo-2pi" in message
    assert "+1 turn(s)" in message


def test_modulo_2pi_picks_the_least_shift_and_the_fastest_order(nam2003):
    p = plan(nam2003, (0.0, 0.0, 0.0), (0.0, 0.0, -math.pi), u_max=4.0, momentum=70.0,
             modulo_2pi=True)
    assert p.turns == 1
    assert p.target[2] == pytest.approx(math.pi)
    assert p.requested_target[2] == pytest.approx(-math.pi)
    result = simulate(nam2003, p.x0, p, momentum=70.0)
    assert np.max(np.abs(result.final_error)) <= 1e-9
    # One turn fewer is infeasible for either order (that is the unreachable case above);
    # one turn more is slower.
    more = plan(nam2003, (0.0, 0.0, 0.0), (0.0, 0.0, 3 * math.pi), u_max=4.0, momentum=70.0)
    assert more.T > p.T
    # For a reachable target, modulo_2pi may pick a shift that is faster than the target itself.
    paper_mod = plan(nam2003, X0, TARGET, u_max=4.0, momentum=70.0, modulo_2pi=True)
    assert paper_mod.T <= plan(nam2003, X0, TARGET, u_max=4.0, momentum=70.0).T
    assert paper_mod.turns <= 0


def test_modulo_2pi_with_negative_momentum(nam2003):
    p = plan(nam2003, (0.0, 0.0, 0.0), (0.0, 0.0, math.pi), u_max=4.0, momentum=-70.0,
             modulo_2pi=True)
    assert p.turns == -1
    result = simulate(nam2003, p.x0, p, momentum=-70.0)
    assert np.max(np.abs(result.final_error)) <= 1e-9


def test_zero_momentum_is_refused_with_the_reason(nam2003):
    with pytest.raises(NoDriftError, match="no drift"):
        plan(nam2003, X0, TARGET, u_max=4.0, momentum=0.0)


@pytest.mark.parametrize("kwargs, field", [
    (dict(u_max=0.0), "u_max"), (dict(u_max=-4.0), "u_max"), (dict(u_max=math.inf), "u_max"),
    (dict(momentum=math.nan), "momentum"), (dict(x0=(0.0, math.nan, 0.0)), "x0[1]"),
    (dict(target=(0.0, 0.0, math.inf)), "target[2]"), (dict(x0=(0.0, 0.0)), "x0"),
    (dict(target=(0.0, 0.0, 0.0, 0.0)), "target"), (dict(x0="abc"), "x0"),
    (dict(method="fastest"), "method"), (dict(method=["bang-bang"]), "method"),
    (dict(momentum=True), "momentum"), (dict(u_max=True), "u_max"),
    (dict(modulo_2pi="yes"), "modulo_2pi"), (dict(x0={0.0, 1.0, 2.0}), "x0"),
    (dict(target={"a": 0.0, "b": 0.0, "c": 1.0}), "target"), (dict(x0=(0.0, True, 0.0)), "x0[1]"),
    (dict(x0=np.zeros((3, 1))), "x0"), (dict(target=(0.0, 0.0, 1e300)), "target[2]"),
    (dict(x0=(-2e6, 0.0, 0.0)), "x0[0]"), (dict(speed=3.0), "speed"),
    (dict(method="min-effort", final_time=2.0, intervals=1), "intervals"),
    (dict(method="min-effort", final_time=2.0, intervals=10.5), "intervals"),
    (dict(method="time-optimal", seed=-1), "seed"), (dict(momentum=1e308), "momentum"),
    (dict(u_max=1e-308), "u_max"), (dict(u_max=1e300), "u_max"),
    (dict(final_time=1e300), "final_time"), (dict(u_max=np.bool_(True)), "u_max"),
    (dict(u_max="4"), "u_max"), (dict(momentum="70"), "momentum"),
    (dict(x0=("-0.5", 0.0, 0.0)), "x0[0]"),
    (dict(x0=np.array([True, False, True])), "x0"), (dict(x0=np.array([1j, 0.0, 0.0])), "x0"),
    (dict(x0=(np.complex128(1j), 0.0, 0.0)), "x0[0]"),
])
def test_bad_arguments_name_the_field(nam2003, kwargs, field):
    arguments = dict(x0=X0, target=TARGET, u_max=4.0, momentum=70.0)
    arguments.update(kwargs)
    with pytest.raises(InvalidInputError) as info:
        plan(nam2003, **arguments)
    assert info.value.field == field
    assert str(info.value).startswith(field)


def test_the_angle_limit_is_inclusive_and_a_generator_is_a_vector(nam2003):
    # 1e6 rad is accepted (then refused as a day-long plan, for its own reason).
    with pytest.raises(UnreachableTargetError):
        plan(nam2003, X0, (0.0, 0.0, 1e6), u_max=4.0, momentum=70.0)
    result = plan(nam2003, (v for v in X0), iter(TARGET), u_max=4.0, momentum=70.0)
    assert round(result.T, 4) == 1.9256


def test_numpy_vectors_and_scalars_are_numbers(nam2003):
    result = plan(nam2003, np.asarray(X0), np.asarray(TARGET),
                  u_max=np.float64(4.0), momentum=np.int64(70))
    assert round(result.T, 4) == 1.9256


def test_a_registered_method_takes_its_own_keyword_options(nam2003):
    def echo(body, x0, target, u_max, momentum, modulo_2pi=False, tolerance=1e-3):
        return tolerance

    somersault.planners.register("echo")(echo)
    try:
        assert plan(nam2003, X0, TARGET, u_max=4.0, momentum=70.0, method="echo",
                    tolerance=1e-6) == 1e-6
        with pytest.raises(InvalidInputError, match=r"it takes \['tolerance'\]") as info:
            plan(nam2003, X0, TARGET, u_max=4.0, momentum=70.0, method="echo", speed=1.0)
        assert info.value.field == "speed"
    finally:
        del somersault.planners.METHODS["echo"]


def test_body_must_be_a_body():
    with pytest.raises(InvalidInputError, match="body"):
        plan("nam2003", X0, TARGET, u_max=4.0, momentum=70.0)


def test_plan_is_frozen(paper_plan):
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper_plan.T = 1.0  # type: ignore[misc]


@pytest.mark.parametrize("momentum, u_max", [(1e-15, 4.0), (1e-10, 1e6), (1e-13, 4.0),
                                             (-1e-20, 1e-6), (1e-300, 1e6)])
@pytest.mark.parametrize("modulo_2pi", [False, True])
def test_a_drift_too_weak_for_any_plan_is_refused(nam2003, momentum, u_max, modulo_2pi):
    """Tiny but nonzero momenta: the target is out of reach for a day, or no shift reaches it."""
    with pytest.raises(UnreachableTargetError) as info:
        plan(nam2003, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), u_max=u_max, momentum=momentum,
             modulo_2pi=modulo_2pi)
    assert type(info.value) is UnreachableTargetError
    assert "100000 s" in str(info.value)


def test_a_drift_that_underflows_is_no_drift(nam2003):
    with pytest.raises(NoDriftError, match="underflows.*method='time-optimal'"):
        plan(nam2003, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), u_max=4.0, momentum=5e-324)
    with pytest.raises(NoDriftError, match="--method time-optimal"):
        plan(nam2003, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), u_max=4.0, momentum=0.0)


def test_the_arcs_difference_comes_from_the_drift_not_from_w4_minus_w5(nam2003):
    """At P0 = 1e-14 the drift is a few ulps of W4: their difference has no correct digit."""
    from somersault.reduced import ReducedSystem

    drift = nam2003.total_mass * 1e-14 / 4.0  # m0 P0 / u_m
    reduced = ReducedSystem.for_target(nam2003, (0.0, 0.0), 1e-14, 4.0)
    assert abs((reduced.W5 - reduced.W4) / (2.0 * drift) - 1.0) > 0.01
    assert reduced.arc_difference_factor == pytest.approx(-4.0 * drift / reduced.S, rel=1e-14)


def test_a_sweep_beyond_what_doubles_resolve_is_refused(nam2003):
    """At 1e6 rad/s, P0 = 50 sweeps the joints 1.4e6 rad and lands; P0 = 30 would sweep 2.4e6."""
    landed = plan(nam2003, X0, TARGET, u_max=1e6, momentum=50.0)
    assert 1e6 < abs(landed.eta2) <= WIDEST_SWEEP
    assert simulate(nam2003, X0, landed, momentum=50.0).max_final_error <= 1e-7
    with pytest.raises(UnreachableTargetError, match="2.40206e\\+06 rad away from the target"):
        plan(nam2003, X0, TARGET, u_max=1e6, momentum=30.0)
    assert math.isnan(two_switch_time(nam2003, X0, TARGET, u_max=1e6, momentum=30.0))


def test_a_whole_turn_shift_beyond_the_accepted_angles_is_refused():
    """Near θ = 1e6 rad the one reachable shift would leave the angles a plan may have."""
    body = Body(M=1.0, m1=1.0, m2=1.0, l1=1.0, l2=1.0, r=0.1, J=0.0)
    with pytest.raises(UnreachableTargetError, match="beyond the accepted ±1e\\+06 rad"):
        plan(body, (0.0, 0.0, 999978.0), (1.0, 10.0, 999988.0), u_max=1.0, momentum=1.0,
             modulo_2pi=True)
    with pytest.raises(UnreachableTargetError, match="nor can they land on a whole-turn shift"):
        plan(body, (0.0, 0.0, 999978.0), (1.0, 10.0, 999988.0), u_max=1.0, momentum=1.0)


@pytest.mark.parametrize("body, x0, target, u_max, momentum", [
    # The drift outruns the joints 1e15 times over: η2 is some 1e-16 rad, far below A(0)'s ulp.
    (Body.nam2003(), (1.0, 1.0, 0.0), (1.0, 1.0, 1.0), 1e-6, 1e9),
    # A body of 3e-12 kg: a turn of 1e-3 rad takes 2e-17 s.
    (Body(M=1e-12, m1=1e-12, m2=1e-12, l1=0.6, l2=0.9, r=0.15, J=2e-14), (1.0, 1.0, 0.0),
     (1.0, 1.0, 1e-3), 4.0, 70.0),
    # Joints 85,000 turns out, 41,474 turns of the body in phase 1.
    (Body(M=0.001, m1=1.0, m2=1.0, l1=10.0, l2=10.0, r=1.0, J=0.0), (0.0, 533053.0, 0.0),
     (0.0, 0.0, -260588.82742997), 10.0, 1.0),
])
def test_extreme_but_valid_requests_land(body, x0, target, u_max, momentum):
    p = plan(body, x0, target, u_max=u_max, momentum=momentum)
    assert p.T > 0.0
    result = simulate(body, x0, p, momentum=momentum)
    assert result.max_final_error <= max(1e-9, 1e-12 * result.sweep)
    np.testing.assert_allclose(p.x(p.T), p.target, rtol=0, atol=max(1e-9, 1e-12 * result.sweep))
