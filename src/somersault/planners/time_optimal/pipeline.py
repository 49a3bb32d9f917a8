"""Planners layer, time-optimal method: the pipeline from basin search to landed motion."""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from types import SimpleNamespace

import numpy as np

from ..._namespace import public_dir
from ..._validation import ANGLE_LIMIT, integer_option
from ...body import JOINT_LIMIT_TOLERANCE, Body
from ...errors import (MODULO_2PI_HINT, OptimizationError, SomersaultError)
from .._registry import register
from ..casadi_model import serialized, symbolic_model
from .arcs import build_arcs, provisional_arcs, sub_arcs
from .refinement import refine, refine_piecewise, refine_without_blips
from .structure import (detect_structure, merged, rest_entered_singular, structure_of,
                        structure_text, with_arcs_of_the_other_bound, with_singular_arcs)
from .transcription import Transcription, TranscriptionError, transcribe
from .guards import (LONGEST_MOTION, WORKING_SPEED, _check_drift_reach, _check_scale, _duration,
                     working_scale)
from .pontryagin import pontryagin_check
from .result import TimeOptimalPlan, _at_target

__all__ = ["plan_time_optimal", "SIMULATION_TOLERANCE", "SLOWER_TOLERANCE", "FINE_INTERVAL",
           "COARSE_INTERVAL", "BASIN_SEARCH"]


_TWO_PI = 2.0 * math.pi

logger = logging.getLogger("somersault.time_optimal")


SIMULATION_TOLERANCE = 1e-7
"""rad: the largest final error, by independent simulation, of a returned motion."""


SAME_T = 1e-9
"""Relative: two refinements' T closer than this are taken as one T.

A refinement stops on IPOPT's acceptable level (:data:`~.refinement.ACCEPTABLE_ITERATIONS`),
which leaves T uncertain in its last digits: a repair is kept for a shorter motion
only if it is shorter by more than this (else only if it is certified), and a reserve
motion is preferred to a later one only if it is shorter by more than this."""

SLOWER_TOLERANCE = 1e-4
"""Relative: a refined motion this much slower than its transcription is still returned.

Beyond it the method raises :class:`OptimizationError`: the structure read
off the grid misses an arc."""
FINE_INTERVAL = 0.02
"""s: the longest interval of the transcription whose structure is refined."""

COARSE_INTERVAL = 0.2
"""s: the longest interval of the multi-start transcription that picks the basin."""

BASIN_SEARCH = {"tolerance": 1e-6, "substeps": 2}
"""Settings of the multi-start transcriptions that pick the basin (not the fine one).

They only have to pick the basin, so a loose tolerance will do; their
intervals are long (~0.1 s), so two RK4 steps each (the last long-motion
multi-start, on intervals of at most :data:`MEDIUM_INTERVAL`, takes one)."""


def _candidate_turns(body: Body, x0, target, u_max: float, momentum: float,
                     modulo_2pi: bool) -> list[int]:
    """Whole turns to add to the target angle and try (just 0 without ``modulo_2pi``).

    Those that bring the target within a turn or two of the start, and those
    around the two-switch plan's own choice (which knows how far the drift
    carries the body while the joints travel).
    """
    if not modulo_2pi:
        return [0]
    centre = math.floor((x0[2] - target[2]) / _TWO_PI)
    candidates = {centre - 1, centre, centre + 1, centre + 2}
    try:
        from ..bang_bang import plan_bang_bang  # noqa: PLC0415  (a sibling method)

        two_switch = plan_bang_bang(body, tuple(x0), tuple(target), u_max=u_max,
                                    momentum=momentum, modulo_2pi=True)
        candidates |= {two_switch.turns - 1, two_switch.turns, two_switch.turns + 1}
    except SomersaultError:
        pass
    return sorted(candidates)


