"""The time-optimal method: transcription, structure, exact refinement, Pontryagin, simulation."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

import somersault
from somersault import (InvalidInputError, NoDriftError, OptimizationError, SomersaultError,
                        UnreachableTargetError, plan, simulate, verify)
from somersault.cli import main
from somersault.cli.status import EXIT_FAILED
from somersault.dynamics import body_rate, reaction_bound
from somersault.figures import plot_comparison
from somersault.paper import EXAMPLE
from somersault.planners.time_optimal import (LONGEST_MOTION, Transcription, TranscriptionError,
                                              detect_structure, transcribe)

PAPER_ARGS = ["--momentum", "70", "--u-max", "4", "--x0", "-0.5", "0", "-1.5707963267948966",
              "--target", "0", "0", "7.853981633974483"]


@pytest.fixture(scope="module")
def fastest():
    return plan(EXAMPLE.body(), EXAMPLE.x0, EXAMPLE.target, u_max=4.0, momentum=70.0,
                method="time-optimal")


@pytest.fixture(scope="module")
def reference():
    """The paper's example by a much finer transcription: 400 intervals of one RK4 step."""
    return transcribe(EXAMPLE.body(), EXAMPLE.x0, EXAMPLE.target, u_max=4.0, momentum=70.0,
                      intervals=400, guesses=3)


# A grid of piecewise constant rates can only be slower than the exact optimum, and
# the more so the coarser it is: on the paper's example T exceeds the method's T* by
# 3.1e-6 (relative) on 100 intervals, 3.8e-7 on 200 and 1.4e-7 on 400. 1e-5 s (6e-6
# relative) is twice the 100-interval gap: a motion off the optimum by more is wrong.
REFERENCE_TOLERANCE = 1e-5


def test_the_fastest_motion_beats_the_two_switch_plan_and_lands(fastest, paper_plan, reference):
    assert fastest.T < paper_plan.T
    assert fastest.T == pytest.approx(reference.T, abs=REFERENCE_TOLERANCE)
    result = simulate(fastest.body, fastest.x0, fastest, momentum=70.0)
    assert np.max(np.abs(result.final_error)) <= 1e-7
    # Each joint is at ±u_max except on its singular arcs.
    for arc in fastest.arcs:
        for j in (0, 1):
            if arc.kind[j] != "singular":
                assert abs(arc.u[j]) == 4.0
    assert any("singular" in arc.kind for arc in fastest.arcs)
    assert fastest.singular_arcs == "law"
    # A grid can only be slower than the exact answer.
    assert fastest.T <= fastest.transcription.T


def test_agrees_with_a_much_finer_reference_transcription(fastest, reference):
    assert reference.T >= fastest.T * (1 - 1e-6)  # the grid can only be slower
    assert abs(reference.T - fastest.T) / reference.T <= 5e-4


def test_pontryagin_conditions_hold(fastest):
    check = fastest.pontryagin
    assert check.holds
    assert check.hamiltonian <= 1e-6
    assert check.switch_residual <= 1e-6 and check.singular_residual <= 1e-6
    assert check.sign_violation <= check.tolerance
    assert all(abs(m) < 1e-6 for m in check.entry_multipliers)  # entry conditions not binding
    assert "not checked" in check.summary()["not_checked"]


def test_x_and_u_are_vectorised_and_continuous(fastest):
    t = np.linspace(0.0, fastest.T, 57)
    assert fastest.x(t).shape == (57, 3) and fastest.u(t).shape == (57, 2)
    np.testing.assert_allclose(fastest.x(0.0), EXAMPLE.x0, atol=1e-15)
    np.testing.assert_allclose(fastest.x(fastest.T), EXAMPLE.target, atol=1e-7)
    result = simulate(fastest.body, fastest.x0, fastest, momentum=70.0, t_eval=t)
    np.testing.assert_allclose(fastest.x(result.t), result.x, atol=1e-7)
    for arc in fastest.arcs[1:]:
        before, after = fastest.x([arc.t_start - 1e-9, arc.t_start])
        np.testing.assert_allclose(before, after, atol=1e-7)


def test_x_and_u_keep_the_shape_of_a_2d_time_array(fastest, paper_plan):
    t = np.linspace(0.0, fastest.T, 12).reshape(3, 4)
    for motion in (fastest, paper_plan):
        u, x = motion.u(t), motion.x(t)
        assert u.shape == (3, 4, 2) and x.shape == (3, 4, 3)
        np.testing.assert_array_equal(u.reshape(12, 2), motion.u(t.ravel()))
        np.testing.assert_array_equal(x.reshape(12, 3), motion.x(t.ravel()))
    with pytest.raises(InvalidInputError, match="must be a time"):
        fastest.x("a")
    with pytest.raises(InvalidInputError, match="must be a time"):
        fastest.u(["a"])


def test_mujoco_confirms_the_landing(fastest):
    result = verify(fastest.body, fastest)
    assert abs(result.theta_error) <= 2e-5
    assert result.momentum_drift <= 1e-6


def test_zero_momentum_falling_cat(nam2003):
    with pytest.raises(NoDriftError):
        plan(nam2003, (0.0, 0.0, 0.0), (0.0, 0.0, 0.5), u_max=4.0, momentum=0.0)
    cat = plan(nam2003, (0.0, 0.0, 0.0), (0.0, 0.0, 0.5), u_max=4.0, momentum=0.0,
               method="time-optimal")
    result = simulate(nam2003, cat.x0, cat, momentum=0.0)
    assert np.max(np.abs(result.final_error)) <= 1e-7
    assert cat.T > 0 and len(cat.arcs) >= 3  # shape loops turn the body
    assert cat.T <= cat.transcription.T
    assert cat.pontryagin.holds


def test_a_state_at_its_target_needs_no_time(nam2003):
    still = plan(nam2003, (0.3, -0.2, 1.0), (0.3, -0.2, 1.0), u_max=4.0, momentum=70.0,
                 method="time-optimal")
    assert still.T == 0.0 and still.pontryagin.holds
    result = simulate(nam2003, still.x0, still, momentum=70.0)
    np.testing.assert_array_equal(result.final_error, 0.0)
    json.dumps(still.summary())


def test_negative_momentum_and_modulo_2pi(nam2003):
    backwards = plan(nam2003, (0.5, -0.3, 1.0), (0.0, 0.0, 1.0 - 2 * math.pi), u_max=5.0,
                     momentum=-60.0, method="time-optimal")
    assert np.max(np.abs(simulate(nam2003, backwards.x0, backwards,
                                  momentum=-60.0).final_error)) <= 1e-7
    two_switch = plan(nam2003, (0.5, -0.3, 1.0), (0.0, 0.0, 1.0 - 2 * math.pi), u_max=5.0,
                      momentum=-60.0)
    assert backwards.T <= two_switch.T
    shifted = plan(nam2003, (0.5, -0.3, 1.0), (0.0, 0.0, 1.0 - 2 * math.pi), u_max=5.0,
                   momentum=-60.0, method="time-optimal", modulo_2pi=True)
    assert shifted.T <= backwards.T * (1 + 1e-9)
    assert shifted.target[2] == pytest.approx(1.0 - 2 * math.pi + 2 * math.pi * shifted.turns)


@pytest.mark.parametrize("seed", [3, 11])
def test_random_bodies_beat_or_match_the_two_switch_plan(seed):
    rng = np.random.default_rng(seed)
    body = somersault.Body(M=rng.uniform(30, 70), m1=rng.uniform(4, 12), m2=rng.uniform(8, 20),
                           l1=rng.uniform(0.4, 0.7), l2=rng.uniform(0.5, 0.9),
                           r=rng.uniform(0.1, 0.25), J=rng.uniform(0.8, 2.5))
    momentum = rng.uniform(60, 110)
    x0 = (rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8), -0.5 * math.pi)
    target = (0.0, 0.0, -0.5 * math.pi + rng.uniform(2.0, 3.0) * math.pi)
    fastest = plan(body, x0, target, u_max=5.0, momentum=momentum, method="time-optimal")
    two_switch = plan(body, x0, target, u_max=5.0, momentum=momentum, modulo_2pi=False)
    assert fastest.T <= two_switch.T
    assert fastest.T <= fastest.transcription.T * (1 + 1e-6)
    assert np.max(np.abs(simulate(body, x0, fastest, momentum=momentum).final_error)) <= 1e-7


def test_never_slower_than_its_own_transcription(nam2003):
    """A case whose first structure missed an arc (found by an independent review)."""
    x0 = (0.30473822317597543, -0.5309795966603521, 0.0)
    target = (-0.06505244777485797, 0.4741861932592554, 7.386065648651293)
    fastest = plan(nam2003, x0, target, u_max=4.0, momentum=70.0, method="time-optimal")
    assert fastest.T <= fastest.transcription.T * (1 + 1e-6)
    assert fastest.pontryagin.hamiltonian <= 1e-6


def test_the_reference_transcription_uses_several_guesses(fastest):
    runs = fastest.coarse_transcription.runs
    assert len(runs) >= 5
    converged = [T for _, T, status in runs
                 if status.endswith(("Solve_Succeeded", "Solved_To_Acceptable_Level"))]
    assert fastest.coarse_transcription.T == min(converged)
    assert all(status.startswith("fatrop") for _, _, status in runs)  # the basin search's solver
    assert fastest.coarse_transcription.status == "fatrop: Solve_Succeeded"


