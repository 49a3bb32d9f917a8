r"""Time-optimal reorientation: the fastest motion within |ψ̇i| <= u_m, found exactly.

The problem is eq. (3) with free final time T, fixed initial state and fixed
absolute target (or shifted by whole turns with ``modulo_2pi``):
minimise T subject to ẋ = f(x) + G(x)u, |u1|, |u2| <= u_m.

Pontryagin's principle (H = λ0 + λ1 u1 + λ2 u2 + λ3 (γ1 + γ2 u1 + γ3 u2))
makes each joint bang-bang on its own, ``u_i = −u_m sign σ_i`` with the
switching functions ``σ1 = λ1 + λ3 γ2``, ``σ2 = λ2 + λ3 γ3``, and λ3 constant
(θ is cyclic). On a singular arc of joint 2 (σ2 ≡ 0) while joint 1 is at
``u1 = ±u_m``, differentiating σ2 once gives

    σ̇2 = −λ3 (∂γ1/∂ψ2 + u1 (∂γ2/∂ψ2 − ∂γ3/∂ψ1)) = −λ3 g2(ψ)

so the arc runs along the curve g2(ψ) = 0 of the shape plane, and
differentiating again gives the singular-arc law ``u2 = −u1 (∂g2/∂ψ1)/(∂g2/∂ψ2)``;
for joint 1, ``g1 = ∂γ1/∂ψ1 + u2 (∂γ3/∂ψ1 − ∂γ2/∂ψ2)`` and
``u1 = −u2 (∂g1/∂ψ2)/(∂g1/∂ψ1)``.

The method, in three steps:

1. **Transcription** (:func:`transcribe`): direct multiple shooting with
   CasADi on N equal intervals (RK4, piecewise constant controls), posed
   stage by stage. A coarse grid (8 intervals, two RK4 steps each) from
   several initial guesses (the two-switch plan where it exists, the four
   two-arc sign patterns, seeded random inputs), solved by fatrop (IPOPT
   again for any run it does not solve), picks the basin; the best
   converged solution warm-starts a fine grid (intervals of at most 0.02 s,
   one RK4 step each), solved by IPOPT with exact derivatives assembled
   interval by interval.
2. **Structure** (:func:`detect_structure`): per joint, runs of ``+u_m``,
   ``−u_m`` and interior values; a run of interior values longer than three
   intervals is a singular arc, a shorter one a switch inside its interval
   (or, dipping deep between equal bang values, a short arc of the other sign).
3. **Refinement** (:func:`refine`): switching-time optimisation by shooting
   over the exact piecewise dynamics (on bang arcs the joint angles are linear
   and θ is the composite Gauss–Legendre rule of the two-switch planner; on
   singular arcs RK4 with steps of at most 5 ms follows the singular-arc law,
   starting on its curve g = 0), solved with IPOPT (limited-memory). If IPOPT
   runs out of iterations, its last iterate is projected onto the end
   conditions by Gauss–Newton and polished by Newton steps in their null
   space, and kept only if it then meets the end conditions, the rate bounds
   and stationarity (reduced gradient <= 1e-8); the status says so. A
   structure with blips (bang arcs of about a grid interval beside a joint's
   singular arc, across which only that joint changes, where the grid blurs
   its direct entry or exit: :func:`~.refinement.blips`) is refined with the
   blips held at zero length first, and that answer is kept if it is a KKT
   point of the whole structure with the blips' bounds active
   (:func:`refine_without_blips`). An arc with both joints singular is
   refined as a rest first (the tuck held at a stationary point of γ1,
   around which the grid's rates ring). A rest entered along a singular
   curve has one entry condition, ∇γ1 · ψ̇ = 0 (its point lies on the curve,
   so ∇γ1 = 0 is one condition there, not two); a rest the grid enters from
   a bang arc one joint first is refined with that joint's singular arc
   before it (:func:`~.structure.rest_entered_singular`). The singular
   rates are bounded (by ±u_m) only if the answer without the bounds breaks
   them, or, at each singular arc's ends, from the start if the start does.
   Every answer must still land and be no slower than its transcription.
   The returned control is exactly piecewise constant, or follows the
   singular law.

Outside :data:`DIRECT_SPEEDS` (1 to 8 rad/s) the three steps solve the
equivalent problem at the nearer end u_w of that band, with u_max and P0
divided by c = u_max / u_w (θ's drift is linear in P0), whose time is c
times as long, and the refined answer is landed at the request's bound.

The answer is checked against Pontryagin's conditions (:func:`pontryagin_check`)
and by an independent :func:`~somersault.simulate`; a motion that does not
land within 1e-7 rad raises :class:`OptimizationError`. Requires the
``optimal`` extra (CasADi).
"""