@register("time-optimal")
@serialized
def plan_time_optimal(body: Body, x0: tuple[float, float, float],
                      target: tuple[float, float, float], *, u_max: float, momentum: float,
                      modulo_2pi: bool = False, intervals: int = 8,
                      fine_intervals: int = 120, seed: int = 0,
                      repairs: int = 1) -> TimeOptimalPlan:
    """The minimum-time motion; call it through ``somersault.plan(..., method="time-optimal")``.

    Parameters
    ----------
    intervals : int
        Intervals of the coarse multi-start transcription that picks the best
        local optimum (default 8; 4 to 2000). A motion longer than
        ``intervals`` × :data:`COARSE_INTERVAL` gets further multi-starts on
        finer grids (:func:`_long_motion_basins`), and up to :data:`BASINS`
        of their close local optima are carried onto the fine grid.
    fine_intervals : int
        Intervals of the transcription, warm-started from the coarse one,
        whose switching structure is refined (default 120, more for motions
        longer than 120 × :data:`FINE_INTERVAL`; 4 to 5000).
    seed : int
        Seed of its random initial guesses, >= 0.
    repairs : int
        Rounds of arcs inserted where the Pontryagin check finds the sign
        condition broken (default 1; 0 to 20; :func:`_repaired`). Structure
        detection reads the arcs off a grid and misses those shorter than
        about three intervals: a short singular arc read as a switch leaves
        the joint's switching function of the wrong sign on both sides of
        that switch, and a joint switching away and back inside an interval
        leaves it of the wrong sign inside a bang arc
        (:attr:`PontryaginCheck.sign_violations`). A round inserts singular
        arcs at such switches, or else an arc of the other bound at the
        worst place (which shortens the motion, to first order, by
        2·u_max·|σ_j| times its length), refines, and is kept only if the
        motion lands and is faster or certified. The check runs on every
        motion refined on the singular-arc law (it is the plan's
        ``pontryagin``); a round costs one or two refinements and checks,
        and runs only where the check fails. On the
        benchmarks' 51 dives the check holds on 34 or 35 (runs differ)
        without repairs, on 49 after one round, and a second certifies none
        more (benchmarks/README.md): a chattering junction (switches
        accumulating at a point) asks for ever more, ever shorter arcs.

    Raises
    ------
    UnreachableTargetError
        Without ``modulo_2pi``, a target angle the drift provably carries the
        body past whatever the limbs do (:func:`_check_drift_reach`).
    InvalidInputError
        An option out of its range; ``u_max`` above :data:`FASTEST_JOINTS`;
        a target so far that any motion to it lasts longer than
        :data:`LONGEST_MOTION` in the working problem (see
        :data:`WORKING_SPEED`): the joints' travel, or without
        ``modulo_2pi`` the turn of the body at its fastest.
    OptimizationError
        No convergence (with IPOPT's status; if every run of the basin search
        was locally infeasible, a message that says the target may be out of
        reach), a basin-search motion longer than :data:`LONGEST_MOTION` in
        the working problem, or a motion that fails the simulation check.
    """

    start = time.perf_counter()
    intervals = integer_option("intervals", intervals, 4, 2000)
    fine_intervals = integer_option("fine_intervals", fine_intervals, 4, 5000)
    seed = integer_option("seed", seed, 0)
    repairs = integer_option("repairs", repairs, 0, 20)
    if tuple(x0) == tuple(target):
        return _at_target(body, x0, momentum, u_max)
    # The equivalent problem at WORKING_SPEED is solved: (u_max, P0) / scale,
    # its time stretched by scale (γ1 is linear in P0); the answer is landed in
    # the request's units.
    scale = working_scale(u_max)
    if not modulo_2pi:  # before the range guards: a target out of reach at any duration
        _check_drift_reach(body, x0, target, u_max, momentum)
    _check_scale(body, x0, target, u_max, momentum, scale, modulo_2pi)
    u_work, p_work = WORKING_SPEED, momentum / scale
    model = symbolic_model(body, float(momentum))
    best = None
    failures: list[TranscriptionError] = []
    # Shifts beyond the accepted angles are not tried (the two-switch plan's
    # choice can be far out where the drift is strong against the joints).
    shifts = [turns for turns in _candidate_turns(body, x0, target, u_work, p_work, modulo_2pi)
              if abs(target[2] + _TWO_PI * turns) <= ANGLE_LIMIT]
    logger.info("time-optimal: basin search on %d intervals, %d whole-turn shift(s) of the "
                "target", intervals, len(shifts))
    for turns in shifts:
        shifted = (target[0], target[1], target[2] + _TWO_PI * turns)
        if shifted == tuple(x0):  # a whole number of turns away: already there
            return dataclasses.replace(_at_target(body, x0, momentum, u_max), turns=turns)
        try:
            transcription = transcribe(body, x0, shifted, u_max=u_work, momentum=p_work,
                                       intervals=intervals, seed=seed, **BASIN_SEARCH)
        except TranscriptionError as error:
            failures.append(error)
            continue
        if best is None or transcription.T < best[1].T:
            best = (turns, transcription, shifted)
    if best is None:
        raise _basin_failure(failures, u_max, momentum, modulo_2pi, intervals)
    turns, coarse, shifted = best
    if coarse.T > LONGEST_MOTION:
        raise OptimizationError(
            f"the basin search's {coarse.intervals}-interval motion lasts "
            f"{_duration(coarse.T, u_max, scale)}, longer than the {LONGEST_MOTION:g} s the "
            f"time-optimal method plans; more intervals= may find a shorter motion of many "
            f"joint cycles")
    basins = [coarse]
    if coarse.T > COARSE_INTERVAL * coarse.intervals:
        basins = _long_motion_basins(body, x0, shifted, coarse, u_work, p_work, intervals,
                                     seed)
    # The coarse grids find the basins; a finer grid started from each resolves
    # short arcs (singular arcs of a few hundredths of a second) for the structure,
    # and the fastest there is refined.
    fine = max(fine_intervals, math.ceil(basins[0].T / FINE_INTERVAL))
    on_fine = []  # (fine transcription, its basin): each basin carried onto the fine grid
    for basin in basins:
        try:
            on_fine.append((transcribe(body, x0, shifted, u_max=u_work, momentum=p_work,
                                       intervals=fine, warm_start=basin, substeps=1), basin))
        except OptimizationError as error:
            if basin is basins[-1] and not on_fine:
                raise error  # no basin converged on the fine grid: the last one's status
    working, coarse = min(on_fine, key=lambda pair: pair[0].T)
    explored = tuple(sorted(((basin.guess, fine.T / scale) for fine, basin in on_fine),
                            key=lambda pair: pair[1]))
    logger.info("time-optimal: refining the switching structure on %d intervals", fine)
    coarse_in_request_units = _in_request_units(coarse, scale)
    failures: list[str] = []
    slower = None  # the best motion that lands but is slower than its transcription
    repaired = None  # a slower one repaired to no slower than it, but not certified
    structure = detect_structure(working, u_work, ranges=body.joint_ranges)
    transcription = _in_request_units(working, scale)
    no_slower = transcription.T * (1.0 + 1e-6)  # than the grid, to its solver's tolerance
    for working_refined in _refinements(body, x0, shifted, structure, working, u_work,
                                        p_work, failures):
        refined = _in_request_units(working_refined, scale)
        candidate, error = _landed(body, model, refined, x0, shifted, u_max, momentum,
                                   turns, transcription, coarse_in_request_units)
        rejected = _rejection(candidate, error, refined)
        if rejected is not None:
            failures.append(rejected)
            continue
        # A grid can only be slower than the exact answer: a refinement
        # slower than its own transcription has the wrong structure.
        within = candidate.T <= no_slower
        check = None  # a plan with piecewise singular rates: computed when asked for
        if working_refined.singular == "law":
            candidate, working_refined, check = _repaired(
                body, model, candidate, working_refined, u_work, p_work, scale, repairs)
        if candidate.T <= no_slower:
            # A reserve shorter than this one is returned: T comes before
            # the certificate.
            if repaired is not None and repaired[0].T < candidate.T * (1.0 - SAME_T):
                return _finished(*repaired, start, explored)
            if within or check.holds:
                return _finished(candidate, check, start, explored)
            # A wrong structure repaired but not certified: the next
            # refinement may be both, so it is kept in reserve.
            repaired = (candidate, check)
            continue
        if slower is None or candidate.T < slower[0].T:
            slower = (candidate, check)
        failures.append(f"the refined motion ({working_refined.singular} on singular arcs, "
                        f"T = {candidate.T:.9g} s) is slower than its transcription "
                        f"(T = {transcription.T:.9g} s on {transcription.intervals} "
                        f"intervals)")
    # One transcription: a repaired plan (no slower than it) is shorter than any slower one.
    if repaired is not None:
        return _finished(*repaired, start, explored)
    if slower is not None and slower[0].T <= transcription.T * (1.0 + SLOWER_TOLERANCE):
        return _finished(*slower, start, explored)
    raise OptimizationError("no refinement of the time-optimal structure "
                            f"{structure_text([k for k, _ in structure])} passed: "
                            + "; ".join(failures))