def test_a_transcription_that_cannot_converge_raises_with_the_status(nam2003):
    # One interval of constant rates must leave the joints where they started
    # (u = 0), and then the drift only turns the body forwards: a target behind
    # it is out of reach of this grid, so IPOPT fails from every guess.
    with pytest.raises(OptimizationError, match="did not converge from any initial guess") as info:
        transcribe(nam2003, (0.0, 0.0, 0.0), (0.0, 0.0, -9.0), u_max=4.0, momentum=70.0,
                   intervals=1)
    assert "Infeasible" in str(info.value) or "Maximum" in str(info.value) \
        or "Restoration" in str(info.value)
    assert "then IPOPT" in str(info.value)  # fatrop failed first, and IPOPT ran each guess again
    # Each status once, with its count of the runs.
    error = info.value
    assert isinstance(error, TranscriptionError) and len(error.runs) >= 5
    statuses = {status for _, _, status in error.runs}
    for status in statuses:
        assert str(error).count(status) == 1
    counts = sum(int(part.split(" of ")[0].rsplit("(", 1)[1])
                 for part in str(error).split("; "))
    assert counts == len(error.runs)
    assert error.infeasible == all(status.endswith("Infeasible_Problem_Detected")
                                   for status in statuses)


def test_requests_outside_the_methods_range_are_refused_before_any_solve(nam2003):
    # The paper's dive at 1e4 rad/s stalled fatrop for minutes.
    with pytest.raises(InvalidInputError, match="<= 1000 rad/s") as info:
        plan(nam2003, EXAMPLE.x0, EXAMPLE.target, u_max=1e4, momentum=70.0,
             method="time-optimal")
    assert info.value.field == "u_max" and info.value.value == 1e4
    # 124 rad of joint travel: 31 s at the working 4 rad/s, whatever the request's bound
    # (248 s at 0.5 rad/s, 31 s at 4). (No momentum: at P0 = 70 the drift would carry the
    # body past θ = 6 first.)
    far = (124.0, 0.0, 6.0)
    with pytest.raises(InvalidInputError) as info:
        plan(nam2003, (0.0, 0.0, 0.0), far, u_max=0.5, momentum=0.0, method="time-optimal")
    assert info.value.field == "target" and info.value.value == far
    # The bound quoted in the request's seconds and the working problem's, and the limit.
    assert _numbers_in(info.value) >= {248.0, 31.0, LONGEST_MOTION, 4.0}
    with pytest.raises(InvalidInputError) as info:
        plan(nam2003, (0.0, 0.0, 0.0), far, u_max=4.0, momentum=0.0, method="time-optimal")
    assert info.value.field == "target" and 248.0 not in _numbers_in(info.value)
    assert _numbers_in(info.value) >= {31.0, LONGEST_MOTION}
    from somersault.planners.time_optimal.guards import _check_scale, working_scale

    def check(target, u_max, momentum=70.0, modulo_2pi=False):
        _check_scale(nam2003, (0.0, 0.0, 0.0), target, u_max, momentum, working_scale(u_max),
                     modulo_2pi)

    # At the bound: 120 rad, 30 s at 4 rad/s, passes, however slow or fast the request.
    for u_max in (4.0, 1e3, 1e-6):
        check((120.0, 0.0, 6.0), u_max)
    # A target angle 1e5 rad away: the body turns at most |P0| / I_min + u_max · max(|γ2| +
    # |γ3|) = 11.87 rad/s (the bound with its 1 % margin), so any motion lasts 8424 s.
    # Refused before any solve (it ran for minutes); with modulo_2pi the angle is free.
    fastest = 70.0 / nam2003.inertia_range[0] + 4.0 * reaction_bound(nam2003) * 1.01
    with pytest.raises(InvalidInputError) as info:
        plan(nam2003, (0.0, 0.0, 0.0), (0.0, 0.0, 1e5), u_max=4.0, momentum=70.0,
             method="time-optimal")
    assert info.value.field == "target"
    assert {round(1e5 / fastest, -1), round(fastest, 2)} <= _numbers_in(info.value)
    check((0.0, 0.0, 29.9 * fastest), 4.0)
    with pytest.raises(InvalidInputError) as info:
        check((0.0, 0.0, 30.1 * fastest), 4.0)
    assert info.value.field == "target"
    check((0.0, 0.0, 30.1 * fastest), 4.0, modulo_2pi=True)
    # Without momentum only the limbs turn the body, at <= 4.50 rad/s at the working
    # 4 rad/s: the cat to 160 rad takes >= 35.6 s there, to 130 rad 28.9 s.
    with pytest.raises(InvalidInputError) as info:
        check((0.0, 0.0, 160.0), 1.0, momentum=0.0)
    assert info.value.field == "target" and {160.0, 35.6} <= _numbers_in(info.value)
    check((0.0, 0.0, 130.0), 1.0, momentum=0.0)


def _numbers_in(error) -> set[float]:
    """The numbers a message quotes (rounded as it prints them)."""
    return {float(token) for token in re.findall(r"\d+(?:\.\d+)?(?:e[+-]\d+)?", str(error))}


def test_fast_joints_are_planned_as_the_equivalent_problem_at_the_working_speed(nam2003):
    """(u_max, P0) and (u_max / c, P0 / c) are one problem, its time stretched by c.

    The paper's dive at 20 rad/s failed when planned directly (no refinement
    passed); at 8 rad/s and P0 = 28 it plans, and the answer must land at the
    request's own bound. Without momentum T·u_max is a constant: the falling
    cat at 40 rad/s (planned at 8) against 2 rad/s (planned directly, its
    singular arcs on the law).
    """
    fast = plan(nam2003, EXAMPLE.x0, EXAMPLE.target, u_max=20.0, momentum=70.0,
                method="time-optimal")
    result = simulate(nam2003, fast.x0, fast, momentum=70.0)
    assert np.max(np.abs(result.final_error)) <= 1e-7
    for arc in fast.arcs:
        for j in (0, 1):
            if arc.kind[j] in ("+", "-"):
                assert abs(arc.u[j]) == 20.0
            else:
                assert abs(arc.u[j]) <= 20.0 * (1 + 1e-9)
    assert fast.T <= fast.transcription.T * (1 + 1e-4)
    assert fast.T < plan(nam2003, EXAMPLE.x0, EXAMPLE.target, u_max=20.0, momentum=70.0).T
    # The transcriptions are reported in the request's units too (2.5 times longer and
    # slower in the working problem's).
    for grid in (fast.transcription, fast.coarse_transcription):
        assert grid.T == pytest.approx(fast.T, rel=0.05)
        assert np.max(np.abs(grid.u)) == pytest.approx(20.0, rel=1e-4)  # not 8
    # The refinement's multipliers of the end conditions, converted, are the costate
    # that the Pontryagin check fits on its own in the request's units (8 rad/s and
    # P0 = 140: the paper's working problem at twice the speed, singular arcs on the law).
    law = plan(nam2003, EXAMPLE.x0, EXAMPLE.target, u_max=8.0, momentum=140.0,
               method="time-optimal")
    assert law.singular_arcs == "law" and law.pontryagin.holds
    np.testing.assert_allclose(law.terminal_multipliers, law.pontryagin.costate_final,
                               rtol=1e-5)
    cat = [plan(nam2003, (0.0, 0.0, 0.0), (0.0, 0.0, 0.5), u_max=u, momentum=0.0,
                method="time-optimal") for u in (40.0, 2.0)]
    assert cat[0].T * 40.0 == pytest.approx(cat[1].T * 2.0, rel=1e-8)
    assert np.max(np.abs(simulate(nam2003, cat[0].x0, cat[0], momentum=0.0).final_error)) <= 1e-7


def test_a_motion_longer_than_the_method_plans_is_refused_after_the_basin_search(nam2003):
    # The falling cat turning 3 rad while one joint travels 60 rad: the basin
    # search's motion lasts 42.2 s at 4 rad/s, and 10 times as long at 0.4 rad/s,
    # which is the same working problem.
    target = (60.0, 0.0, 3.0)
    with pytest.raises(OptimizationError) as info:
        plan(nam2003, (0.0, 0.0, 0.0), target, u_max=4.0, momentum=0.0, method="time-optimal")
    assert 42.2 in _numbers_in(info.value) and 422.0 not in _numbers_in(info.value)
    with pytest.raises(OptimizationError) as info:
        plan(nam2003, (0.0, 0.0, 0.0), target, u_max=0.4, momentum=0.0, method="time-optimal")
    assert {422.0, 42.2, LONGEST_MOTION} <= _numbers_in(info.value)
    assert f"{LONGEST_MOTION:g} s" in str(info.value)


def test_slow_joints_are_planned_as_the_equivalent_problem_at_1_rad_s(nam2003):
    """Below 1 rad/s the grids in seconds would have to span minutes.

    The falling cat at 0.05 rad/s (a 135 s motion) is the cat at 1 rad/s:
    T·u_max is the same as planned directly at 2 rad/s. A loop of the joints
    that ends where it starts (refused at 0.05 rad/s when planned directly:
    its 97 s were longer than the grids could take) plans too. Both land.
    """
    for x0, target in (((0.0, 0.0, 0.0), (0.0, 0.0, 0.5)),
                       ((0.5, -0.5, 0.0), (0.5, -0.5, 0.3))):
        slow, direct = (plan(nam2003, x0, target, u_max=u, momentum=0.0, method="time-optimal")
                        for u in (0.05, 2.0))
        assert slow.T * 0.05 == pytest.approx(direct.T * 2.0, rel=1e-8)
        assert slow.T > 90.0
        error = simulate(nam2003, slow.x0, slow, momentum=0.0).final_error
        assert np.max(np.abs(error)) <= 1e-7
        for arc in slow.arcs:
            assert max(abs(arc.u[0]), abs(arc.u[1])) <= 0.05 * (1 + 1e-9)
    # With momentum: the paper's dive at 0.5 rad/s is (1 rad/s, 140 kg·m²/s), 0.5 s
    # longer; its rates are at the request's bound.
    dive = plan(nam2003, EXAMPLE.x0, EXAMPLE.target, u_max=0.5, momentum=70.0,
                method="time-optimal")
    same = plan(nam2003, EXAMPLE.x0, EXAMPLE.target, u_max=1.0, momentum=140.0,
                method="time-optimal")
    assert dive.T == pytest.approx(2.0 * same.T, rel=1e-12)
    assert {abs(arc.u[j]) for arc in dive.arcs for j in (0, 1) if arc.kind[j] != "0"} == {0.5}
    assert np.max(np.abs(simulate(nam2003, dive.x0, dive, momentum=70.0).final_error)) <= 1e-7