from __future__ import annotations

import dataclasses
import logging
import math
import time
from dataclasses import dataclass, field
from functools import cached_property
from types import SimpleNamespace
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..._namespace import public_dir
from ..._validation import ANGLE_LIMIT, integer_option
from ...body import Body
from ...controls import Arc, evaluate_arcs
from ...errors import (MODULO_2PI_HINT, InvalidInputError, OptimizationError, SomersaultError,
                       UnreachableTargetError)
from ...dynamics import reaction_bound
from ...quadrature import body_rotation
from .._motion import Plan
from .._registry import register
from ..casadi_model import serialized, symbolic_model
from .pontryagin import PontryaginCheck, pontryagin_check
from .refinement import (build_arcs, provisional_arcs, refine, refine_piecewise,
                         refine_without_blips, sub_arcs)
from .structure import (detect_structure, merged, rest_entered_singular, structure_of,
                        structure_text)
from .transcription import Transcription, TranscriptionError, transcribe

__all__ = ["TimeOptimalPlan", "Transcription", "TranscriptionError", "PontryaginCheck",
           "OptimizationError", "plan_time_optimal", "transcribe", "detect_structure", "refine",
           "refine_without_blips", "refine_piecewise", "pontryagin_check", "working_scale",
           "SIMULATION_TOLERANCE", "SLOWER_TOLERANCE", "FINE_INTERVAL", "COARSE_INTERVAL",
           "DIRECT_SPEEDS", "FASTEST_JOINTS", "LONGEST_MOTION", "BASIN_SEARCH", "REACTION_MARGIN"]


_TWO_PI = 2.0 * math.pi

logger = logging.getLogger("somersault.time_optimal")


SIMULATION_TOLERANCE = 1e-7
"""rad: the largest final error, by independent simulation, of a returned motion."""


SLOWER_TOLERANCE = 1e-4
"""Relative: a refined motion this much slower than its transcription is still returned.

Beyond it the method raises :class:`OptimizationError`: the structure read
off the grid misses an arc."""
FINE_INTERVAL = 0.02
"""s: the longest interval of the transcription whose structure is refined."""

COARSE_INTERVAL = 0.2
"""s: the longest interval of the multi-start transcription that picks the basin."""

DIRECT_SPEEDS = (1.0, 8.0)
"""rad/s: the speed bounds the method plans with directly.

Its grids, steps and tolerances are in seconds, set for joints of a few
rad/s. A bound outside this band is planned as the equivalent problem at the
nearer end u_w: (u_max, P0) / c at c = u_max / u_w, whose time is c times as
long (θ's drift is linear in P0), and the answer is landed at the request's
bound. The paper's dive at 20 rad/s failed directly and plans this way (as
8 rad/s at P0 = 28); the falling cat at 0.05 rad/s, a 135 s motion the
grids in seconds could not plan, is the cat at 1 rad/s."""