INSERTION_ITERATIONS = 200
"""IPOPT's iterations in the refinement of a structure with inserted arcs.

It starts off the end conditions (an inserted singular arc does not begin
on its curve g = 0, and every later arc moves): on the peer benchmark's long
motions it needs up to about 150 iterations, against
:data:`~.refinement.MAX_ITERATIONS` from a grid's durations."""


def _repaired(body, model, plan, refined, u_work, p_work, scale, repairs):
    """(plan, refinement, check): the plan with the arcs inserted that its Pontryagin check wants.

    ``refined`` is the working problem's refinement of ``plan`` (on the
    singular-arc law). Up to ``repairs`` rounds, while the check fails; each
    round tries, in turn, until one is kept (:func:`_kept`: it lands, and it
    is faster by more than :data:`SAME_T` relative or, no slower than that, certified):

    1. the collapsed arcs dropped and singular arcs inserted at the switches
       the sign condition fails around (:func:`~.structure.with_singular_arcs`);
    2. an arc of the other bound at the worst place
       (:func:`~.structure.with_arcs_of_the_other_bound`). On the benchmarks'
       51 dives such an arc certified one motion (at its one place); one at
       every place cost up to 2.4 s and certified none.

    A round of which none is kept ends the repairs. ``check`` is the
    returned plan's.
    """
    check = pontryagin_check(plan, plan.terminal_multipliers, plan.entry_multipliers)
    status, done = plan.refinement_status, []
    for _ in range(repairs):
        if check.holds:
            break
        places = [(t * scale, joint) for t, joint, _ in check.sign_violations]
        arcs = (refined.kinds, refined.durations)
        attempts = [_singular_repair(with_singular_arcs(*arcs, places)),
                    ("an arc of the other bound inserted where Pontryagin's sign condition "
                     "failed",
                     places and with_arcs_of_the_other_bound(*arcs, places[:1]))]
        for what, structure in attempts:
            kept = _kept(body, model, plan, structure, u_work, p_work, scale) if structure else None
            if kept is not None:
                break
        else:
            break
        logger.info("time-optimal: %s: T %.2e s shorter", what, plan.T - kept[0].T)
        plan, refined, check = kept
        done.append(what)
        plan = dataclasses.replace(plan, refinement_status=(
            f"{status}; then {', then '.join(done)}, refined: {plan.refinement_status}"))
    return plan, refined, check


