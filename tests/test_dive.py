"""Dives: flight time from the ballistics, plans that land at it, ranges, least momentum, MuJoCo."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from PIL import Image
from scipy.optimize import brentq

import somersault
from somersault import InvalidInputError, plan, simulate
from somersault.cli import EXIT_UNREACHABLE, main
from somersault.dive import (
    Dive,
    DiveError,
    Flight,
    feasible_range,
    least_momentum,
    plan_dive,
    verify_dive,
)
from somersault.planners.bang_bang import speed_for_final_time, two_switch_time
from somersault.planners.min_effort import holding_loop, longest_time

# A flight the two-switch plan can meet (T_f = 2.165 s, inside [1.926, 2.925] s) and one it
# cannot (T_f = 1.893 s, a 10 m platform at 4 m/s).
SLOW = Flight(takeoff_velocity=6.0, drop=10.0)
FAST = Flight(takeoff_velocity=4.0, drop=10.0)


@pytest.fixture(scope="module")
def slow_dive(nam2003):
    return Dive(nam2003, 70.0, 4.0, SLOW)


@pytest.mark.parametrize("v0, drop", [(4.0, 10.0), (0.0, 10.0), (6.5, 3.0), (2.0, 0.0)])
def test_flight_time_is_when_the_ballistic_cg_reaches_the_water(v0, drop):
    flight = Flight(takeoff_velocity=v0, drop=drop)
    height = lambda t: v0 * t - 0.5 * 9.81 * t * t + drop  # noqa: E731  (above the water)
    root = brentq(height, 1e-9 if drop > 0 else 1e-6, 20.0, xtol=1e-15)
    assert flight.flight_time == pytest.approx(root, rel=1e-13)
    np.testing.assert_allclose(flight.cg(root), [flight.horizontal_velocity * root, -drop],
                               atol=1e-12)
    assert flight.apex == pytest.approx(v0**2 / (2 * 9.81))


def test_defaults_are_the_papers_dive(nam2003):
    dive = Dive(nam2003, 70.0, 4.0, FAST)
    assert dive.target == pytest.approx((0.0, 0.0, 2.5 * math.pi))
    assert dive.takeoff_posture == pytest.approx((-0.5, 0.0, -0.5 * math.pi))
    backwards = Dive(nam2003, -70.0, 4.0, FAST, somersaults=2.0)
    assert backwards.target[2] == pytest.approx(-0.5 * math.pi - 4 * math.pi)


def test_two_switch_plan_at_reduced_speed_lands_at_the_flight_time(slow_dive):
    planned = plan_dive(slow_dive)
    assert planned.plan.T == pytest.approx(SLOW.flight_time, rel=0, abs=1e-12)
    assert planned.plan.u_max < 4.0 and planned.peak_joint_speed == planned.plan.u_max
    assert np.max(np.abs(planned.final_error)) <= 1e-8
    result = simulate(slow_dive.body, slow_dive.takeoff_posture, planned.plan, momentum=70.0,
                      t_span=(0.0, SLOW.flight_time))
    assert np.max(np.abs(result.final_state - np.array(slow_dive.target))) <= 1e-8


def test_the_lowest_of_several_landing_speeds_is_taken(nam2003):
    """T(u) is not monotone: at T_f = 2.0 s three speeds up to 12 rad/s land; take the lowest."""
    x0, target = (-0.5, 0.0, -0.5 * math.pi), (0.0, 0.0, 2.5 * math.pi)
    speeds = np.linspace(0.05, 12.0, 2400)
    miss = np.array([two_switch_time(nam2003, x0, target, u_max=u, momentum=70.0) - 2.0
                     for u in speeds])
    finite = np.isfinite(miss[:-1]) & np.isfinite(miss[1:])
    crossings = np.flatnonzero(finite & (np.sign(miss[:-1]) != np.sign(miss[1:])))
    assert len(crossings) >= 2  # the dense scan finds several
    lowest = brentq(lambda u: two_switch_time(nam2003, x0, target, u_max=u, momentum=70.0) - 2.0,
                    speeds[crossings[0]], speeds[crossings[0] + 1], xtol=1e-14)
    chosen = speed_for_final_time(nam2003, x0, target, u_max=12.0, momentum=70.0,
                                  final_time=2.0)
    assert chosen == pytest.approx(lowest, rel=1e-9)


def test_min_effort_lands_at_the_flight_time_and_beats_the_two_switch_effort(slow_dive):
    effortless = plan_dive(slow_dive, method="min-effort")
    assert effortless.plan.T == SLOW.flight_time
    assert np.max(np.abs(effortless.final_error)) <= 1e-7
    assert effortless.peak_joint_speed <= 4.0
    two_switch = plan_dive(slow_dive).plan
    effort = sum(arc.duration * (arc.u[0] ** 2 + arc.u[1] ** 2) for arc in two_switch.arcs)
    assert effortless.plan.effort < effort  # the reduced-speed plan is feasible for it
    x = effortless.plan.x(np.linspace(0, SLOW.flight_time, 30))
    result = simulate(slow_dive.body, slow_dive.takeoff_posture, effortless.plan,
                      momentum=70.0, t_eval=np.linspace(0, SLOW.flight_time, 30))
    np.testing.assert_allclose(np.unique(result.t), np.linspace(0, SLOW.flight_time, 30))
    assert np.max(np.abs(x[-1] - np.array(slow_dive.target))) <= 1e-7


def test_a_flight_too_short_for_the_two_switch_plan_gives_its_range(nam2003):
    dive = Dive(nam2003, 70.0, 4.0, FAST)
    low, high = feasible_range(dive, "bang-bang")
    assert FAST.flight_time < low < high
    with pytest.raises(DiveError) as info:
        plan_dive(dive)
    message = str(info.value)
    assert f"{low:.6g}" in message and f"{FAST.flight_time:.6g}" in message
    assert "min-effort" in message  # the method that can meet it
    # The optimised method meets it: it reaches down to the minimum time.
    planned = plan_dive(dive, method="min-effort")
    assert planned.plan.T == FAST.flight_time


def test_a_flight_below_the_minimum_time_fails_for_every_method(nam2003, monkeypatch):
    from somersault.planners import min_effort

    def not_needed(*args, **kwargs):
        raise AssertionError("the upper end of the range was searched for")

    # The range's upper end does not matter below its lower one, and is not searched for.
    monkeypatch.setattr(min_effort, "holding_loop", not_needed)
    monkeypatch.setattr(min_effort, "longest_time", not_needed)
    dive = Dive(nam2003, 70.0, 4.0, Flight(takeoff_velocity=0.0, drop=10.0))  # 1.43 s
    with pytest.raises(DiveError) as info:
        plan_dive(dive, method="min-effort")
    fastest = plan(nam2003, dive.takeoff_posture, dive.target, u_max=4.0, momentum=70.0,
                   method="time-optimal")
    assert dive.flight_time < fastest.T
    assert f"{fastest.T:.6g}" in str(info.value) and f"{dive.flight_time:.6g}" in str(info.value)


#: The tests that need the paper dive's min-effort range (its holding loop and longest motion,
#: seconds each, cached per process) run on one worker.
PAPER_DIVE_RANGE = pytest.mark.xdist_group("paper dive, min-effort range")


@PAPER_DIVE_RANGE
def test_min_effort_range_has_an_upper_end_for_the_paper_dive(nam2003):
    dive = Dive(nam2003, 70.0, 4.0, FAST)
    low, high = feasible_range(dive, "min-effort")
    fastest = plan(nam2003, dive.takeoff_posture, dive.target, u_max=4.0, momentum=70.0,
                   method="time-optimal")
    assert low == pytest.approx(fastest.T, rel=1e-12)
    # Every two-switch plan at a lower joint speed is a motion the min-effort method may take,
    # so the longest motion lasts at least as long as the longest of them (closed form; see
    # test_the_range_reaches_up_to_where_the_target_goes_out_of_reach).
    two_switch_longest = feasible_range(dive, "bang-bang")[1]
    assert high >= two_switch_longest
    # A motion nearly that long exists, and longer than any two-switch plan: 10 ms short of
    # the upper end, the min-effort plan stays within the bound and lands in the independent
    # simulation (to the 1e-7 rad of the min-effort tests above).
    assert high - 1e-2 > two_switch_longest
    longest = plan(nam2003, dive.takeoff_posture, dive.target, u_max=4.0, momentum=70.0,
                   method="min-effort", final_time=high - 1e-2)
    result = simulate(nam2003, dive.takeoff_posture, longest, momentum=70.0)
    assert result.t[-1] == pytest.approx(high - 1e-2, rel=1e-12)
    assert np.max(np.abs(result.final_state - np.array(dive.target))) <= 1e-7
    assert np.max(np.abs(result.u)) <= 4.0 * (1 + 1e-12)
    # None a little longer is found: a flight 20 ms past the upper end is refused.
    velocity = brentq(lambda v: Flight(takeoff_velocity=v, drop=10.0).flight_time - high - 0.02,
                      0.0, 20.0, xtol=1e-14)
    too_long = Dive(nam2003, 70.0, 4.0, Flight(takeoff_velocity=velocity, drop=10.0))
    with pytest.raises(DiveError) as info:
        plan_dive(too_long, method="min-effort")
    assert f"{high:.6g}" in str(info.value)


@PAPER_DIVE_RANGE
def test_holding_loops_decide_whether_the_body_can_wait(nam2003):
    strong = holding_loop(nam2003, u_max=4.0, momentum=70.0)
    assert not strong.holds and strong.rate > 3.0
    weak = holding_loop(nam2003, u_max=4.0, momentum=3.0)
    assert weak.holds and weak.rate < 0.0
    # The loop really turns the body backwards: the longest motion runs into any cap.
    x0, target = (-0.5, 0.0, -0.5 * math.pi), (0.0, 0.0, 2.5 * math.pi)
    assert longest_time(nam2003, x0, target, u_max=4.0, momentum=3.0, cap=15.0,
                        intervals=60) is None


def test_least_momentum_for_the_paper_dive(nam2003, monkeypatch):
    from somersault.planners import time_optimal
    from somersault.planners.time_optimal import WORKING_SPEED

    trials = []

    def recorded(*args, **kwargs):  # every trial transcribes the working problem
        trials.append((kwargs["u_max"], kwargs["momentum"]))
        return transcribe(*args, **kwargs)

    transcribe = time_optimal.transcribe
    monkeypatch.setattr(time_optimal, "transcribe", recorded)
    dive = Dive(nam2003, 70.0, 4.0, FAST)
    solution = least_momentum(dive)
    monkeypatch.undo()
    # The working problem's joint speed, the one the method's grids are made for.
    assert len(trials) == solution.iterations >= 5
    assert all(u_max == WORKING_SPEED for u_max, _ in trials)
    assert 0 < solution.momentum < 70.0
    assert 0.0 <= solution.margin < 0.01
    assert solution.minimum_time <= FAST.flight_time
    below = plan(nam2003, dive.takeoff_posture, dive.target, u_max=4.0,
                 momentum=solution.infeasible_below, method="time-optimal")
    assert below.T > FAST.flight_time
    assert (solution.momentum - solution.infeasible_below) / solution.momentum <= 2e-3
    # Starting from no momentum at all finds the same answer.
    assert least_momentum(Dive(nam2003, 0.0, 4.0, FAST)).momentum == pytest.approx(
        solution.momentum, rel=2e-3)


def test_a_dive_the_limbs_alone_can_do_needs_no_momentum(nam2003, capsys):
    dive = Dive(nam2003, 70.0, 4.0, FAST, somersaults=0.0)
    solution = least_momentum(dive)
    assert solution.momentum == 0.0 and solution.infeasible_below is None
    assert solution.minimum_time <= FAST.flight_time
    assert main([*DIVE[:-2], "--somersaults", "0", "--takeoff-velocity", "4",
                 "--solve-for", "momentum", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["momentum"] == 0.0 and data["infeasible_below"] is None
    assert data["minimum_time"] <= data["flight_time"]


def test_mujoco_with_gravity_follows_the_parabola_and_lands(slow_dive):
    for method in ("bang-bang", "min-effort"):
        planned = plan_dive(slow_dive, method=method)
        result, deviation = verify_dive(planned)
        assert abs(result.theta_error) <= 2e-5
        assert deviation <= 1e-8
        assert result.momentum_drift <= 1e-6
        assert result.settings["gravity"] == 9.81


@pytest.mark.parametrize("kwargs, field", [
    (dict(drop=-1.0), "drop"), (dict(drop=math.nan), "drop"),
    (dict(takeoff_velocity=-2.0), "takeoff_velocity"),
    (dict(takeoff_velocity=math.inf), "takeoff_velocity"), (dict(gravity=0.0), "gravity"),
    (dict(gravity=-9.81), "gravity"), (dict(horizontal_velocity=math.nan), "horizontal_velocity"),
    (dict(takeoff_velocity=0.0, drop=0.0), "drop"), (dict(drop=1e300), "drop"),
    (dict(takeoff_velocity=1e300), "takeoff_velocity"), (dict(gravity=1e-300), "gravity"),
    (dict(gravity=1e300), "gravity"), (dict(horizontal_velocity=-1e300), "horizontal_velocity"),
    (dict(drop=True), "drop"), (dict(takeoff_velocity=1e3, drop=1e5, gravity=1e-3), "drop"),
])
def test_bad_flights_name_the_field(kwargs, field):
    arguments = dict(takeoff_velocity=4.0, drop=10.0)
    arguments.update(kwargs)
    with pytest.raises(InvalidInputError) as info:
        Flight(**arguments)
    assert info.value.field == field


@pytest.mark.parametrize("kwargs, field", [
    (dict(somersaults=-1.0), "somersaults"), (dict(somersaults=math.nan), "somersaults"),
    (dict(u_max=0.0), "u_max"), (dict(takeoff_posture=(0.0, 0.0)), "takeoff_posture"),
    (dict(entry_joints=(0.0, math.inf)), "entry_joints[1]"), (dict(momentum=math.nan), "momentum"),
    (dict(momentum=1e308), "momentum"), (dict(u_max=1e-308), "u_max"),
    (dict(somersaults=1e300), "somersaults"), (dict(takeoff_posture=(0.0, 0.0, 1e300)),
                                              "takeoff_posture[2]"),
])
def test_bad_dives_name_the_field(nam2003, kwargs, field):
    arguments = dict(body=nam2003, momentum=70.0, u_max=4.0, flight=FAST)
    arguments.update(kwargs)
    with pytest.raises(InvalidInputError) as info:
        Dive(**arguments)
    assert info.value.field == field


def test_time_optimal_takes_no_final_time(nam2003, slow_dive):
    for options in (dict(method="time-optimal", final_time=2.0),  # its T is the minimum time
                    dict(method="min-effort"),  # which needs one
                    dict(final_time=-1.0)):
        with pytest.raises(InvalidInputError) as info:
            plan(nam2003, slow_dive.takeoff_posture, slow_dive.target, u_max=4.0,
                 momentum=70.0, **options)
        assert info.value.field == "final_time"


DIVE = ["dive", "--body", "nam2003", "--momentum", "70", "--u-max", "4", "--drop", "10",
        "--somersaults", "1.5"]


def test_dive_command_json_and_animation(capsys, tmp_path):
    assert main([*DIVE, "--takeoff-velocity", "6", "--json", "--out", str(tmp_path)]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("flight_time", "T", "method", "peak_joint_speed", "final_error",
                "feasible_range"):
        assert key in data
    assert data["T"] == pytest.approx(data["flight_time"], abs=1e-12)
    assert data["method"] == "bang-bang" and max(map(abs, data["final_error"])) <= 1e-8
    low, high = data["feasible_range"]
    assert low <= data["flight_time"] <= high
    with Image.open(tmp_path / "dive.gif") as gif:
        assert gif.n_frames >= 30
    assert (tmp_path / "dive.mp4").stat().st_size > 10000


@PAPER_DIVE_RANGE
def test_dive_command_min_effort(capsys):
    assert main([*DIVE, "--takeoff-velocity", "4", "--method", "min-effort", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["method"] == "min-effort" and data["feasible_range"][1] is not None
    low, high = data["feasible_range"]
    assert low <= data["flight_time"] <= high


@pytest.mark.parametrize("extra, named", [
    (["--takeoff-velocity", "-1"], ("takeoff_velocity", "-1")),
    (["--takeoff-velocity", "nan"], ("takeoff_velocity", "nan")),
    (["--takeoff-velocity", "4", "--gravity", "0"], ("gravity",)),
    (["--takeoff-velocity", "4", "--somersaults", "-2"], ("somersaults", "-2")),
])
def test_dive_command_bad_input(capsys, extra, named):
    assert main([*DIVE[:-2], *extra]) == 2  # DIVE ends with --somersaults 1.5, the default
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert all(word in err for word in named), err


def test_dive_command_out_of_the_methods_range(capsys):
    assert main([*DIVE, "--takeoff-velocity", "4"]) == EXIT_UNREACHABLE
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"{FAST.flight_time:.6g}" in err and "bang-bang" in err


@pytest.mark.parametrize("drop, velocity, named", [
    ("-10", "4", ("drop", "-10")),
    ("0", "0", ("drop", "takeoff_velocity")),
    ("inf", "4", ("drop", "inf")),
])
def test_flights_that_cannot_be_from_the_command_line(capsys, drop, velocity, named):
    assert main(["dive", "--momentum", "70", "--u-max", "4", "--drop", drop,
                 "--takeoff-velocity", velocity]) == 2
    err = capsys.readouterr().err
    assert all(word in err for word in named) and err.count("\n") == 1


def test_gravity_does_not_change_the_rotation_of_a_dive(slow_dive):
    planned = plan_dive(slow_dive)
    falling, _ = verify_dive(planned)
    floating = somersault.verify(slow_dive.body, planned.plan)
    assert abs(falling.theta_error - floating.theta_error) < 1e-9
    assert falling.initial_momentum == pytest.approx(70.0, rel=1e-12)


def test_the_range_reaches_up_to_where_the_target_goes_out_of_reach(nam2003):
    """Below about 0.17 rad/s the target is out of reach; T is largest at that edge."""
    x0, target = (-0.5, 0.0, -0.5 * math.pi), (0.0, 0.0, 2.5 * math.pi)
    from somersault.planners.bang_bang import two_switch_range

    low, high = two_switch_range(nam2003, x0, target, u_max=4.0, momentum=70.0)
    edge = brentq(lambda u: 0.5 if math.isfinite(two_switch_time(
        nam2003, x0, target, u_max=u, momentum=70.0)) else -0.5, 0.1, 0.2, xtol=1e-13)
    assert high == pytest.approx(two_switch_time(nam2003, x0, target, u_max=edge + 1e-12,
                                                 momentum=70.0), abs=1e-9)
    just_inside = plan(nam2003, x0, target, u_max=4.0, momentum=70.0, final_time=high - 1e-3)
    assert just_inside.T == pytest.approx(high - 1e-3, abs=1e-12)


def test_zero_momentum_dives_get_an_error_not_a_crash(nam2003):
    dive = Dive(nam2003, 0.0, 4.0, Flight(takeoff_velocity=1.0, drop=10.0), somersaults=0.0,
                takeoff_posture=(-0.5, 0.0, 0.0))
    with pytest.raises(somersault.UnreachableTargetError):
        feasible_range(dive, "bang-bang")
    with pytest.raises(DiveError):
        plan_dive(dive)


def test_the_entry_angle_limit_is_on_the_real_entry_angle(nam2003):
    # Takeoff at -999 999 rad and one somersault along P0 > 0 enters at -999 992.7 rad.
    dive = Dive(body=nam2003, momentum=70.0, u_max=4.0, flight=FAST,
                takeoff_posture=(0.0, 0.0, -999999.0), somersaults=1.0)
    assert abs(dive.target[2]) < 1e6
    with pytest.raises(InvalidInputError) as info:
        Dive(body=nam2003, momentum=-70.0, u_max=4.0, flight=FAST,
             takeoff_posture=(0.0, 0.0, -999999.0), somersaults=1.0)
    assert info.value.field == "somersaults"


def test_dive_options_are_checked(nam2003, slow_dive):
    with pytest.raises(InvalidInputError) as info:
        plan_dive(slow_dive, final_time=3.0)
    assert info.value.field == "final_time"  # the flight sets it
    for kwargs, field in ((dict(intervals=0), "intervals"), (dict(intervals=True), "intervals"),
                          (dict(intervals="a"), "intervals"),
                          (dict(largest_factor=0.5), "largest_factor")):
        with pytest.raises(InvalidInputError) as info:
            least_momentum(slow_dive, **kwargs)
        assert info.value.field == field
    # Its answer is confirmed by the time-optimal method, which plans up to 1000 rad/s:
    # refused before the search, not after it.
    with pytest.raises(InvalidInputError) as info:
        least_momentum(Dive(nam2003, 70.0, 1001.0, SLOW))
    assert info.value.field == "u_max"