def test_a_target_no_run_reaches_says_it_may_be_out_of_reach(nam2003):
    # The paper's dive to 3 rad below the start, at 4 rad/s: the limbs can turn the
    # body back faster than the drift turns it forwards, so no bound settles it, and
    # every run of the basin search is locally infeasible. An 8-interval grid cannot
    # prove the target out of reach (it cannot show many joint cycles), so the
    # error says so rather than claiming it unreachable.
    with pytest.raises(OptimizationError, match="may be out of reach") as info:
        plan(nam2003, EXAMPLE.x0, (0.0, 0.0, -3.0), u_max=4.0, momentum=70.0,
             method="time-optimal")
    assert "locally infeasible" in str(info.value) and "intervals=" in str(info.value)
    assert "modulo_2pi=True (--modulo-2pi on the command line)" in str(info.value)
    assert not isinstance(info.value, UnreachableTargetError)


def test_a_target_behind_a_drift_the_limbs_cannot_undo_is_unreachable(nam2003):
    """|P0| / I_max > u_max · max(|γ2| + |γ3|): θ turns the drift's way all the time.

    At 2 rad/s and P0 = 70 the paper's body turns forwards at >= 0.91 rad/s
    whatever its limbs do. A target 6 rad backwards is out of reach, with no
    solve; shifted by a whole turn it is planned, and the motion keeps turning
    forwards at that rate. With the target's posture 2 rad of joint travel away
    at 1 rad/s the body turns >= 4.07 rad first, past a target 0.3 rad ahead.
    """
    x0, behind = (0.5, -0.5, 0.0), (0.5, -0.5, -6.0)
    least_rate = 70.0 / nam2003.inertia_range[1] - 2.0 * reaction_bound(nam2003) * 1.01
    with pytest.raises(UnreachableTargetError) as info:
        plan(nam2003, x0, behind, u_max=2.0, momentum=70.0, method="time-optimal")
    assert {round(least_rate, 4), 6.0} <= _numbers_in(info.value)
    assert "--modulo-2pi" in str(info.value)
    shifted = plan(nam2003, x0, behind, u_max=2.0, momentum=70.0, method="time-optimal",
                   modulo_2pi=True)
    assert shifted.turns >= 1
    t = np.linspace(0.0, shifted.T, 200)
    x, u = shifted.x(t), shifted.u(t)
    slowest = 70.0 / nam2003.inertia_range[1] - 2.0 * reaction_bound(nam2003)
    assert np.min(body_rate(nam2003, x, u, 70.0)) >= slowest
    with pytest.raises(UnreachableTargetError) as info:
        plan(nam2003, (0.0, 0.0, 0.0), (2.0, 0.0, -0.3), u_max=1.0, momentum=-70.0,
             method="time-optimal")
    turned = 2.0 * (70.0 / nam2003.inertia_range[1] - reaction_bound(nam2003) * 1.01)
    assert {2.0, round(turned, 3), 0.3} <= _numbers_in(info.value)
    # At the edge: 2 rad of travel at 1 rad/s carries the body >= 4.065 rad the drift's
    # way; a target 4.06 rad that way is refused, one 4.07 rad away is left to the solvers.
    from somersault.planners.time_optimal.guards import _check_drift_reach

    with pytest.raises(UnreachableTargetError):
        _check_drift_reach(nam2003, (0.0, 0.0, 0.0), (2.0, 0.0, -4.06), 1.0, -70.0)
    _check_drift_reach(nam2003, (0.0, 0.0, 0.0), (2.0, 0.0, -4.07), 1.0, -70.0)
    # The same drift against joints twice as fast settles nothing: the plan runs.
    assert plan(nam2003, x0, (0.5, -0.5, 2.0), u_max=4.0, momentum=70.0,
                method="time-optimal").T > 0


def test_solve_quietly_logs_stderr_even_on_failure_and_reissues_warnings(caplog):
    """CasADi's stderr goes to the log; a solve's exceptions and Python warnings are kept."""
    import sys
    import warnings

    from somersault.planners.casadi_model import solve_quietly

    def noisy(**arguments):
        print("a CasADi message", file=sys.stderr)
        warnings.warn("a warning of the solve", RuntimeWarning)
        return arguments["x0"]

    def failing(**arguments):
        print("a message before the failure", file=sys.stderr)
        raise RuntimeError("the solver broke")

    original = sys.stderr
    with caplog.at_level("DEBUG", logger="somersault.time_optimal"):
        with pytest.warns(RuntimeWarning, match="a warning of the solve"):
            assert solve_quietly(noisy, x0=3.0) == 3.0
        with pytest.raises(RuntimeError, match="the solver broke"):
            solve_quietly(failing)
    assert sys.stderr is original
    logged = [record.getMessage() for record in caplog.records]
    assert logged == ["CasADi: a CasADi message", "CasADi: a message before the failure"]


def test_a_target_out_of_reach_at_any_duration_is_called_unreachable_not_too_far(nam2003):
    # 1000 rad backwards against P0 200 at 1 rad/s: also farther than 30 s of turning,
    # but no duration would do, and the error says that.
    with pytest.raises(UnreachableTargetError) as info:
        plan(nam2003, (0.0, 0.0, 0.0), (0.0, 0.0, -1000.0), u_max=1.0, momentum=200.0,
             method="time-optimal")
    assert 1000.0 in _numbers_in(info.value) and "too far" not in str(info.value)


def test_structure_of_a_synthetic_control():
    """Known switches and a singular stretch, on a grid: detected to within an interval."""
    N, T, u_max = 100, 1.0, 2.0
    t = (np.arange(N) + 0.5) * T / N
    u = np.empty((N, 2))
    u[:, 0] = np.where(t < 0.305, -u_max, u_max)  # switch inside interval 30
    u[30, 0] = -u_max + 2 * u_max * 0.5  # half the interval on each side
    u[:, 1] = np.where(t < 0.5, u_max, np.where(t < 0.7, 0.3 * u_max + t, -u_max))
    synthetic = Transcription(intervals=N, T=T, u=u, x=np.zeros((N + 1, 3)),
                              status="Solve_Succeeded", guess="synthetic", runs=(), solve_time=0)
    structure = detect_structure(synthetic, u_max)
    kinds = [k for k, _ in structure]
    assert kinds == [("-", "+"), ("+", "+"), ("+", "S"), ("+", "-")]
    times = np.cumsum([d for _, d in structure])
    np.testing.assert_allclose(times, [0.305, 0.5, 0.7, 1.0], atol=1.0 / N)


@pytest.mark.parametrize("dip, short_arc", [(0.1, True), (0.8, False)])
def test_a_dip_between_equal_bang_values(dip, short_arc):
    """Three intervals at a mean rate of ``dip`` u_max inside a + arc.

    A deep dip is a short − arc as long as the dip (the grid's mean of + and
    −); a shallow one is a blip the + arc absorbs.
    """
    N, T, u_max = 100, 1.0, 2.0
    u = np.full((N, 2), u_max)
    u[40:43, 0] = dip * u_max
    u[:, 1] = np.where(np.arange(N) < 70, u_max, -u_max)
    synthetic = Transcription(intervals=N, T=T, u=u, x=np.zeros((N + 1, 3)),
                              status="Solve_Succeeded", guess="synthetic", runs=(), solve_time=0)
    structure = detect_structure(synthetic, u_max)
    kinds = [k for k, _ in structure]
    if short_arc:
        assert kinds == [("+", "+"), ("-", "+"), ("+", "+"), ("+", "-")]
        # 3 intervals at mean 0.1 u_max: a fraction (1 - 0.1) / 2 of them at −u_max.
        assert structure[1][1] == pytest.approx(0.03 * 0.45, rel=1e-9)
        assert structure[0][1] + 0.5 * structure[1][1] == pytest.approx(0.415, rel=1e-9)
    else:
        assert kinds == [("+", "+"), ("+", "-")]
    assert sum(d for _, d in structure) == pytest.approx(T)


def test_a_long_structure_is_shortened_in_messages():
    from somersault.planners.time_optimal.structure import structure_text

    short = [("+", "-"), ("S", "+")]
    assert structure_text(short) == "(+,-) | (S,+)"
    long = [("+", "-"), ("-", "-")] * 50 + [("0", "0")]
    text = structure_text(long)
    assert text.startswith("(+,-) | (-,-) | (+,-) | (-,-) | (+,-) | (-,-) | ... 89 more ... | ")
    assert text.endswith("| (-,-) | (+,-) | (-,-) | (+,-) | (-,-) | (0,0)")
    assert structure_text(long[:12]).count("|") == 11  # up to 12 arcs: all of them