def _singular_repair(repair):
    """(what, structure) of :func:`~.structure.with_singular_arcs`'s answer, or (None, None)."""
    if repair is None:
        return None, None
    structure, inserted, dropped = repair
    what = []
    if dropped:
        what.append(f"{dropped} collapsed arc{'s' if dropped > 1 else ''} dropped")
    if inserted:
        what.append(f"{inserted} singular arc{'s' if inserted > 1 else ''} inserted at "
                    f"{'switches' if inserted > 1 else 'a switch'} where Pontryagin's sign "
                    f"condition failed on both sides")
    return " and ".join(what), structure


def _finished(plan, check, start: float, basins):
    """The plan returned: its solve time, its :attr:`~TimeOptimalPlan.basins` and its check.

    ``check`` None (a plan with piecewise singular rates) leaves the check to
    be computed when first asked for.
    """
    plan = dataclasses.replace(plan, solve_time=time.perf_counter() - start, basins=basins)
    if check is not None:
        plan.__dict__["pontryagin"] = check  # the cached property's value
    return plan


def _kept(body, model, plan, structure, u_work, p_work, scale):
    """(plan, refinement, check) of ``structure`` refined, or None if it is not kept.

    Arcs the refinement collapses (an arc of the other bound inserted near
    the start can shrink the arc before it to nothing) are dropped and the
    rest refined again (:func:`~.structure.with_singular_arcs` with no
    places). Kept if it lands (:func:`_rejection`) and is faster than ``plan`` by more
    than :data:`SAME_T` relative, or no slower than that and certified.
    """
    try:
        working = refine(body, plan.x0, plan.target, structure, u_max=u_work, momentum=p_work,
                         max_iterations=INSERTION_ITERATIONS)
        # Arcs the refinement collapsed keep their conditions (and the check
        # counts each as two switches): refined again without them.
        dropped = with_singular_arcs(working.kinds, working.durations, [])
        if dropped is not None:
            try:
                working = refine(body, plan.x0, plan.target, dropped[0], u_max=u_work,
                                 momentum=p_work, max_iterations=INSERTION_ITERATIONS)
            except OptimizationError:
                pass  # the refinement with them stands
        candidate, error = _landed(body, model, _in_request_units(working, scale), plan.x0,
                                   plan.target, plan.u_max, plan.momentum, plan.turns,
                                   plan.transcription, plan.coarse_transcription)
    except OptimizationError:
        return None
    if _rejection(candidate, error, working) is not None or candidate.T > plan.T * (1 + SAME_T):
        return None
    check = pontryagin_check(candidate, candidate.terminal_multipliers,
                             candidate.entry_multipliers)
    if candidate.T < plan.T * (1 - SAME_T) or check.holds:
        return candidate, working, check
    return None