FASTEST_JOINTS = 1e3
"""rad/s: the largest u_max the method plans with.

Planned directly, the paper's dive at 1e4 rad/s stalled fatrop's restoration
phase for minutes. Through :data:`DIRECT_SPEEDS` it plans, but the faster the
joints against the drift, the slower the working problem's drift P0 / c and
the longer and more intricate its motion: the paper's dive takes 33 s to plan
at 1e3 rad/s (working T 10.3 s); at 1e4 one run took 80 s, another had not
finished after 13 minutes. (A cat, P0 = 0, is the same problem at any bound,
but a bound on the ratio |P0| / u_max alone would not do: a cat turning far
needs as many joint cycles as a weak drift.)"""

LONGEST_MOTION = 30.0
"""s: the longest motion the method plans.

Measured in the working problem (see :data:`DIRECT_SPEEDS`): checked before
any solve against the joints' travel at its bound and (without
``modulo_2pi``) the target angle at the fastest the body can turn, and
against the basin search's 8-interval T before the finer multi-starts (at 30 s, 150 intervals
each; a 24 s falling-cat motion takes about 7 s in all)."""

BASIN_SEARCH = {"tolerance": 1e-6, "substeps": 2}
"""Settings of every transcription that picks the basin (not the fine one).

It only has to pick the basin, so a loose tolerance will do; its intervals
are long (~0.1 s), so two RK4 steps each."""


