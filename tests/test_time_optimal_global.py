"""The time-optimal method's search for the global optimum and its certificate.

A grid misses arcs shorter than its intervals, and on a long motion of many
joint cycles a coarse grid ranks close basins wrongly: the method inserts
arcs where the Pontryagin check finds the sign condition broken, starts
finer multi-starts from random bang-bang inputs, and carries every close
local optimum of its multi-starts onto the fine grid.
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from somersault import Body, InvalidInputError, plan, simulate
from somersault.paper import EXAMPLE
from somersault.planners.time_optimal import PontryaginCheck, transcribe
from somersault.planners.time_optimal.structure import (COLLAPSED, INSERTED,
                                                        with_arcs_of_the_other_bound,
                                                        with_singular_arcs)

# A random body of the peer benchmark (benchmarks/bench_time_optimal_peer.py), rounded:
# 1.7 somersault-equivalents in 1.1 s, 14 arcs with singular ones.
SHORT_ARC = dict(
    body=Body(M=68.12, m1=5.44, m2=17.01, l1=0.601, l2=0.729, r=0.151, J=1.077),
    x0=(-0.2656, 0.1515, 1.7942), target=(-0.9465, 0.9623, 12.6663), u_max=7.154,
    momentum=78.92)


# A long motion of the peer benchmark's kind (bench_time_optimal_peer.cases(seed=24),
# 0.64 turns in 3.2 s): the structure read off the grid breaks the sign condition at the
# start, and the arc of the other bound inserted there collapses the arc before it.
AT_THE_START = dict(
    body=Body(M=61.42013292088816, m1=8.553788905094862, m2=12.011789190431958,
              l1=0.686658802332935, l2=0.6664225955944095, r=0.23777594178455816,
              J=0.9530426613559912),
    x0=(0.3288677006495606, 0.5209448755077792, 1.8112497423150922),
    target=(0.8204805960944466, -0.7710394499955999, 5.860723471016146),
    u_max=3.5939961880973934, momentum=6.089955197323075)


def _plan(case, **options):
    return plan(case["body"], case["x0"], case["target"], u_max=case["u_max"],
                momentum=case["momentum"], method="time-optimal", **options)


def test_an_arc_the_grid_missed_is_inserted_where_the_sign_condition_fails():
    repaired = _plan(SHORT_ARC)  # one round of repairs (the default)
    as_read = _plan(SHORT_ARC, repairs=0)
    check = as_read.pontryagin
    # The structure read off the grid: every condition holds but the sign condition,
    # broken on a bang arc where a short arc of the other bound belongs.
    assert not check.holds and set(check.failures) == {"sign_violation"}
    t, joint, worst = check.sign_violations[0]
    assert worst == check.sign_violation == check.failures["sign_violation"]
    assert worst > check.tolerance
    arc = next(arc for arc in as_read.arcs if arc.t_start <= t < arc.t_end)
    assert arc.kind[joint] in "+-"
    # Inserted and refined, that arc makes the motion faster and certified.
    assert repaired.T < as_read.T
    assert repaired.pontryagin.holds and repaired.pontryagin.failures == {}
    assert len(repaired.arcs) > len(as_read.arcs)
    inserted = [a for a in repaired.arcs if a.kind[joint] not in (arc.kind[joint], "singular")
                and abs(0.5 * (a.t_start + a.t_end) - t) < 0.05 * as_read.T]
    assert inserted and max(a.duration for a in inserted) < 0.01 * as_read.T
    error = simulate(SHORT_ARC["body"], SHORT_ARC["x0"], repaired,
                     momentum=SHORT_ARC["momentum"]).final_error
    assert np.max(np.abs(error)) <= 1e-8


# Another, rounded: 1.1 somersault-equivalents in 2.4 s, with many joint cycles.
SHORT_SINGULAR = dict(
    body=Body(M=51.29, m1=8.187, m2=13.31, l1=0.6286, l2=0.8223, r=0.1251, J=1.651, J1=0.1954,
              J2=0.3446),
    x0=(0.2404, -0.9457, 2.7781), target=(-0.3457, -0.9595, -4.1071), u_max=5.372,
    momentum=-27.23)


def _switches(plan, joint):
    """Times at which ``joint`` switches between its two bounds, the other joint on one bound."""
    return [after.t_start for before, after in zip(plan.arcs, plan.arcs[1:])
            if {before.kind[joint], after.kind[joint]} == {"+", "-"}
            and before.kind[1 - joint] == after.kind[1 - joint] in ("+", "-")]


def test_a_singular_arc_the_grid_read_as_a_switch_is_inserted_there():
    """The grid reads a singular arc shorter than three intervals as a switch.

    The check then finds the joint's switching function of the wrong sign
    just before and just after that switch; with a singular arc inserted
    there and refined, the motion is faster and certified.
    """
    case = SHORT_SINGULAR
    as_read = _plan(case, repairs=0)
    repaired = _plan(case)
    check = as_read.pontryagin
    assert not check.holds and set(check.failures) == {"sign_violation"}
    # Some switch has violations of its joint on both sides.
    straddled = []
    for joint in (0, 1):
        times = [t for t, j, _ in check.sign_violations if j == joint]
        straddled += [(ts, joint) for ts in _switches(as_read, joint)
                      if any(ts - 0.05 < t < ts for t in times)
                      and any(ts < t < ts + 0.05 for t in times)]
    assert straddled
    assert repaired.pontryagin.holds and repaired.singular_arcs == "law"
    assert repaired.T < as_read.T
    inserted = re.search(r"then (\d+) singular arcs? inserted at (switches|a switch) where "
                         r"Pontryagin's sign condition failed on both sides",
                         repaired.refinement_status)
    assert inserted and int(inserted.group(1)) >= len({ts for ts, _ in straddled})
    for ts, joint in straddled:  # each straddled switch is now a singular arc of its joint
        assert any(arc.kind[joint] == "singular" and arc.t_start - 0.02 < ts < arc.t_end + 0.02
                   for arc in repaired.arcs)
        assert not any(abs(t - ts) < 1e-3 for t in _switches(repaired, joint))
    error = simulate(case["body"], case["x0"], repaired, momentum=case["momentum"]).final_error
    assert np.max(np.abs(error)) <= 1e-8


def test_a_singular_arc_is_inserted_over_the_wrong_signed_stretch_around_a_switch():

    refined = ([("+", "-"), ("+", "+"), ("-", "+")], [1.0, 1.0, 1.0])
    # Worst samples 0.1 s before and 0.05 s after the switch of joint 2 at t = 1.
    structure, inserted, dropped = with_singular_arcs(*refined, [(0.9, 1), (1.05, 1)])
    assert (inserted, dropped) == (1, 0)
    kinds = [kind for kind, _ in structure]
    assert kinds == [("+", "-"), ("+", "S"), ("+", "+"), ("-", "+")]
    np.testing.assert_allclose([d for _, d in structure], [0.925, 0.15, 0.925, 1.0],
                               rtol=1e-12)
    # One side only: twice its distance; the nearer switch of the arc (at t = 2 for joint 1).
    structure = with_singular_arcs(*refined, [(1.9, 0)])[0]
    assert [kind for kind, _ in structure] == [("+", "-"), ("+", "+"), ("S", "+"), ("-", "+")]
    np.testing.assert_allclose([d for _, d in structure], [1.0, 0.9, 0.2, 0.9], rtol=1e-12)
    # Never more than a quarter of either neighbour.
    structure = with_singular_arcs(*refined, [(0.1, 1), (1.9, 1)])[0]
    np.testing.assert_allclose([d for _, d in structure], [0.75, 0.5, 0.75, 1.0], rtol=1e-12)
    # An arc between two switches of the joint: the nearer one.
    between = ([("-", "+"), ("+", "+"), ("-", "+")], [1.0, 1.0, 1.0])
    structure = with_singular_arcs(*between, [(1.2, 0)])[0]
    assert [kind for kind, _ in structure] == [("-", "+"), ("S", "+"), ("+", "+"), ("-", "+")]
    np.testing.assert_allclose([d for _, d in structure], [0.8, 0.4, 0.8, 1.0], rtol=1e-12)
    structure = with_singular_arcs(*between, [(1.85, 0)])[0]
    assert [kind for kind, _ in structure] == [("-", "+"), ("+", "+"), ("S", "+"), ("-", "+")]
    np.testing.assert_allclose([d for _, d in structure], [1.0, 0.85, 0.3, 0.85], rtol=1e-12)


def test_no_singular_arc_where_the_other_joint_also_switches_and_collapsed_arcs_go():

    both = ([("+", "-"), ("-", "+")], [1.0, 1.0])
    assert with_singular_arcs(*both, [(0.9, 1), (1.1, 1)]) is None
    singular = ([("S", "-"), ("-", "-")], [1.0, 1.0])  # not between two bounds
    assert with_singular_arcs(*singular, [(1.1, 0)]) is None
    # A collapsed arc goes and its neighbours merge, even with nothing to insert.
    collapsed = ([("+", "-"), ("+", "S"), ("+", "-")], [1.0, 0.5 * COLLAPSED, 1.0])
    structure, inserted, dropped = with_singular_arcs(*collapsed, [])
    assert (inserted, dropped) == (0, 1)
    assert [kind for kind, _ in structure] == [("+", "-")]
    np.testing.assert_allclose(structure[0][1], 2.0, rtol=1e-12)  # its length is dropped too
    kept = ([("+", "-"), ("+", "S"), ("+", "-")], [1.0, 4 * COLLAPSED, 1.0])
    assert with_singular_arcs(*kept, []) is None


def test_an_arc_of_the_other_bound_is_inserted_centred_on_its_place():
    structure = with_arcs_of_the_other_bound([("+", "-"), ("-", "-")], [1.0, 1.0], [(0.5, 1)])
    assert [kind for kind, _ in structure] == [("+", "-"), ("+", "+"), ("+", "-"), ("-", "-")]
    np.testing.assert_allclose([d for _, d in structure],
                               [0.5 - 0.5 * INSERTED, INSERTED, 0.5 - 0.5 * INSERTED, 1.0],
                               rtol=1e-12)


@pytest.mark.parametrize("repairs", [-1, 21, 1.5, "3", True])
def test_bad_repairs_are_refused_naming_the_field(repairs):
    with pytest.raises(InvalidInputError) as info:
        _plan(SHORT_ARC, repairs=repairs)
    assert info.value.field == "repairs"


def test_the_failures_of_a_check_name_each_condition_and_its_measure():
    check = PontryaginCheck(
        costate_final=(0.0, 0.0, 1.0), refinement_costate=(0.0, 0.0, 1.0), hamiltonian=2e-5,
        sign_violation=-1e-3, switch_residual=1e-6, singular_residual=float("nan"),
        entry_multipliers=(), scale=1.0, tolerance=1e-5, holds=False, limit_violation=0.0,
        range_residual=3e-9)
    assert check.failures == {"hamiltonian": 2e-5, "singular_residual": check.singular_residual,
                              "range_residual": 3e-9}
    summary = check.summary()
    assert set(summary["failures"]) == {"hamiltonian", "singular_residual", "range_residual"}
    assert summary["sign_violations"] == []


# Another, rounded: 3.1 somersault-equivalents in 3.1 s, with many joint cycles, where
# the basins lie within a few tenths of a percent of each other.
CLOSE_BASINS = dict(
    body=Body(M=44.11, m1=7.49, m2=9.97, l1=0.649, l2=0.691, r=0.185, J=1.407, J2=0.0931),
    x0=(0.5706, 0.5424, -0.5071), target=(-0.0863, 0.2820, -20.1662), u_max=4.93,
    momentum=-38.86)


def test_a_long_motion_finds_the_best_basin_a_thorough_multi_start_finds():
    """Every start of a 32-interval multi-start carried onto 160 intervals, against the method.

    A grid's motion is a motion of the exact problem (its rates are piecewise
    constant), so none can be faster than the optimum: the method's T must be
    at most the fastest of them. One start alone (the two-switch plan, the
    one a user would pick) ends in a worse basin.
    """
    from somersault.planners.time_optimal import transcription as module

    case = CLOSE_BASINS
    args = (case["body"], case["x0"], case["target"])
    options = dict(u_max=case["u_max"], momentum=case["momentum"])
    fastest = _plan(case)
    # The two-switch plan, four two-arc patterns and two random starts.
    coarse = transcribe(*args, **options, intervals=32)
    assert len(coarse.others) == len(coarse.runs) - 1 == 6  # all converged
    on_fine = [transcribe(*args, **options, intervals=160, substeps=1, warm_start=run).T
               for run in (coarse, *coarse.others)]
    assert len(set(np.round(on_fine, 6))) >= 4  # distinct basins
    assert fastest.T <= min(on_fine) * (1 + 1e-7)
    # The result names the basins it carried onto its fine grid, and refined the fastest.
    carried = [T for _, T in fastest.basins]
    assert len(carried) >= 2 and carried == sorted(carried)
    assert fastest.T <= carried[0] * (1 + 1e-6)  # no slower than its grid, as the method asks
    single = module._initial_guesses(*args, **options, intervals=160)[0][0]
    assert single == "two-switch plan"
    alone = transcribe(*args, **options, intervals=160, substeps=1, guesses=1)
    assert alone.T > fastest.T * (1 + 1e-4)
    error = simulate(case["body"], case["x0"], fastest, momentum=case["momentum"]).final_error
    assert np.max(np.abs(error)) <= 1e-8


# Another, rounded: 1.8 somersault-equivalents in 4.7 s against the drift (P0 -26.8),
# a motion of a dozen joint cycles.
CYCLES = dict(
    body=Body(M=58.43, m1=8.669, m2=8.859, l1=0.685, l2=0.9317, r=0.1702, J=1.536, J2=0.1522),
    x0=(-0.8165, -0.3877, 2.3225), target=(0.6609, 0.5315, -8.9205), u_max=2.5, momentum=-26.8)


def test_a_motion_of_many_joint_cycles_is_no_slower_than_a_multi_start_with_bang_bang_starts():
    """Each of 19 starts of a 24-interval multi-start (the standard seven and twelve random
    bang-bang inputs) carried onto 150 intervals, against the method.

    Each carried answer is a motion of the exact problem, so the method's T
    must be at most the fastest of them; and its basins name the starts they
    came from.
    """
    case = CYCLES
    args = (case["body"], case["x0"], case["target"])
    options = dict(u_max=case["u_max"], momentum=case["momentum"])
    fastest = _plan(case)
    coarse = transcribe(*args, **options, intervals=24, bang_starts=12, tolerance=1e-6)
    assert [name for name, _, _ in coarse.runs][7:] == [f"bang-bang {i}" for i in range(12)]
    on_fine = [transcribe(*args, **options, intervals=150, substeps=1, warm_start=run).T
               for run in (coarse, *coarse.others)]
    assert fastest.T <= min(on_fine) * (1 + 1e-7)
    assert len(fastest.basins) >= 2 and all(isinstance(name, str) for name, _ in fastest.basins)
    error = simulate(case["body"], case["x0"], fastest, momentum=case["momentum"]).final_error
    assert np.max(np.abs(error)) <= 1e-8


def test_random_bang_bang_starts_switch_at_the_bounds_a_seeded_number_of_times():
    from somersault.planners.time_optimal.transcription import _bang_guesses

    guesses = _bang_guesses((0.0, 0.0, 0.0), (1.0, -1.0, 6.0), 4.0, 2.0, 64, 30, seed=3)
    assert len(guesses) == 30
    counts = []
    for name, U, X, T in guesses:
        assert U.shape == (2, 64) and X.shape == (3, 65) and 0.95 * 2.0 <= T <= 1.05 * 2.0
        assert set(np.abs(U).ravel()) == {4.0}
        counts += [int(np.count_nonzero(np.diff(np.sign(row)))) for row in U]
    # Up to one switch per radian of travel (4 rad/s for 2 s), some merged on the grid.
    assert max(counts) <= 8 and len(set(counts)) >= 5
    again = _bang_guesses((0.0, 0.0, 0.0), (1.0, -1.0, 6.0), 4.0, 2.0, 64, 30, seed=3)
    assert all(np.array_equal(a[1], b[1]) for a, b in zip(guesses, again))
    other = _bang_guesses((0.0, 0.0, 0.0), (1.0, -1.0, 6.0), 4.0, 2.0, 64, 30, seed=4)
    assert not all(np.array_equal(a[1], b[1]) for a, b in zip(guesses, other))


@pytest.mark.parametrize("c", [2.5, 0.4])
def test_the_same_request_at_c_times_the_speed_and_momentum_takes_T_over_c(c):
    """(c·u_max, c·P0) is (u_max, P0) with time divided by c: one working problem, one answer.

    The method plans both at its working speed, so the answers agree to the
    digits its solvers give, not to the accuracy of two different grids. (The
    working problems' P0 differ in the last bit, c·P0 / (c·u_max / 4) against
    P0 / (u_max / 4), and the refinement stops at IPOPT's acceptable level:
    T, stationary along the end conditions, agrees to 1e-9; the switching
    times, on which T depends only to second order there, to 1e-6.)
    """
    body = Body.nam2003()
    base, scaled = (plan(body, EXAMPLE.x0, EXAMPLE.target, u_max=3.0 * k, momentum=70.0 * k,
                         method="time-optimal") for k in (1.0, c))
    assert scaled.T * c == pytest.approx(base.T, rel=1e-9)
    assert [arc.kind for arc in scaled.arcs] == [arc.kind for arc in base.arcs]
    np.testing.assert_allclose([arc.t_end * c for arc in scaled.arcs],
                               [arc.t_end for arc in base.arcs], rtol=1e-6)
    for fastest, k in ((base, 1.0), (scaled, c)):
        assert max(abs(rate) for arc in fastest.arcs for rate in arc.u) <= 3.0 * k * (1 + 1e-12)
        error = simulate(body, EXAMPLE.x0, fastest, momentum=70.0 * k).final_error
        assert np.max(np.abs(error)) <= 1e-8


def test_an_empty_tuple_of_warm_starts_is_refused_naming_the_field():
    case = CYCLES
    with pytest.raises(InvalidInputError) as info:
        transcribe(case["body"], case["x0"], case["target"], u_max=case["u_max"],
                   momentum=case["momentum"], intervals=24, warm_start=(), bang_starts=3)
    assert info.value.field == "warm_start"



def test_a_repair_says_what_it_did():
    from somersault.planners.time_optimal.pipeline import _singular_repair

    refined = ([("+", "-"), ("+", "+"), ("-", "+")], [1.0, 1.0, 1.0])
    what, structure = _singular_repair(with_singular_arcs(*refined, [(0.9, 1)]))
    assert what == ("1 singular arc inserted at a switch where Pontryagin's sign condition "
                    "failed on both sides")
    assert len(structure) == 4
    what, _ = _singular_repair(with_singular_arcs(*refined, [(0.9, 1), (1.9, 0)]))
    assert what.startswith("2 singular arcs inserted at switches where")
    collapsed = ([("+", "-"), ("+", "S"), ("+", "-")], [1.0, 0.5 * COLLAPSED, 1.0])
    what, structure = _singular_repair(with_singular_arcs(*collapsed, []))
    assert what == "1 collapsed arc dropped" and [kind for kind, _ in structure] == [("+", "-")]
    assert _singular_repair(with_singular_arcs(*refined, [])) == (None, None)


def test_an_arc_a_repair_collapses_is_dropped_before_the_check():
    """A collapsed arc keeps its conditions, and the check would count it as two switches."""
    as_read = _plan(AT_THE_START, repairs=0)
    assert set(as_read.pontryagin.failures) == {"sign_violation"}
    t, joint, _ = as_read.pontryagin.sign_violations[0]
    assert t < 0.01 * as_read.T  # at the start
    repaired = _plan(AT_THE_START)
    assert "an arc of the other bound inserted" in repaired.refinement_status
    assert repaired.pontryagin.holds
    assert min(arc.duration for arc in repaired.arcs) > COLLAPSED * repaired.T
    assert repaired.arcs[0].kind[joint] != as_read.arcs[0].kind[joint]  # the other bound first
    assert repaired.T <= as_read.T * (1 + 1e-9)
    error = simulate(AT_THE_START["body"], AT_THE_START["x0"], repaired,
                     momentum=AT_THE_START["momentum"]).final_error
    assert np.max(np.abs(error)) <= 1e-8