def _rejection(candidate, error: float, refined) -> str | None:
    """Why a landed refinement cannot be returned (its simulation or its ranges), or None."""
    if not error <= SIMULATION_TOLERANCE:
        return (f"the refined motion ({refined.singular} on singular arcs) fails the "
                f"simulation check: final error {error:.3e} rad > {SIMULATION_TOLERANCE:.0e} "
                f"(IPOPT status {refined.status!r})")
    excess = candidate.joint_excursion()[0]
    if excess > JOINT_LIMIT_TOLERANCE:
        return (f"the refined motion ({refined.singular} on singular arcs) leaves a joint "
                f"range by {excess:.3g} rad")
    return None


def _in_request_units(result, scale: float):
    """A transcription or refinement of the working problem, in the request's units.

    The working problem is the request's with u_max and P0 divided by
    ``scale`` and its time stretched by ``scale`` (see :data:`WORKING_SPEED`):
    durations and T divide by it, rates multiply; the states are the same.
    The refinement's multipliers of the end conditions divide by it, those
    of the entry conditions by its power 1 + k (``Refined.entry_powers``, from the
    shooting that builds the conditions).
    """
    if scale == 1.0:
        return result
    if isinstance(result, Transcription):
        return dataclasses.replace(result, T=result.T / scale, u=result.u * scale,
                                   runs=tuple((guess, T / scale, status)
                                              for guess, T, status in result.runs))
    return dataclasses.replace(
        result, durations=result.durations / scale,
        controls=tuple(None if rates is None else rates * scale for rates in result.controls),
        terminal_multipliers=result.terminal_multipliers / scale,
        entry_multipliers=(result.entry_multipliers if not result.entry_multipliers.size
                           else result.entry_multipliers
                           / scale ** (1.0 + np.asarray(result.entry_powers))))