def test_each_interval_of_the_structured_transcription_follows_its_own_arc_only():
    """The step of each interval is its arc's duration over the arc's steps, and nothing else.

    A product with a dense K x N matrix gave the same values but coupled every
    interval to every duration (a 15 s motion with 102 arcs then ran for more
    than ten minutes); the Jacobian must have one entry per interval.
    """
    import casadi as ca

    from somersault.planners.time_optimal.refinement import interval_steps

    durations = ca.MX.sym("durations", 3)
    steps = interval_steps(durations, [2, 3, 1], 2)
    assert ca.jacobian(steps, durations).nnz() == 6
    values = np.asarray(ca.Function("steps", [durations], [steps])([0.2, 0.6, 0.1])).ravel()
    np.testing.assert_allclose(values, [0.05, 0.05, 0.1, 0.1, 0.1, 0.05], rtol=1e-15)
    single = interval_steps(ca.MX.sym("duration", 1), [3], 2)  # one arc: still a row
    assert single.shape == (1, 3)


def test_the_casadi_model_evaluates_eq_2_as_numpy_does(nam2003):
    """Eq. (2) with CasADi symbols for its 13 numbers (one NLP for every body) = NumPy's."""
    import casadi as ca

    from somersault.dynamics import gammas, momentum_map, momentum_map_coefficients

    psi = ca.SX.sym("psi", 2)
    q = ca.SX.sym("q", 13)
    gamma_function = ca.Function("gammas", [psi, q], [ca.vertcat(*gammas(q, psi[0], psi[1], ca))])
    rng = np.random.default_rng(3)
    other = somersault.Body(M=45.0, m1=7.0, m2=15.0, l1=0.55, l2=0.8, r=0.2, J=1.7, J1=0.1,
                            J2=0.3)
    for body, momentum in ((nam2003, 70.0), (other, -120.0)):
        for psi1, psi2 in rng.uniform(-3.0, 3.0, (5, 2)):
            value = np.asarray(gamma_function([psi1, psi2],
                                              momentum_map_coefficients(body, momentum))).ravel()
            np.testing.assert_allclose(value, momentum_map(body, psi1, psi2, momentum),
                                       rtol=1e-13)


def automatic_twin(solver):
    """IPOPT on the NLP of ``solver`` (its objective and constraints), CasADi's automatic
    derivatives of the whole NLP instead of the solver's own."""
    import casadi as ca

    objective, constraints = solver.get_function("nlp_f"), solver.get_function("nlp_g")
    w = ca.MX.sym("w", solver.size1_in("x0"))
    p = ca.MX.sym("p", solver.size1_in("p"))
    return ca.nlpsol("automatic", "ipopt",
                     {"x": w, "p": p, "f": objective(w, p), "g": constraints(w, p)},
                     {"print_time": False,
                      "ipopt": {"print_level": 0, "sb": "yes", "max_iter": 3000, "tol": 1e-9}})


def test_one_basin_search_solver_serves_every_body(nam2003):
    """fatrop's NLP for every body (γ's numbers as parameters) = each body's own NLP."""
    from somersault.dynamics import momentum_map_coefficients
    from somersault.planners.time_optimal import transcription as module

    other = somersault.Body(M=45.0, m1=7.0, m2=15.0, l1=0.55, l2=0.8, r=0.2, J=1.7, J1=0.1,
                            J2=0.3)
    x0, target = (-0.5, 0.0, -math.pi / 2), (0.0, 0.0, 2.5 * math.pi)
    lower, upper = module._bounds(8, 4.0)
    times, builds = [], []
    for body in (nam2003, other):
        q = np.array(momentum_map_coefficients(body, 70.0))
        _, U, X, T = module._initial_guesses(body, x0, target, 4.0, 70.0, 8)[0]
        w0 = np.concatenate([X.ravel(order="F"), U.ravel(order="F"), [T]])
        own = module._stagewise_solver(8, 2, 1e-10, tuple(q[:12].tolist()))
        T_own = float(own(x0=w0, lbx=lower, ubx=upper, lbg=0.0, ubg=0.0,
                          p=np.concatenate([x0, target, q[12:]]))["x"][-1])
        shared = transcribe(body, x0, target, u_max=4.0, momentum=70.0, intervals=8,
                            guesses=1, tolerance=1e-10)  # the same guess, fatrop's shared NLP
        assert shared.status == "fatrop: Solve_Succeeded"
        assert shared.T == pytest.approx(T_own, rel=1e-9)
        times.append(shared.T)
        builds.append(module._fatrop_solver.cache_info().misses)
    assert abs(times[0] - times[1]) > 1e-3  # the bodies' own answers, not one body's twice
    assert builds[1] == builds[0]  # the second body's run built no NLP of its own for fatrop


def test_the_stagewise_derivatives_are_casadis_automatic_ones(nam2003):
    """Jacobian and Hessian of the Lagrangian assembled per interval, against CasADi's AD."""
    from somersault.dynamics import momentum_map_coefficients
    from somersault.planners.time_optimal import transcription as module

    intervals, substeps = 40, 2  # 80 RK4 steps: the body's own NLPs, same parameters
    q = np.array(momentum_map_coefficients(nam2003, -90.0))
    stagewise = module._stagewise_solver(intervals, substeps, 1e-9, tuple(q[:12].tolist()))
    automatic = automatic_twin(stagewise)
    rng = np.random.default_rng(11)
    n_w, n_g = 5 * intervals + 4, 3 * intervals + 6
    for _ in range(3):
        w, lam_g = rng.uniform(-2.0, 2.0, n_w), rng.normal(size=n_g)
        w[-1] = rng.uniform(0.5, 2.0)  # T
        p = np.concatenate([rng.uniform(-1.0, 1.0, 6), q[12:]])
        for name, arguments in (("nlp_jac_g", (w, p)), ("nlp_hess_l", (w, p, 1.0, lam_g))):
            ours, theirs = (solver.get_function(name)(*arguments)
                            for solver in (stagewise, automatic))
            ours, theirs = (ours, theirs) if name == "nlp_hess_l" else (ours[1], theirs[1])
            ours, theirs = np.array(ca_dense(ours)), np.array(ca_dense(theirs))
            assert np.abs(theirs).max() > 1e-3  # not a trivially zero comparison
            np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-12 * np.abs(theirs).max())


def ca_dense(matrix):
    import casadi as ca

    return ca.densify(ca.DM(matrix)).full()


def test_the_fine_grid_takes_the_steps_of_automatic_derivatives():
    """Same NLP, same start: IPOPT takes the same steps with either set of derivatives."""
    from somersault.dynamics import momentum_map_coefficients
    from somersault.planners.time_optimal import transcription as module

    body, x0, target, u_max, momentum = BLURRED_ENTRY
    coarse = transcribe(body, x0, target, u_max=u_max, momentum=momentum, intervals=8,
                        substeps=2, tolerance=1e-6)
    fine = transcribe(body, x0, target, u_max=u_max, momentum=momentum, intervals=120,
                      substeps=1, warm_start=coarse)
    q = np.array(momentum_map_coefficients(body, momentum))
    automatic = automatic_twin(module._stagewise_solver(120, 1, 1e-9, tuple(q[:12].tolist())))
    _, U, X, T = module._resampled(coarse, 120)
    status, T_automatic, u, x = module._ipopt_run(
        automatic, U, X, T, np.concatenate([x0, target, q[12:]]), module._bounds(120, u_max), 120)
    assert status == "Solve_Succeeded"
    assert fine.T == pytest.approx(T_automatic, rel=1e-10)
    np.testing.assert_allclose(fine.u, u, atol=1e-8)
    np.testing.assert_allclose(fine.x, x, atol=1e-10)


def test_a_guess_fatrop_does_not_solve_is_solved_by_ipopt(nam2003, monkeypatch):
    """fatrop stopped at its iteration limit: IPOPT reruns the guess, to fatrop's own answer."""
    from somersault.planners.time_optimal import transcription as module

    arguments = dict(u_max=4.0, momentum=70.0, intervals=8, guesses=1, tolerance=1e-10)
    solved = transcribe(nam2003, EXAMPLE.x0, EXAMPLE.target, **arguments)
    assert solved.status == "fatrop: Solve_Succeeded"
    monkeypatch.setattr(module, "FATROP_ITERATIONS", 2)
    rerun = transcribe(nam2003, EXAMPLE.x0, EXAMPLE.target, **arguments)
    assert rerun.status == "fatrop: MaxIterExceeded, then IPOPT: Solve_Succeeded"
    assert rerun.T == pytest.approx(solved.T, rel=1e-9)


def test_fatrops_layout_round_trips():
    from somersault.planners.time_optimal import transcription as module

    rng = np.random.default_rng(5)
    N = 6
    U, X, T = rng.normal(size=(2, N)), rng.normal(size=(3, N + 1)), 1.3
    w = module._structured_point(U, X, T)
    T_back, u, x = module._structured_answer(w, N)
    assert T_back == T
    np.testing.assert_array_equal(u, U.T)
    np.testing.assert_array_equal(x, X.T)
    lower, upper = module._structured_bounds(N, 4.0)
    bounded = np.isfinite(upper)
    U_marked, X_marked = np.ones((2, N)), np.zeros((3, N + 1))
    np.testing.assert_array_equal(bounded, module._structured_point(U_marked, X_marked, 0.0) == 1)
    assert lower[3] == 1e-9 and np.sum(np.isfinite(lower)) == 2 * N + 1  # T_0 and the rates