@dataclass(frozen=True)
class TimeOptimalPlan(Plan):
    """The minimum-time motion: arcs per joint at ±u_max or on singular arcs.

    Attributes
    ----------
    body, x0, target, momentum, u_max
        As for :class:`~somersault.Plan`; ``target`` is the state reached (its
        angle shifted by ``turns`` whole turns with ``modulo_2pi``).
    T : float
        The minimum time (s).
    arcs : tuple of Arc
        Contiguous arcs covering [0, T], each with a kind per joint (``"+"``,
        ``"-"``, ``"singular"``, or ``"0"`` where the joints rest: a tuck held
        where the drift γ1 is stationary, or the single arc of zero duration
        of a body already at its target); singular arcs carry their feedback
        law.
    turns : int
    transcription : Transcription
        The transcription whose structure was refined (warm-started from
        ``coarse_transcription``).
    coarse_transcription : Transcription
        The multi-start transcription that picked the local optimum.
    refinement_status : str
        IPOPT's status of the switching-time refinement, with
        ``"Gauss-Newton onto the end conditions, Newton in their null space"``
        appended if its last iterate was projected and polished.
    singular_arcs : str
        ``"law"`` if the singular arcs follow the singular-arc law exactly,
        ``"piecewise"`` if the law's refinement did not converge and they have
        the piecewise constant rates of the direct refinement, ``"none"``
        without singular arcs.
    terminal_multipliers, entry_multipliers : ndarray
        The refinement's multipliers of the terminal and singular-entry
        constraints: λ(T) = ν starts the costate of the Pontryagin check.
    pontryagin : PontryaginCheck
        The check against Pontryagin's conditions, computed on first access.
    final_error : ndarray, shape (3,)
        Final error of the independent simulation (rad), <= 1e-7 in every coordinate.
    solve_time : float
        Seconds for transcription, refinement and the simulation check (not
        the Pontryagin check, nor the singular arcs' dense output: both are
        computed when first asked for).
    trajectory : tuple
        The dense output, one piece per arc: ``(kind, arc, start, dense)``
        with ``kind`` ``"bang"`` (θ by quadrature from the state ``start``) or
        ``"singular"`` (``dense(t)``, integrated when first evaluated).
    """

    method: ClassVar[str] = "time-optimal"

    arcs: tuple[Arc, ...]
    turns: int
    transcription: Transcription = field(repr=False)
    coarse_transcription: Transcription = field(repr=False)
    refinement_status: str
    singular_arcs: str
    terminal_multipliers: NDArray = field(repr=False)
    entry_multipliers: NDArray = field(repr=False)
    final_error: NDArray = field(repr=False)
    solve_time: float
    trajectory: tuple = field(repr=False, compare=False)

    @cached_property
    def pontryagin(self) -> PontryaginCheck:
        """The check against Pontryagin's conditions (computed on first access, ~0.1 s)."""
        return pontryagin_check(self, self.terminal_multipliers, self.entry_multipliers)

    def _details(self) -> dict:
        def transcription(tr: Transcription) -> dict:
            return {"intervals": tr.intervals, "T": tr.T, "status": tr.status, "guess": tr.guess,
                    "solve_time": tr.solve_time,
                    "runs": [{"guess": g, "T": t, "status": st} for g, t, st in tr.runs]}
        return {
            "singular_arcs": self.singular_arcs, "refinement_status": self.refinement_status,
            "final_error": [float(e) for e in self.final_error],
            "pontryagin": self.pontryagin.summary(),
            "optimality_certified": bool(self.pontryagin.holds), "solve_time": self.solve_time,
            "transcription": transcription(self.transcription),
            "coarse_transcription": transcription(self.coarse_transcription),
        }

    def _rows(self) -> list[tuple[str, str]]:
        check = self.pontryagin
        rows = [
            ("transcription T [s]", f"{self.transcription.T:.6f} "
                                    f"(N = {self.transcription.intervals})"),
            ("singular arcs", self.singular_arcs),
            ("Pontryagin", f"{'holds' if check.holds else 'does not hold'} to "
                           f"{check.tolerance:g} (|H| {check.hamiltonian:.1e}, sign "
                           f"{check.sign_violation:.1e}, switches {check.switch_residual:.1e}, "
                           f"singular {check.singular_residual:.1e})"),
            ("solve time [s]", f"{self.solve_time:.3f}"),
        ]
        for index, arc in enumerate(self.arcs):
            rows.append((f"arc {index + 1} [s]", f"{arc.t_start:.6f} .. {arc.t_end:.6f}   "
                                               f"u = ({arc.u[0]:+.3f}, {arc.u[1]:+.3f})   "
                                               f"{arc.kind[0]}, {arc.kind[1]}"))
        return rows

    def x(self, t: ArrayLike) -> NDArray:
        """The motion's state at time(s) ``t`` in [0, T]: shape (3,) or (N, 3).

        Joint angles are piecewise linear and θ a quadrature of eq. (2) on the
        bang arcs; a singular arc is integrated (DOP853, dense output) from
        the simulation check's state at its start, once, when first evaluated.
        """
        return _evaluate_trajectory(self, t)

    def u(self, t: ArrayLike) -> NDArray:
        """Joint rates at time(s) ``t`` (rad/s): shape ``t.shape + (2,)``, right-continuous."""
        t_array, _ = self._times(t)
        times = t_array.ravel()
        rates = evaluate_arcs(self.arcs, times).astype(float).reshape(times.shape + (2,))
        for arc in self.arcs:
            if arc.law is None:
                continue
            inside = (times >= arc.t_start) & ((times < arc.t_end) | (arc is self.arcs[-1]))
            for i in np.flatnonzero(inside):
                rates[i] = arc.law(times[i], self.x(times[i]))
        return rates.reshape(t_array.shape + (2,))


def _evaluate_trajectory(plan: TimeOptimalPlan, t: ArrayLike) -> NDArray:
    t, times = plan._times(t)
    out = np.empty(times.shape + (3,))
    pieces = plan.trajectory
    for index, (kind, arc, start, dense) in enumerate(pieces):
        last = index == len(pieces) - 1
        inside = (times >= arc.t_start) & ((times <= arc.t_end) if last else (times < arc.t_end))
        if not np.any(inside):
            continue
        local = times[inside] - arc.t_start
        if kind == "bang":
            out[inside, 0] = start[0] + arc.u[0] * local
            out[inside, 1] = start[1] + arc.u[1] * local
            out[inside, 2] = start[2] + body_rotation(plan.body, start[:2], arc.u, plan.momentum,
                                                      local)
        else:
            out[inside] = dense(times[inside]).T
    return out[0] if t.ndim == 0 else out