def _basin_failure(failures, u_max: float, momentum: float, modulo_2pi: bool,
                   intervals: int) -> OptimizationError:
    """The error of a basin search that converged for no whole number of turns.

    If every run of every search was locally infeasible (IPOPT, from each
    initial guess), the message says that no motion was found and why that
    need not prove the target out of reach: the basin search's few intervals
    cannot show a motion of many joint cycles (the falling cat from
    (0.5, −0.5, 0) plans to θ = 12 but its 8-interval search finds θ = 20
    infeasible, though three motions of θ = 2, 6 and 12 in a row reach it).
    Otherwise the searches' statuses.
    """
    if failures and all(error.infeasible for error in failures):
        runs = sum(len(error.runs) for error in failures)
        hint = "" if modulo_2pi else f"; {MODULO_2PI_HINT}"
        return OptimizationError(
            f"no motion within |u| <= u_max = {u_max:g} rad/s at P0 = {momentum:g} kg·m²/s was "
            f"found: IPOPT finds each of the basin search's {runs} runs on {intervals} "
            f"intervals locally infeasible. The target may be out of reach, or need more joint "
            f"cycles than {intervals} intervals can show (the intervals= option of "
            f"somersault.plan may find it)"
            f"{hint}")
    return OptimizationError("; ".join(str(error) for error in failures))


BASIN_MARGIN = 1e-2
"""Relative: the local optima of a long-motion multi-start carried on to the next grid.

On a motion of many joint cycles the basins lie close together (within a
few tenths of a percent of T) and a coarse grid's error is of that size, so
it ranks them wrongly: every local optimum within this margin of its grid's
fastest goes on to the finer grid."""

BASINS = 4
"""The most local optima carried onto the fine grid (the fastest first).

Each costs one more fine transcription (0.04 to 0.35 s on the peer
benchmark's long motions)."""

BANG_STARTS = 12
"""Seeded random bang-bang starts added to each long-motion multi-start (as long as the
basin search's motion, or the fastest start's).

The basins of a long motion differ in the number and phase of its joint
cycles, which the standard starts (two arcs, the two-switch plan, random
rates per interval) do not vary: they settle into the nearest basins of few
cycles (``transcription._bang_guesses``). Each start costs one solve on its
grid (30 to 100 ms on the peer benchmark's long motions)."""

MEDIUM_INTERVAL = 0.1
"""s (working problem): the longest interval of the last long-motion multi-start.

Its grid (at least 64 intervals, one RK4 step each: fatrop's shared NLP up
to there) shows a joint cycle of 1.6 rad in four intervals at least, which
the coarser grids blur, and ranks their optima closer to the fine grid's
order. A motion whose finer multi-starts already ran on intervals this
short (up to 2.4 s with the default 8 intervals) gets no such grid."""