# Two dives of benchmarks/bench_time_optimal.py: (body, x0, target, u_max, P0).
BLURRED_ENTRY = (  # 1.5 somersaults at P0 -82: a blip where a singular arc starts
    somersault.Body(M=47.12880985557925, m1=8.189920863283842, m2=20.219328919906843,
                    l1=0.5032632000988079, l2=0.7656309420303715, r=0.20255265600093156,
                    J=1.4042034209399705, J1=0.10381969729919803, J2=0.3636717255962201),
    (-0.9896422683691357, 0.5059550071955079, 2.72325435759274),
    (0.2484214642537962, -0.2905887587659348, -6.701523603176639), 5.675614603652741,
    -81.7978025134567)
SHORT_BANG_ARC = (  # 2 somersaults at P0 +138: a short (-,-) arc before a singular arc
    somersault.Body(M=57.681284835273566, m1=5.604853791895962, m2=13.173508348430893,
                    l1=0.40112027261562283, l2=0.8735214784107854, r=0.12316916215921599,
                    J=1.2549188177584352, J1=0.0, J2=0.33886009854634774),
    (-0.8170087898739087, 0.08228764275297751, 1.5190916641669094),
    (0.006217789040279975, 0.2970715013543045, 14.085462278526082), 5.44505623605663,
    138.38303001655157)

FLAT_VALLEY = (  # 1 somersault at P0 +62 (30 further dives, seed 11): singular arcs
    somersault.Body(M=47.68168873457436, m1=5.720381712557406, m2=20.450133013975623,
                    l1=0.6237719146946985, l2=0.9242550039256336, r=0.22323130394463878,
                    J=2.3596956247929874, J1=0.0, J2=0.0),
    (-0.12307763329453159, 0.026692560253616104, 1.178995839392325),
    (0.20879369008280058, -0.3435172509970782, 7.462181146571911), 6.713200872013109,
    62.363752828747764)

TWO_BLIPS = (  # 2.5 somersaults at P0 +130 (30 further dives, seed 7): blips around an arc
    somersault.Body(M=69.21579003522358, m1=8.124181352850169, m2=15.296325806367136,
                    l1=0.6689621571148002, l2=0.8342453381967678, r=0.18709792957792337,
                    J=1.5253041565216392, J1=0.0, J2=0.0),
    (0.03902963975571794, 0.9018763911636996, -0.43984268875907606),
    (-0.1992006026681935, 0.24483131780968703, 15.26812057918989), 6.705884799994374,
    130.1536514091396)


RINGING_REST = (  # 1.5 somersaults at P0 +78: the grid rings around a held tuck
    somersault.Body(M=47.39253649506355, m1=11.071379717777173, m2=13.255236238272492,
                    l1=0.6132644659589601, l2=0.5435634689764106, r=0.2090987165107816,
                    J=2.1200049909109193, J1=0.16515335634042652, J2=0.148293117930501),
    (0.5149198127644041, -0.6183235930206457, 0.11797455797180989),
    (-0.18701021870964515, 0.02889603390349771, 9.542752518741189), 6.993326251591677,
    77.88954000747466)


def test_a_doubly_singular_arc_is_read_as_a_rest():
    """The grid's (S,S) arc refined as a rest: the singular law, as fast as free rates."""
    from somersault.planners.time_optimal import refine_piecewise

    body, x0, target, u_max, momentum = RINGING_REST
    fastest = plan(body, x0, target, u_max=u_max, momentum=momentum, method="time-optimal")
    structure = detect_structure(fastest.transcription, u_max)
    assert ("S", "S") in [kinds for kinds, _ in structure]
    assert "read as rests" in fastest.refinement_status
    assert fastest.singular_arcs == "law"
    assert ("0", "0") in [arc.kind for arc in fastest.arcs]
    # Piecewise constant rates on the arcs of the grid's reading are no faster.
    free = refine_piecewise(body, x0, target, structure, fastest.transcription, u_max=u_max,
                            momentum=momentum)
    assert fastest.T <= free.durations.sum() * (1 + 1e-9)
    assert np.max(np.abs(fastest.final_error)) <= 1e-7


HELD_TUCK = (  # 3 somersaults at P0 +201: a rest entered along a singular curve
    somersault.Body(M=68.71312204195286, m1=5.72003229884704, m2=17.404712276557987,
                    l1=0.4901260244437211, l2=0.8933346617672769, r=0.19933221075076807,
                    J=1.0237468868741197, J1=0.0, J2=0.36156671527837075),
    (-0.6150730100633353, 0.8558113694890488, -2.227640809336115),
    (0.04186119013381101, -0.2555580012408707, 16.621915112202643), 7.53622757678588,
    201.27472330733494)
REST_ONE_JOINT_FIRST = (  # 2 somersaults at P0 -148: a rest the grid enters from a bang arc
    somersault.Body(M=52.97578993031224, m1=4.317491347672, m2=19.223301671286226,
                    l1=0.6880212751078527, l2=0.8843040821038304, r=0.10760644689490918,
                    J=1.3757221417463714, J1=0.0, J2=0.0),
    (0.7256184698374695, 0.5942538256922594, -1.1704225101585426),
    (-0.2966896468205402, 0.21348732539052429, -13.736793124517716), 7.530482879607673,
    -147.84749052198)


def test_a_rest_entered_along_a_singular_curve_is_well_posed():
    """One entry condition of the rest, not two: IPOPT converges, and the other holds too.

    The rest point lies on the arriving arc's singular curve, so ∇γ1 = 0
    there is one condition along it; the refinement imposes ∇γ1 · ψ̇ = 0
    only. Its equalities' Jacobian has full rank at the answer, and the
    answer still rests where ∇γ1 = 0 and the curl of γ vanishes (one of
    γ's symmetric postures, ψ1 and ψ2 multiples of π).
    """
    from somersault.planners.casadi_model import symbolic_model
    from somersault.planners.time_optimal.refinement import REST_TOLERANCE, _check_rests
    from somersault.planners.time_optimal.shooting import single_shooting

    body, x0, target, u_max, momentum = HELD_TUCK
    fastest = plan(body, x0, target, u_max=u_max, momentum=momentum, method="time-optimal")
    kinds = [arc.kind for arc in fastest.arcs]
    rest = kinds.index(("0", "0"))
    assert kinds[rest - 1].count("singular") == 1
    assert fastest.refinement_status.startswith("Solve_Succeeded")
    structure = [(tuple("S" if k == "singular" else k for k in arc.kind), arc.duration)
                 for arc in fastest.arcs]
    ca = pytest.importorskip("casadi")
    durations, equalities, _, _, drift, _, _ = single_shooting(body, x0, fastest.target, structure,
                                                            u_max=u_max, momentum=momentum)
    at_answer = [duration for _, duration in structure]
    jacobian = np.asarray(ca.Function("j", [durations], [ca.jacobian(equalities, durations)])(
        at_answer))
    # The refinement's own check of the rest: ∇γ1 at its entry, ~0 at the answer only.
    drift_at = ca.Function("drift", [durations], [drift])
    assert drift.numel() == 2
    assert np.max(np.abs(np.asarray(drift_at(at_answer)))) < REST_TOLERANCE
    moved = np.array(at_answer) * (1 + 0.02 * np.sin(np.arange(len(at_answer))))
    assert np.max(np.abs(np.asarray(drift_at(moved)))) > 1e3 * REST_TOLERANCE
    _check_rests(durations, drift, np.array(at_answer), [k for k, _ in structure])
    with pytest.raises(OptimizationError, match="put a rest where γ1 is not stationary"):
        _check_rests(durations, drift, moved, [k for k, _ in structure])
    singular_values = np.linalg.svd(jacobian, compute_uv=False)
    assert jacobian.shape[0] == 3 + 1 + 1 + 1  # end; (-,S) entry; the rest's one; (S,-) entry
    assert singular_values[-1] > 1e-3 * singular_values[0]
    psi = fastest.x(fastest.arcs[rest].t_start)[:2]
    model = symbolic_model(body, momentum)
    assert np.max(np.abs(np.asarray(model.drift_gradient(psi)))) < 1e-7
    np.testing.assert_allclose(np.sin(psi), 0.0, atol=1e-7)
    assert np.max(np.abs(fastest.final_error)) <= 1e-7


def test_a_rest_the_grid_enters_one_joint_first_gets_its_singular_arc():
    """A (+,S) arc before the rest, shorter than the grid resolves: exact, and faster."""
    from somersault.planners.time_optimal import refine_piecewise

    body, x0, target, u_max, momentum = REST_ONE_JOINT_FIRST
    fastest = plan(body, x0, target, u_max=u_max, momentum=momentum, method="time-optimal")
    structure = detect_structure(fastest.transcription, u_max)
    kinds = [kinds for kinds, _ in structure]
    assert kinds[kinds.index(("0", "0")) - 1] == ("+", "+")  # as the grid reads it
    assert "a rest entered along a singular arc" in fastest.refinement_status
    assert fastest.singular_arcs == "law"
    arcs = [arc.kind for arc in fastest.arcs]
    assert arcs[arcs.index(("0", "0")) - 1] == ("+", "singular")
    entering = fastest.arcs[arcs.index(("0", "0")) - 1]
    assert entering.duration < 2.5 * fastest.transcription.T / fastest.transcription.intervals
    # Piecewise constant rates on the grid's reading are slower.
    free = refine_piecewise(body, x0, target, structure, fastest.transcription, u_max=u_max,
                            momentum=momentum)
    assert fastest.T < free.durations.sum()
    assert np.max(np.abs(fastest.final_error)) <= 1e-7