def _at_target(body: Body, x0, momentum: float, u_max: float) -> TimeOptimalPlan:
    """The motion of zero duration of a body that is already at its target."""
    x0 = tuple(float(v) for v in x0)
    nothing = Transcription(intervals=0, T=0.0, u=np.zeros((0, 2)), x=np.array([x0]),
                            status="already at the target", guess="none", runs=(),
                            solve_time=0.0)
    arc = Arc(0.0, 0.0, (0.0, 0.0), ("0", "0"))
    return TimeOptimalPlan(
        body=body, x0=x0, target=x0, momentum=momentum, u_max=u_max, T=0.0, arcs=(arc,),
        turns=0, transcription=nothing, coarse_transcription=nothing,
        refinement_status="already at the target", singular_arcs="none",
        terminal_multipliers=np.zeros(3), entry_multipliers=np.zeros(0),
        final_error=np.zeros(3), solve_time=0.0, trajectory=(("bang", arc, np.array(x0), None),))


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
                      fine_intervals: int = 120, seed: int = 0) -> TimeOptimalPlan:
    """The minimum-time motion; call it through ``somersault.plan(..., method="time-optimal")``.

    Parameters
    ----------
    intervals : int
        Intervals of the coarse multi-start transcription that picks the best
        local optimum (default 8; 4 to 2000). A motion longer than
        ``intervals`` × :data:`COARSE_INTERVAL` gets up to two more
        multi-starts, on three times as many intervals and on intervals of at
        most :data:`COARSE_INTERVAL` (at most 2000), and the fastest answer on
        the finest of these grids is kept.
    fine_intervals : int
        Intervals of the transcription, warm-started from the coarse one,
        whose switching structure is refined (default 120, more for motions
        longer than 120 × :data:`FINE_INTERVAL`; 4 to 5000).
    seed : int
        Seed of its random initial guesses, >= 0.

    Raises
    ------
    UnreachableTargetError
        Without ``modulo_2pi``, a target angle the drift provably carries the
        body past whatever the limbs do (:func:`_check_drift_reach`).
    InvalidInputError
        An option out of its range; ``u_max`` above :data:`FASTEST_JOINTS`;
        a target so far that any motion to it lasts longer than
        :data:`LONGEST_MOTION` in the working problem (see
        :data:`DIRECT_SPEEDS`): the joints' travel, or without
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
    if tuple(x0) == tuple(target):
        return _at_target(body, x0, momentum, u_max)
    # Outside DIRECT_SPEEDS the equivalent problem is solved: (u_max, P0) / scale,
    # its time stretched by scale (γ1 is linear in P0); the answer is landed in
    # the request's units.
    scale = working_scale(u_max)
    if not modulo_2pi:  # before the range guards: a target out of reach at any duration
        _check_drift_reach(body, x0, target, u_max, momentum)
    _check_scale(body, x0, target, u_max, momentum, scale, modulo_2pi)
    u_work, p_work = u_max / scale, momentum / scale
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
            f"time-optimal method plans on its grids; a motion of many joint cycles may be "
            f"shorter than so few intervals show (the intervals= option of somersault.plan may "
            f"find it)")
    if coarse.T > COARSE_INTERVAL * coarse.intervals:
        coarse = _long_motion_basin(body, x0, shifted, coarse, u_work, p_work, intervals, seed)
    # The coarse grid finds the best basin; a finer one started from it resolves
    # short arcs (singular arcs of a few hundredths of a second) for the structure.
    fine = max(fine_intervals, math.ceil(coarse.T / FINE_INTERVAL))
    logger.info("time-optimal: refining the switching structure on %d intervals", fine)
    coarse_in_request_units = _in_request_units(coarse, scale)
    failures: list[str] = []
    slower = None  # the best motion that lands but is slower than its transcription
    for attempt in range(2):
        # Attempt 2 reads the structure off a grid twice as fine, for arcs
        # the first one blurred. Intervals of <= 0.02 s need one RK4 step each.
        working = transcribe(body, x0, shifted, u_max=u_work, momentum=p_work,
                             intervals=fine * 2**attempt, warm_start=coarse, substeps=1)
        structure = detect_structure(working, u_work)
        transcription = _in_request_units(working, scale)
        for refined in _refinements(body, x0, shifted, structure, working, u_work, p_work,
                                    failures):
            refined = _in_request_units(refined, scale)
            candidate, error = _landed(body, model, refined, x0, shifted, u_max, momentum,
                                       turns, transcription, coarse_in_request_units)
            if not error <= SIMULATION_TOLERANCE:
                failures.append(f"the refined motion ({refined.singular} on singular arcs) "
                                f"fails the simulation check: final error {error:.3e} rad > "
                                f"{SIMULATION_TOLERANCE:.0e} (IPOPT status {refined.status!r})")
                continue
            # A grid can only be slower than the exact answer: a refinement
            # slower than its own transcription has the wrong structure.
            if candidate.T <= transcription.T * (1.0 + 1e-6):
                return dataclasses.replace(candidate, solve_time=time.perf_counter() - start)
            if slower is None or candidate.T < slower.T:
                slower = candidate
            failures.append(f"the refined motion ({refined.singular} on singular arcs, T = "
                            f"{candidate.T:.9g} s) is slower than its transcription "
                            f"(T = {transcription.T:.9g} s on {transcription.intervals} "
                            f"intervals)")
    if slower is not None and slower.T <= slower.transcription.T * (1.0 + SLOWER_TOLERANCE):
        return dataclasses.replace(slower, solve_time=time.perf_counter() - start)
    raise OptimizationError("no refinement of the time-optimal structure "
                            f"{structure_text([k for k, _ in structure])} passed: "
                            + "; ".join(failures))


def working_scale(u_max: float) -> float:
    """c: the request's bound over the working problem's, the nearer end of :data:`DIRECT_SPEEDS`.

    1 inside the band; the working problem is (u_max / c, P0 / c), its time
    c times the request's. For callers of :func:`transcribe` that want its
    grids to see the problem as :func:`plan_time_optimal` does.
    """
    slowest, fastest = DIRECT_SPEEDS
    return u_max / min(fastest, max(slowest, u_max))


def _in_request_units(result, scale: float):
    """A transcription or refinement of the working problem, in the request's units.

    The working problem is the request's with u_max and P0 divided by
    ``scale`` and its time stretched by ``scale`` (see :data:`DIRECT_SPEEDS`):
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