def _long_motion_basins(body, x0, target, coarse, u_max, momentum, intervals, seed):
    """The basins of a motion too long for its few coarse intervals to tell apart.

    Two multi-starts, the second on the finer grid:

    1. on three times as many intervals, or more to make them at most
       :data:`COARSE_INTERVAL` long (at most 2000), from the standard starts
       and :data:`BANG_STARTS` random bang-bang inputs;
    2. on intervals of at most :data:`MEDIUM_INTERVAL` (at least 64, at most
       2000), from every distinct local optimum of that grid and of the
       basin search (``coarse`` and its ``others``) within
       :data:`BASIN_MARGIN` of its grid's fastest, and :data:`BANG_STARTS`
       more random bang-bang inputs. If the grid of step 1 already has
       intervals that short, the basin search's optima are carried onto it
       instead (its settings, :data:`BASIN_SEARCH`), with no more starts.

    Step 1 runs on one grid: the coarser one of three times as many
    intervals, where it differs, found no shorter motion on the benchmarks'
    51 dives and 30 more (seed 24 of ``bench_time_optimal_peer.cases``)
    and cost 0.2 to 0.3 s a dive.

    The last grid's distinct local optima within :data:`BASIN_MARGIN` of its
    fastest, at most :data:`BASINS`, are returned, fastest first (those of
    step 1's grid if the last converges from no start).
    """
    answers = [coarse]
    finer = min(2000, max(3 * intervals, math.ceil(coarse.T / COARSE_INTERVAL)))
    try:
        answers.append(transcribe(body, x0, target, u_max=u_max, momentum=momentum,
                                  intervals=finer, seed=seed, bang_starts=BANG_STARTS,
                                  duration=coarse.T, **BASIN_SEARCH))
    except OptimizationError:
        pass  # the basin search's answer remains
    starts = _distinct([optimum for answer in answers for optimum in (answer, *answer.others)
                        if optimum.T <= answer.T * (1.0 + BASIN_MARGIN)])
    finest = max(answers, key=lambda answer: answer.intervals)
    own = [finest, *finest.others]  # the finest grid's own optima
    if coarse.T <= finest.intervals * MEDIUM_INTERVAL:
        # A grid of intervals this short already ran from every start: the basin
        # search's optima are carried onto it, with no more starts.
        grid = dict(intervals=finest.intervals, **BASIN_SEARCH)
        starts = [start for start in starts if start.intervals != finest.intervals]
        optima = own
    else:
        grid = dict(intervals=min(2000, max(64, math.ceil(coarse.T / MEDIUM_INTERVAL))),
                    substeps=1, tolerance=BASIN_SEARCH["tolerance"], bang_starts=BANG_STARTS)
        optima = []
    if starts:  # never empty on the 64-interval grid: coarse is one
        try:
            last = transcribe(body, x0, target, u_max=u_max, momentum=momentum, seed=seed,
                              warm_start=tuple(starts), **grid)
            optima = optima + [last, *last.others]
        except OptimizationError:
            pass
    optima = optima or own  # own, if the last multi-start converged from no start
    fastest = min(optimum.T for optimum in optima)
    return _distinct([optimum for optimum in optima
                      if optimum.T <= fastest * (1.0 + BASIN_MARGIN)])[:BASINS]


def _distinct(optima):
    """The optima sorted by T, each local optimum of a grid once.

    One local optimum reached from two starts has the same T to the solver's
    tolerance (:data:`BASIN_SEARCH`): within 1e-7 on one grid, it is kept once.
    """
    kept = []
    for optimum in sorted(optima, key=lambda answer: answer.T):
        if all(abs(optimum.T - other.T) > 1e-7 * other.T or optimum.intervals != other.intervals
               for other in kept):
            kept.append(optimum)
    return kept


def _landed(body, model, refined, x0, target, u_max, momentum, turns, transcription, coarse):
    """The plan of a refinement and its independent simulation's largest final error.

    The simulation also gives the state at each arc's start, for the rates
    there and the plan's dense output (integrated on the singular arcs when
    first asked for).
    """
    from ...simulation import simulate  # noqa: PLC0415  (the independent check)

    arcs = provisional_arcs(model, refined, u_max)
    boundaries = np.array([arc.t_start for arc in arcs] + [arcs[-1].t_end])
    simulation = simulate(body, x0, SimpleNamespace(arcs=arcs), momentum=momentum,
                          target=target, t_eval=boundaries)
    starts = simulation.x[np.searchsorted(simulation.t, boundaries[:-1])]
    arcs, pieces = build_arcs(body, arcs, starts, momentum)
    plan = TimeOptimalPlan(
        body=body, x0=tuple(x0), target=tuple(target), momentum=momentum, u_max=u_max,
        T=float(sum(arc.duration for arc in arcs)), arcs=arcs, turns=turns,
        transcription=transcription, coarse_transcription=coarse,
        refinement_status=refined.status,
        singular_arcs=refined.singular if any(
            "singular" in a.kind or "0" in a.kind for a in arcs) else "none",
        terminal_multipliers=refined.terminal_multipliers,
        entry_multipliers=refined.entry_multipliers, final_error=simulation.final_error,
        solve_time=0.0, trajectory=pieces)
    return plan, float(np.max(np.abs(simulation.final_error)))