def test_rests_entered_one_joint_first_are_found_on_a_grid():
    from types import SimpleNamespace

    from somersault.planners.time_optimal.structure import rest_entered_singular

    u_max, n = 2.0, 20
    u = np.zeros((n, 2))
    u[:10] = [u_max, -u_max]
    u[9, 1] = 0.7  # joint 2 leaves its bound an interval before joint 1
    grid = SimpleNamespace(T=1.0, intervals=n, u=u)
    structure = [(("+", "-"), 0.5), (("0", "0"), 0.5)]
    assert rest_entered_singular(structure, grid, u_max) == [
        (("+", "-"), pytest.approx(0.45)), (("+", "S"), pytest.approx(0.05)),
        (("0", "0"), 0.5)]
    u[9, 1] = -u_max  # both leave together: nothing to insert
    assert rest_entered_singular(structure, grid, u_max) is None
    u[8:10, 0] = 0.3  # joint 1 two intervals first
    assert rest_entered_singular(structure, grid, u_max)[:2] == [
        (("+", "-"), pytest.approx(0.4)), (("S", "-"), pytest.approx(0.1))]
    assert rest_entered_singular([(("+", "-"), 1.0)], grid, u_max) is None  # no rest
    u[:10] = [u_max, -u_max]
    u[5, 0] = 0.995 * u_max  # a dip inside the arc (read as part of it) is not a leaving
    assert rest_entered_singular(structure, grid, u_max) is None


def test_a_blip_beside_a_singular_arc_is_dropped_when_it_is_not_wanted():
    """Without the blip the refinement converges, and is as fast as with it (to 1e-12)."""
    from somersault.planners.time_optimal import refine

    body, x0, target, u_max, momentum = BLURRED_ENTRY
    fastest = plan(body, x0, target, u_max=u_max, momentum=momentum, method="time-optimal")
    assert "without the blip (+,+)" in fastest.refinement_status
    structure = detect_structure(fastest.transcription, u_max)
    assert len(fastest.arcs) == len(structure) - 1
    whole = refine(body, x0, target, structure, u_max=u_max, momentum=momentum)
    assert fastest.T <= whole.durations.sum() * (1 + 1e-12)
    assert np.max(np.abs(fastest.final_error)) <= 1e-7


@pytest.mark.parametrize("before, arc, after, blip", [
    (("+", "-"), ("-", "-"), ("S", "-"), True),  # joint 1 + -> - -> S: a blurred entry
    (("S", "+"), ("+", "+"), ("-", "+"), True),  # joint 1 S -> + -> -: a blurred exit
    (("-", "+"), ("-", "-"), ("-", "S"), True),  # the same for joint 2
    (("S", "-"), ("+", "-"), ("+", "S"), False),  # joint 1 switches, then joint 2 enters
    (("+", "-"), ("-", "-"), ("+", "-"), False),  # no singular arc beside
    (("S", "-"), ("+", "-"), ("S", "-"), False),  # joint 1 from S back to S
    (("+", "-"), ("-", "-"), ("0", "0"), False),  # beside a rest both joints change
    (("0", "0"), ("+", "+"), ("+", "S"), False),
])
def test_a_blip_is_one_joint_s_short_detour_beside_its_singular_arc(before, arc, after, blip):
    """A short bang arc across which one joint changes, singular on one side."""
    from somersault.planners.time_optimal.refinement import blips

    structure = [(before, 0.1), (arc, 0.005), (after, 0.1)]
    assert blips(structure, 0.01) == ([1] if blip else [])
    assert blips(structure, 0.003) == []  # not short on a finer grid
    assert blips(structure[:2], 0.01) == blips(structure[1:], 0.01) == []  # never an end arc
    assert blips(structure + [(before, 0.1), (arc, 0.005), (after, 0.1)],
                 0.01) == ([1, 4] if blip else [])


def test_two_short_arcs_side_by_side_are_not_blips():
    """S -> + -> - -> S: dropped together they would leave two (S,+) arcs in a row."""
    from somersault.planners.time_optimal.refinement import blips

    ring = [(("-", "+"), 0.2), (("S", "+"), 0.05), (("+", "+"), 0.005), (("-", "+"), 0.005),
            (("S", "+"), 0.05), (("-", "+"), 0.2)]
    assert blips(ring, 0.01) == []
    ring[3] = (("-", "+"), 0.05)  # no longer short: the first is a blip of its own
    assert blips(ring, 0.01) == [2]


def test_two_blips_around_a_singular_arc_are_dropped_together():
    """Held at zero together they give a KKT point of the whole structure, and the law.

    The grid: a 12-interval multi-start's fastest answer carried onto 120
    intervals, in the working problem (see WORKING_SPEED). (The method itself,
    with its random bang-bang starts, ends in another basin of this motion,
    with one blip.)
    """
    ca = pytest.importorskip("casadi")
    from somersault.planners.time_optimal import (WORKING_SPEED, refine_without_blips,
                                                  transcribe, working_scale)
    from somersault.planners.time_optimal.refinement import _multipliers, blips
    from somersault.planners.time_optimal.shooting import single_shooting

    body, x0, target, u_max, momentum = TWO_BLIPS
    c = working_scale(u_max)
    u_max, momentum = WORKING_SPEED, momentum / c
    coarse = transcribe(body, x0, target, u_max=u_max, momentum=momentum, intervals=12,
                        tolerance=1e-6)
    grid = transcribe(body, x0, target, u_max=u_max, momentum=momentum, intervals=120,
                      substeps=1, warm_start=coarse)
    structure = detect_structure(grid, u_max)
    held = blips(structure, grid.T / grid.intervals)
    assert len(held) == 2 and held[1] - held[0] == 2  # around the one arc between them
    refined = refine_without_blips(body, x0, target, structure, grid.T / grid.intervals,
                                   u_max=u_max, momentum=momentum)
    named = ", ".join(f"({'%s,%s' % structure[i][0]}) (arc {i + 1})" for i in held)
    assert f"without the blips {named}" in refined.status
    assert refined.singular == "law" and refined.durations.sum() <= grid.T
    assert np.all(refined.durations[held] == 0.0)  # held at zero length: set, not computed
    # Each blip's insertion derivative, from the whole Jacobian of the end and
    # entry conditions with the kept arcs' least-squares multipliers: >= 0 to 1e-6.
    durations, equalities, _, _, _, _, _ = single_shooting(body, x0, target, structure,
                                                        u_max=u_max, momentum=momentum)
    jacobian = np.asarray(ca.Function("j", [durations], [ca.jacobian(equalities, durations)])(
        refined.durations))
    kept = [i for i in range(len(structure)) if i not in held]
    derivatives = 1.0 + jacobian[:, held].T @ _multipliers(jacobian[:, kept])
    assert np.all(derivatives >= -1e-6)
    # IPOPT stops at its acceptable level here (dual infeasibility <= 1e-6):
    # its bound multipliers agree with these to 2e-8.
    np.testing.assert_allclose(-refined.duration_multipliers[held], derivatives, atol=1e-7)


@pytest.mark.parametrize("case, wanted", [("BLURRED_ENTRY", False), ("SHORT_BANG_ARC", True)])
def test_an_arc_held_at_zero_length_gives_its_insertion_derivative(case, wanted):
    """Held at zero: the answer without the arc, and IPOPT's bound multiplier is −(1 + J_τᵀν).

    Checked against the structure refined without the arc, and the derivative
    against the whole Jacobian (CasADi's) of the end and entry conditions and
    of the singular rates at their bound, with the least-squares multipliers
    of the kept arcs: about zero for the unwanted blip, clearly negative for
    the needed short arc (whose answer has a singular rate at its bound: the
    equalities alone give −1.5e-3 instead of −1.9e-2).
    """
    ca = pytest.importorskip("casadi")
    from somersault.planners.time_optimal import refine
    from somersault.planners.time_optimal.refinement import _multipliers
    from somersault.planners.time_optimal.shooting import single_shooting

    body, x0, target, u_max, momentum = globals()[case]
    fastest = plan(body, x0, target, u_max=u_max, momentum=momentum, method="time-optimal")
    structure = detect_structure(fastest.transcription, u_max)
    interval = fastest.transcription.T / fastest.transcription.intervals
    [short] = [i for i, (kinds, duration) in enumerate(structure) if 0 < i < len(structure) - 1
               and "S" not in kinds and duration < 3 * interval]
    held = refine(body, x0, target, structure, u_max=u_max, momentum=momentum, held=(short,))
    kept = [i for i in range(len(structure)) if i != short]
    without = refine(body, x0, target, [structure[i] for i in kept], u_max=u_max,
                     momentum=momentum)
    assert held.durations[short] == 0.0
    np.testing.assert_allclose(held.durations[kept], without.durations, atol=1e-10)
    durations, equalities, rates, _, _, _, _ = single_shooting(body, x0, target, structure,
                                                            u_max=u_max, momentum=momentum)
    jacobian, values, rate_jacobian = (np.asarray(v) for v in ca.Function(
        "j", [durations], [ca.jacobian(equalities, durations), rates,
                           ca.jacobian(rates, durations)])(held.durations))
    active = np.abs(np.abs(values.ravel()) - u_max) < 1e-7
    assert active.sum() == (1 if wanted else 0)
    jacobian = np.vstack([jacobian, rate_jacobian[active]])
    derivative = 1.0 + jacobian[:, short] @ _multipliers(jacobian[:, kept])
    assert (derivative < -1e-4) if wanted else (abs(derivative) < 1e-6)
    assert -held.duration_multipliers[short] == pytest.approx(derivative, rel=1e-6, abs=1e-10)
    np.testing.assert_allclose(held.duration_multipliers[kept], 0.0, atol=1e-8)