def _check_scale(body: Body, x0, target, u_max: float, momentum: float, scale: float,
                 modulo_2pi: bool) -> None:
    """InvalidInputError for a request outside the method's range.

    ``u_max`` above :data:`FASTEST_JOINTS`; or a target so far from the start
    that any motion to it lasts longer than :data:`LONGEST_MOTION` in the
    working problem (``u_max / scale``, see :data:`DIRECT_SPEEDS`): the
    joints' travel over u_max, or (without ``modulo_2pi``) the target angle
    over the fastest the body can turn, |P0| / I_min + u_max · max(|γ2| + |γ3|)
    (:func:`~somersault.dynamics.reaction_bound`, times :data:`REACTION_MARGIN`).
    """
    if u_max > FASTEST_JOINTS:
        raise InvalidInputError("u_max", u_max,
                                f"must be <= {FASTEST_JOINTS:g} rad/s for the time-optimal method "
                                f"(faster joints make the motion it plans at "
                                f"{DIRECT_SPEEDS[1]:g} rad/s long and slow to find: the paper's "
                                f"dive takes 33 s to plan at 1000 rad/s)")
    travel = _joint_travel(x0, target)
    reasons = [(travel / u_max, f"its joints need at least {{duration}} to travel {travel:.3g} "
                                f"rad")]
    if not modulo_2pi:
        turn = abs(target[2] - x0[2])
        fastest = abs(momentum) / body.inertia_range[0] + _limbs_rate(body, u_max)
        reasons.append((turn / fastest, f"its body needs at least {{duration}} to turn {turn:.3g} "
                        f"rad, at most {fastest:.4g} rad/s (|P0| / I_min + u_max · "
                        f"max(|γ2| + |γ3|), 1 % added)"))
    needed, why = max(reasons, key=lambda reason: reason[0])
    if needed * scale > LONGEST_MOTION:
        raise InvalidInputError("target", tuple(target),
                                f"is too far from x0 for the time-optimal method: "
                                f"{why.format(duration=_duration(needed * scale, u_max, scale))}"
                                f", and it plans motions of up to {LONGEST_MOTION:g} s")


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
    return (f"{work / scale:.3g} s ({work:.3g} s in the equivalent problem at u_max = "
            f"{u_max / scale:g} rad/s that the method solves)")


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
                 f"its joints need >= {joints:.4g} s to reach the target's posture, in which "
                 f"the body turns >= {slowest * joints:.4g} rad {way}, past the target angle "
                 f"{ahead:.4g} rad {way}")
        raise UnreachableTargetError(
            f"no motion within |u| <= u_max = {u_max:g} rad/s reaches the target: at P0 = "
            f"{momentum:g} kg·m²/s the drift turns the body {way} at >= {drift:.4g} rad/s "
            f"(|P0| / I_max) and the limbs turn it {back} at <= {reaction:.4g} rad/s (u_max · "
            f"max(|γ2| + |γ3|), 1 % added), so it "
            f"always turns {way}, at >= {slowest:.4g} rad/s; {where}; {MODULO_2PI_HINT}")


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


