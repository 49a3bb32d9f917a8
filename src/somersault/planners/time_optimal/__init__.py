r"""Planners layer, the time-optimal method: the fastest motion within |ψ̇i| <= u_m, found exactly.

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

The method, in four steps:

1. **Transcription** (:func:`transcribe`): direct multiple shooting with
   CasADi on N equal intervals (RK4, piecewise constant controls), posed
   stage by stage. A coarse grid (8 intervals, two RK4 steps each) from
   several initial guesses (the two-switch plan where it exists, the four
   two-arc sign patterns, seeded random inputs), solved by fatrop (IPOPT
   again for any run it does not solve), picks the basin; on a motion too
   long for its intervals, multi-starts on finer grids, from random
   bang-bang inputs too, rank the close local optima
   (:func:`~.pipeline._long_motion_basins`). The best converged solutions
   warm-start a fine grid (intervals of at most 0.02 s, one RK4 step
   each), solved by IPOPT with exact derivatives assembled interval by
   interval, and the fastest there is refined.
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
4. **Repairs** (``repairs`` rounds, :func:`~.pipeline._repaired`): where
   :func:`pontryagin_check` finds a joint's switching function of the wrong
   sign, a singular arc is inserted at the switch it straddles (a grid reads
   one shorter than three intervals as a switch), or else an arc of the
   other bound inside the bang arc; arcs the refinement shrank to nothing
   are dropped; the structure is refined again and kept if it lands and is
   faster or certified.

A body with joint ranges adds the state constraints low_j <= ψ_j <= high_j
(first order: ψ̇_j = u_j). The transcriptions bound the angles at their
nodes (exact: the angles are linear on each interval); an interval whose
joint rests within :data:`~.structure.AT_LIMIT` of a limit is read as a
boundary arc, kind ``"<"`` or ``">"`` (rate 0; the plan's kind ``"lower
limit"`` or ``"upper limit"``), whose entry condition is ψ_j = the limit;
the refinement keeps the angles at every arc's end (and every singular RK4
step) within the ranges; every candidate is checked against them on
samples of each arc. :func:`pontryagin_check` then tests the conditions of
the direct adjoining form on the boundary arcs (see :class:`PontryaginCheck`).

Every request is solved as the equivalent problem at :data:`WORKING_SPEED`
(4 rad/s), with u_max and P0 divided by c = u_max / 4 (θ's drift is linear
in P0), whose time is c times as long: one set of grids and tolerances
serves every speed bound, and the refined answer is landed at the
request's bound.

The answer is checked against Pontryagin's conditions (:func:`pontryagin_check`)
and by an independent :func:`~somersault.simulate`; a motion that does not
land within 1e-7 rad raises :class:`OptimizationError`. Requires the
``optimal`` extra (CasADi).
"""

from __future__ import annotations

from ..._namespace import public_dir
from ...errors import OptimizationError
from .guards import WORKING_SPEED, FASTEST_JOINTS, LONGEST_MOTION, REACTION_MARGIN, working_scale
from .pipeline import (BASIN_SEARCH, COARSE_INTERVAL, FINE_INTERVAL, SIMULATION_TOLERANCE,
                       SLOWER_TOLERANCE, plan_time_optimal)
from .pontryagin import PontryaginCheck, pontryagin_check
from .refinement import refine, refine_piecewise, refine_without_blips
from .result import TimeOptimalPlan
from .structure import detect_structure
from .transcription import Transcription, TranscriptionError, transcribe

__all__ = ["TimeOptimalPlan", "Transcription", "TranscriptionError", "PontryaginCheck",
           "OptimizationError", "plan_time_optimal", "transcribe", "detect_structure", "refine",
           "refine_without_blips", "refine_piecewise", "pontryagin_check", "working_scale",
           "SIMULATION_TOLERANCE", "SLOWER_TOLERANCE", "FINE_INTERVAL", "COARSE_INTERVAL",
           "WORKING_SPEED", "FASTEST_JOINTS", "LONGEST_MOTION", "BASIN_SEARCH", "REACTION_MARGIN"]

__dir__ = public_dir(__all__)