def test_a_wanted_short_arc_is_kept():
    """Read as a blip (on a grid taken twice as coarse), a needed arc fails the KKT test."""
    from somersault.planners.time_optimal import refine
    from somersault.planners.time_optimal.refinement import refine_without_blips

    body, x0, target, u_max, momentum = SHORT_BANG_ARC
    fastest = plan(body, x0, target, u_max=u_max, momentum=momentum, method="time-optimal")
    structure = detect_structure(fastest.transcription, u_max)
    interval = fastest.transcription.T / fastest.transcription.intervals
    assert refine_without_blips(body, x0, target, structure, interval, u_max=u_max,
                                momentum=momentum) is None  # no blip on its own grid
    assert refine_without_blips(body, x0, target, structure, 2 * interval, u_max=u_max,
                                momentum=momentum) is None  # the test rejects it
    short = [i for i, (kinds, duration) in enumerate(structure) if duration < 3 * interval]
    assert len(short) == 1
    without = refine(body, x0, target, [a for i, a in enumerate(structure) if i != short[0]],
                     u_max=u_max, momentum=momentum)
    assert without.durations.sum() > fastest.T * (1 + 1e-5)  # it was slower indeed


def test_a_refinement_stopped_early_is_projected_onto_its_end_conditions(nam2003, monkeypatch):
    """IPOPT stopped after 10 iterations: projected and polished, the same T as converged.

    The baseline runs IPOPT to convergence (1000 iterations allowed). Without
    the Newton polish the projection alone misses T by ~1e-10 (relative); the
    durations may differ, as this structure is nearly flat along one of them.
    """
    from somersault.planners.time_optimal import refinement

    x0 = (0.30473822317597543, -0.5309795966603521, 0.0)
    target = (-0.06505244777485797, 0.4741861932592554, 7.386065648651293)
    monkeypatch.setattr(refinement, "MAX_ITERATIONS", 1000)
    converged = plan(nam2003, x0, target, u_max=4.0, momentum=70.0, method="time-optimal")
    assert "Gauss-Newton" not in converged.refinement_status
    monkeypatch.setattr(refinement, "MAX_ITERATIONS", 10)
    stopped = plan(nam2003, x0, target, u_max=4.0, momentum=70.0, method="time-optimal")
    assert "Gauss-Newton" in stopped.refinement_status
    assert stopped.singular_arcs == "law"
    assert np.max(np.abs(simulate(nam2003, x0, stopped, momentum=70.0).final_error)) <= 1e-7
    assert stopped.T == pytest.approx(converged.T, rel=1e-12)
    assert stopped.pontryagin.holds and stopped.pontryagin.hamiltonian <= 1e-8


def test_singular_rates_that_break_the_bound_are_bounded_again(monkeypatch):
    """A dive whose singular-arc law breaks u_max at the start (by 1.2 %).

    The refinement bounds the rates at the singular arcs' ends from the
    start; the motion keeps |u| <= u_max everywhere and lands. Forced
    through the other path (solved without the bounds, then again with every
    step's), its unbounded answer taken for one that breaks the bound, it
    ends at the same T.
    """
    from somersault.planners.time_optimal import refinement

    body, x0, target, u_max, momentum = SHORT_BANG_ARC
    checks = []
    within = refinement._within
    monkeypatch.setattr(refinement, "_within",
                        lambda rates, u_max: checks.append(within(rates, u_max)) or checks[-1])
    fastest = plan(body, x0, target, u_max=u_max, momentum=momentum, method="time-optimal")
    assert checks[:2] == [False, True]  # the start broke the bound; the answer keeps it
    assert fastest.singular_arcs == "law"
    t = np.linspace(0.0, fastest.T, 2001)
    assert np.max(np.abs(fastest.u(t))) <= u_max * (1 + 1e-9)
    assert np.max(np.abs(simulate(body, x0, fastest, momentum=momentum).final_error)) <= 1e-7
    checks.clear()
    monkeypatch.setattr(refinement, "_within", lambda rates, u_max: checks.append(
        within(rates, u_max) if len(checks) > 1 else not checks) or checks[-1])
    other = plan(body, x0, target, u_max=u_max, momentum=momentum, method="time-optimal")
    assert checks[:2] == [True, False]  # the start passes; unbounded, the answer does not
    assert other.T == pytest.approx(fastest.T, rel=1e-12)
    assert np.max(np.abs(other.u(np.linspace(0.0, other.T, 2001)))) <= u_max * (1 + 1e-9)


def test_the_bounded_pass_starts_again_from_the_grid(monkeypatch):
    """A dive whose unbounded refinement is taken for one that breaks u_max: bounded, it
    starts from the grid.

    The grid's durations keep the singular rates within u_max (so the
    refinement first solves without their bounds). An unbounded answer that
    breaks them may have run far along a direction the bound forbids (an arc
    shrunk to nothing, the rates well past u_max): the bounded pass starts
    again from the grid's durations, converges (no projection), keeps
    |u| <= u_max and lands, no slower than the grid.
    """
    import casadi

    from somersault.planners.time_optimal import refinement

    body, x0, target, u_max, momentum = FLAT_VALLEY
    starts, peaks = [], []
    nlpsol, within = casadi.nlpsol, refinement._within

    def recording(name, *args, **kwargs):
        solver = nlpsol(name, *args, **kwargs)
        if name != "refinement":
            return solver

        def solve(**options):
            starts.append(np.array(options["x0"], float))
            return solver(**options)

        return type("Recorded", (), {"__call__": staticmethod(solve),
                                     "stats": staticmethod(solver.stats)})()

    monkeypatch.setattr(casadi, "nlpsol", recording)
    monkeypatch.setattr(refinement, "_within", lambda rates, u_max: peaks.append(
        float(np.max(np.abs(rates))) / u_max) or (within(rates, u_max) and len(peaks) != 2))
    # Without repairs (which refine again, from other durations): the refinement's two passes.
    fastest = plan(body, x0, target, u_max=u_max, momentum=momentum, method="time-optimal",
                   repairs=0)
    # The unbounded pass and the bounded one.
    assert peaks[0] <= 1.0  # the grid kept the bound
    assert len(starts) == 2
    np.testing.assert_array_equal(starts[1], starts[0])  # the bounded pass: the grid again
    assert "Maximum_Iterations" not in fastest.refinement_status
    assert fastest.singular_arcs == "law"
    assert np.max(np.abs(fastest.u(np.linspace(0.0, fastest.T, 4001)))) <= u_max * (1 + 1e-9)
    assert np.max(np.abs(simulate(body, x0, fastest, momentum=momentum).final_error)) <= 1e-7
    assert fastest.T <= fastest.transcription.T


def test_a_long_motion_gets_a_finer_basin_search(nam2003):
    """A 5 s falling-cat motion: 8 coarse intervals of ~0.7 s alone pick a basin 8 % slower.

    The further multi-starts (24 intervals, and intervals of at most
    COARSE_INTERVAL) find the same motion as a search that starts from 24
    intervals (and takes a long-motion path too). (At the working speed,
    4 rad/s, so that the grids' seconds are the motion's.)
    """
    from somersault.planners.time_optimal import COARSE_INTERVAL, WORKING_SPEED

    x0, target = (1.5, -1.5, 0.0), (-1.5, 1.5, -1.0)
    fastest = plan(nam2003, x0, target, u_max=WORKING_SPEED, momentum=0.0,
                   method="time-optimal")
    assert fastest.coarse_transcription.intervals >= fastest.T / COARSE_INTERVAL
    on_24 = plan(nam2003, x0, target, u_max=WORKING_SPEED, momentum=0.0, method="time-optimal",
                 intervals=24)
    assert fastest.T == pytest.approx(on_24.T, rel=1e-9)
    assert np.max(np.abs(simulate(nam2003, x0, fastest, momentum=0.0).final_error)) <= 1e-7