def _long_motion_basin(body, x0, target, coarse, u_max, momentum, intervals, seed):
    """The basin of a motion too long for its few coarse intervals to tell apart.

    The multi-start runs again on three times as many intervals and on
    intervals of at most :data:`COARSE_INTERVAL` (each at most 2000). No one
    grid is always right (a finer multi-start can land in a worse basin too),
    and a coarser grid's T is the more inflated, so each answer is carried
    onto the finest of the grids (warm-started) and the fastest there is kept.
    """
    answers = [coarse]
    grids = {min(2000, n) for n in (3 * intervals, math.ceil(coarse.T / COARSE_INTERVAL))}
    for finer in sorted(n for n in grids if n > intervals):
        try:
            answers.append(transcribe(body, x0, target, u_max=u_max, momentum=momentum,
                                      intervals=finer, seed=seed, **BASIN_SEARCH))
        except OptimizationError:
            pass  # the other grids' answers remain
    finest = max(answer.intervals for answer in answers)
    common = [answer for answer in answers if answer.intervals == finest]  # never empty
    for answer in answers:
        if answer.intervals < finest:
            try:
                common.append(transcribe(body, x0, target, u_max=u_max, momentum=momentum,
                                         intervals=finest, warm_start=answer, **BASIN_SEARCH))
            except OptimizationError:
                pass  # that basin does not carry over
    return min(common, key=lambda answer: answer.T)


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
        # its refinement converges where the moving reading can wander (1.5
        # somersaults at P0 +78, the benchmark's one case with such an arc: 0.16 s
        # against 100 iterations and a fallback). Its answer must pass the same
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
    polished = [(kinds, duration) for kinds, duration in
                structure_of(edges, np.array([rates for _, _, _, rates in sub]), u_max)
                if duration > 1e-6]
    if [k for k, _ in polished] != [k for k, _ in structure]:
        try:
            law = refine(body, x0, target, polished, u_max=u_max, momentum=momentum)
            if law.durations.sum() <= piecewise.durations.sum() * (1 + 1e-9):
                yield law
        except OptimizationError as error:
            failures.append(str(error))
    yield piecewise

__dir__ = public_dir(__all__)