def _refinements(body, x0, target, structure, transcription, u_max, momentum, failures):
    """Refined answers to try, best first (a generator; failures are collected).

    First, for a structure with doubly singular arcs (and momentum), the exact
    refinement with them read as rests. Then, for a structure with blips
    (:func:`~.refinement.blips`), the exact refinement without them, if none
    proves wanted (:func:`~.refinement.refine_without_blips`). Then the
    exact switching-time refinement (the singular-arc law on singular arcs)
    of the whole structure. Then, if more are asked for, the structured
    transcription (free arc durations, piecewise constant rates on the
    singular arcs), and the exact refinement once more on the structure read
    off its answer.
    """
    if momentum != 0.0 and any(kinds == ("S", "S") for kinds, _ in structure):
        # Both joints singular can be the tuck held at a stationary point of γ1,
        # where the doubly singular law stops both joints; the grid rings around
        # such a rest (rates of alternating sign) and hides it. Read as a rest,
        # its refinement converges where the moving reading can wander (to its
        # iteration limit, then a fallback). Its answer must pass the same
        # checks as any other: if it is slower than the grid's own answer, the
        # moving reading is refined next.
        # Without momentum γ1 ≡ 0: the law already rests, and the rest's entry
        # conditions (∇γ1 = 0) would be void.
        rest = merged([[("0", "0") if kinds == ("S", "S") else kinds, duration]
                       for kinds, duration in structure])
        try:
            law = refine(body, x0, target, [tuple(arc) for arc in rest], u_max=u_max,
                         momentum=momentum)
            yield dataclasses.replace(law, status=f"{law.status}; the doubly singular arcs "
                                      "read as rests")
        except OptimizationError as error:
            failures.append(f"read as rests: {error}")
    entered = rest_entered_singular(structure, transcription, u_max)
    if entered is not None:
        try:
            law = refine(body, x0, target, entered, u_max=u_max, momentum=momentum)
            yield dataclasses.replace(law, status=f"{law.status}; a rest entered along a "
                                      "singular arc")
        except OptimizationError as error:
            failures.append(f"a rest entered along a singular arc: {error}")
    try:
        without = refine_without_blips(body, x0, target, structure,
                                       transcription.T / transcription.intervals,
                                       u_max=u_max, momentum=momentum)
        if without is not None:
            yield without
    except OptimizationError as error:
        failures.append(f"without its blips: {error}")
    try:
        yield refine(body, x0, target, structure, u_max=u_max, momentum=momentum)
    except OptimizationError as error:
        failures.append(str(error))
    try:
        piecewise = refine_piecewise(body, x0, target, structure, transcription, u_max=u_max,
                                     momentum=momentum)
    except OptimizationError as error:
        failures.append(str(error))
        return
    # The structure again, from the structured transcription's own rates: it
    # resolves what the uniform grid blurred (a short bang arc at the end, a
    # singular arc that is really a rest).
    sub = sub_arcs(piecewise, u_max)
    edges = np.concatenate([[0.0], np.cumsum([duration for _, duration, _, _ in sub])])
    rates = np.array([rates for _, _, _, rates in sub])
    # Its joints' angles at the edges (its rates are constant on each piece).
    angles = np.asarray(x0[:2], float) + np.concatenate(
        [np.zeros((1, 2)), np.cumsum(rates * np.diff(edges)[:, None], axis=0)])
    polished = [(kinds, duration) for kinds, duration in
                structure_of(edges, rates, u_max, angles=angles, ranges=body.joint_ranges)
                if duration > 1e-6]
    if [k for k, _ in polished] != [k for k, _ in structure]:
        try:
            law = refine(body, x0, target, polished, u_max=u_max, momentum=momentum)
            if law.durations.sum() <= piecewise.durations.sum() * (1 + SAME_T):
                yield law
        except OptimizationError as error:
            failures.append(str(error))
    yield piecewise


__dir__ = public_dir(__all__)