def test_plan_command_with_time_optimal_json(capsys, reference):
    assert main(["plan", "--method", "time-optimal", *PAPER_ARGS, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["method"] == "time-optimal"
    assert data["T"] == pytest.approx(reference.T, abs=REFERENCE_TOLERANCE)
    assert len(data["final_error"]) == 3 and max(map(abs, data["final_error"])) <= 1e-7
    for arc in data["arcs"]:
        assert set(arc) >= {"t_start", "t_end", "u", "kind"}
        assert len(arc["kind"]) == 2
    assert data["pontryagin"]["holds"] is True


def test_comparison_figure(fastest, paper_plan):
    plot = plot_comparison({"time-optimal": fastest, "two-switch": paper_plan})
    assert len(plot.artists["axes"]) == 4
    for label, p in (("time-optimal", fastest), ("two-switch", paper_plan)):
        x, y = plot.artists[label]["path"].get_data()
        assert (x[0], y[0]) == pytest.approx(p.x0[:2])
        assert (x[-1], y[-1]) == pytest.approx(p.target[:2], abs=1e-7)
        t, theta = plot.artists[label]["theta"].get_data()
        assert t[-1] == pytest.approx(p.T) and theta[-1] == pytest.approx(p.target[2], abs=1e-7)


def test_without_casadi_the_message_names_the_extra():
    code = ("import sys; sys.modules['casadi'] = None; from somersault.cli import main; "
            f"sys.exit(main(['plan', '--method', 'time-optimal', *{PAPER_ARGS!r}]))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=False)
    assert result.returncode == EXIT_FAILED  # a computation that could not run, not a usage error
    assert "'optimal' extra" in result.stderr and result.stderr.count("\n") == 1


def test_modulo_2pi_finds_a_target_a_whole_turn_away(nam2003):
    x0 = (0.3, -0.2, 1.0)
    already = plan(nam2003, x0, (0.3, -0.2, 1.0 + 2 * math.pi), u_max=4.0, momentum=70.0,
                   method="time-optimal", modulo_2pi=True)
    assert already.T == 0.0 and already.turns == -1
    assert already.requested_target[2] == pytest.approx(1.0 + 2 * math.pi)


def test_a_target_a_hair_ahead_along_the_drift(nam2003):
    x0 = (0.3, -0.2, 1.0)
    nudge = plan(nam2003, x0, (0.3, -0.2, 1.0 + 1e-4), u_max=4.0, momentum=70.0,
                 method="time-optimal")
    drift = float(somersault.dynamics.body_rate(nam2003, x0, (0.0, 0.0), 70.0))
    assert nudge.T <= 1e-4 / drift * (1 + 1e-9)  # holding still would take this long
    assert np.max(np.abs(simulate(nam2003, x0, nudge, momentum=70.0).final_error)) <= 1e-7


def test_numeric_functions_give_casadis_values(nam2003):
    """Buffered evaluation = an ordinary call: vectors, matrices, several and sparse outputs."""
    ca = pytest.importorskip("casadi")
    from somersault.planners.casadi_model import NumericFunction, symbolic_model

    model = symbolic_model(nam2003, 70.0)
    variational = NumericFunction(model.variational)  # outputs (12,), (1, 3), (2, 3)
    rng = np.random.default_rng(3)
    for _ in range(5):
        x, Lam, u = rng.normal(size=3), rng.normal(size=(3, 3)), rng.normal(size=2)
        expected = [np.asarray(v) for v in model.variational(x, Lam, u)]
        got = variational(x, Lam.ravel(order="F"), u)
        assert [g.shape for g in got] == [(12,), (1, 3), (2, 3)]
        for g, e in zip(got, expected):
            np.testing.assert_array_equal(g, e.reshape(g.shape))
    y = ca.SX.sym("y", 2)
    sparse = NumericFunction(ca.Function("s", [y], [ca.vertcat(y[0], ca.SX(1, 1), y[1] ** 2)]))
    np.testing.assert_array_equal(sparse([2.0, 3.0]), [2.0, 0.0, 9.0])
    first = sparse([1.0, 1.0])
    sparse([5.0, 5.0])
    np.testing.assert_array_equal(first, [1.0, 0.0, 1.0])  # each call returns its own array
    with pytest.raises(ValueError, match="input 0 of s has 2 entries, got 1"):
        sparse(1.0)  # no broadcasting
    with pytest.raises(ValueError, match="input 0 of f is not dense"):
        z = ca.SX.sym("z", ca.Sparsity.lower(2))
        NumericFunction(ca.Function("f", [z], [ca.sum1(z.nz[:])]))


def test_a_structure_with_too_few_free_arcs_is_refused(nam2003):
    from somersault.planners.time_optimal import refine

    x0, target = EXAMPLE.x0, EXAMPLE.target
    two = [(("+", "-"), 0.5), (("-", "+"), 0.5)]
    with pytest.raises(OptimizationError, match="has 2 arcs free to change, too few for its 3"):
        refine(nam2003, x0, target, two, u_max=4.0, momentum=70.0)
    four = two + [(("+", "+"), 0.2), (("-", "-"), 0.2)]
    with pytest.raises(OptimizationError, match="has 2 arcs free to change"):
        refine(nam2003, x0, target, four, u_max=4.0, momentum=70.0, held=(2, 3))


def test_each_body_builds_its_own_nlps_once_and_shares_the_basin_search():
    """A new body builds its model, arcs, laws and fine NLP; a body planned before, nothing.

    Every lru_cache of the package is watched (through functools' cache_info):
    the basin search's NLP serves every body, built at most once per process.
    """
    import dataclasses

    from somersault.planners.time_optimal import transcription as module

    def caches():
        return {f"{name}.{attribute}": value for name, loaded in list(sys.modules.items())
                if name.startswith("somersault") for attribute, value in vars(loaded).items()
                if hasattr(value, "cache_info") and hasattr(value, "cache_clear")}

    def misses_of(body):
        before = {name: cache.cache_info().misses for name, cache in caches().items()}
        fastest = plan(body, EXAMPLE.x0, EXAMPLE.target, u_max=EXAMPLE.u_max,
                       momentum=EXAMPLE.momentum, method="time-optimal")
        after = {name: cache.cache_info().misses for name, cache in caches().items()}
        return fastest, {name: after[name] - before.get(name, 0) for name in after}

    body = dataclasses.replace(EXAMPLE.body(), M=1.001 * EXAMPLE.body().M)
    first, _ = misses_of(body)
    assert first.singular_arcs == "law"
    shared = module._fatrop_solver.cache_info().misses
    _, new = misses_of(dataclasses.replace(EXAMPLE.body(), M=1.002 * EXAMPLE.body().M))
    assert sum(new.values()) >= 4  # the new body's model, arcs, laws and fine NLP
    assert module._fatrop_solver.cache_info().misses == shared
    again, repeated = misses_of(body)
    assert again.T == first.T
    assert sum(repeated.values()) == 0


def test_shifts_beyond_the_accepted_angles_are_not_tried(nam2003):
    """At 1e-6 rad/s the drift suggests a shift of 253,000 turns: not the user's angle."""
    with pytest.raises(SomersaultError) as info:
        plan(nam2003, (-0.5, 0.0, -0.5 * math.pi), (0.0, 0.0, 2.5 * math.pi), u_max=1e-6,
             momentum=70.0, method="time-optimal", modulo_2pi=True)
    assert "target[2]" not in str(info.value) and "1591004" not in str(info.value)


def test_threads_planning_at_once_get_the_serial_answers():
    """CasADi's construction is not thread-safe: planners run one at a time, from any thread."""
    code = """
import math, threading, dataclasses
import somersault
base = somersault.Body.nam2003()
bodies = [dataclasses.replace(base, M=base.M * (1 + 0.05 * i)) for i in range(4)]
x0, target = (-0.5, 0.0, -math.pi / 2), (0.0, 0.0, 2.5 * math.pi)
found = {}
def run(i):
    found[i] = somersault.plan(bodies[i], x0, target, u_max=4.0, momentum=70.0,
                               method="time-optimal").T
threads = [threading.Thread(target=run, args=(i,)) for i in range(4)]
[t.start() for t in threads]; [t.join() for t in threads]
import sys
for name, loaded in list(sys.modules.items()):  # every build again, now one at a time
    for value in list(vars(loaded).values()) if name.startswith("somersault") else ():
        if hasattr(value, "cache_info") and hasattr(value, "cache_clear"):
            value.cache_clear()
serial = [somersault.plan(b, x0, target, u_max=4.0, momentum=70.0, method="time-optimal").T
          for b in bodies]
print(max(abs(found[i] - serial[i]) / serial[i] for i in range(4)), len(found))
"""
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=False, timeout=300)
    assert result.returncode == 0, result.stderr
    difference, count = result.stdout.split()
    assert int(count) == 4 and float(difference) <= 1e-12


def test_an_interrupt_during_a_solve_is_passed_on_not_lost():
    """A SIGINT while the solver runs: the solve finishes, then KeyboardInterrupt is raised."""
    import os
    import signal

    from somersault.planners.casadi_model import solve_quietly

    def interrupted_solve(**arguments):
        os.kill(os.getpid(), signal.SIGINT)  # as Ctrl-C would, while the solver runs
        for _ in range(1000):  # the signal is handled between bytecodes, within the solve
            pass
        return arguments["x0"]

    before = signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a plain process
    try:
        with pytest.raises(KeyboardInterrupt):
            solve_quietly(interrupted_solve, x0=3.0)
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    finally:
        signal.signal(signal.SIGINT, before)


def test_the_benchmarks_textbook_transcription_agrees_with_the_method_s(nam2003):
    """benchmarks/standard_nlp.py (the reference of bench_time_optimal.py) builds on the
    transcription's internals: same starts, same grid, so the same T to the solvers'
    tolerance."""
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    try:
        from standard_nlp import transcribe_standard
    finally:
        sys.path.pop(0)
    options = dict(u_max=4.0, momentum=70.0, intervals=24, substeps=1, tolerance=1e-10)
    standard = transcribe_standard(nam2003, EXAMPLE.x0, EXAMPLE.target, **options)
    ours = transcribe(nam2003, EXAMPLE.x0, EXAMPLE.target, **options)
    assert [run[0] for run in standard.runs] == [run[0] for run in ours.runs]
    assert standard.T == pytest.approx(ours.T, rel=1e-8)


def test_casadis_nan_warnings_go_to_the_log_not_to_stderr(nam2003, capfd, caplog):
    # The falling cat at 4 rad/s from a 24-interval basin search: IPOPT meets a NaN at
    # an iterate of a refinement (status Invalid_Number_Detected, handled like any
    # other failed refinement). CasADi writes its warning to stderr itself; the
    # method keeps it in the somersault.time_optimal logger (tests/test_cli.py: the
    # command line's stderr with another of CasADi's messages).
    with caplog.at_level("DEBUG", logger="somersault.time_optimal"):
        fastest = plan(nam2003, (0.0, 0.0, 0.0), (0.0, 0.0, 0.5), u_max=4.0, momentum=0.0,
                       method="time-optimal", intervals=24)
    assert capfd.readouterr().err == ""
    assert any("NaN detected" in record.getMessage() for record in caplog.records)
    assert np.max(np.abs(simulate(nam2003, fastest.x0, fastest, momentum=0.0).final_error)) <= 1e-7
