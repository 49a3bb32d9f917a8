"""Planners layer, time-optimal method: its result, :class:`TimeOptimalPlan`."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..._namespace import public_dir
from ...body import Body
from ...controls import Arc, evaluate_arcs
from ...quadrature import body_rotation
from .._motion import Plan
from .pontryagin import PontryaginCheck, pontryagin_check
from .transcription import Transcription

__all__ = ["TimeOptimalPlan"]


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
        ``"-"``, ``"singular"``, ``"lower limit"`` or ``"upper limit"`` where
        the joint rests at that limit of its range, or ``"0"`` where the
        joints rest: a tuck held where the drift γ1 is stationary, or the
        single arc of zero duration of a body already at its target);
        singular arcs carry their feedback law.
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
        The check against Pontryagin's conditions: the method's own (after
        its ``repairs``) on the singular-arc law, computed on first access
        for piecewise singular rates.
    final_error : ndarray, shape (3,)
        Final error of the independent simulation (rad), <= 1e-7 in every coordinate.
    solve_time : float
        Seconds for transcriptions, refinements, the simulation check and
        the Pontryagin checks and the arcs they ask for (``repairs``); not
        the singular arcs' dense output, nor a Pontryagin check computed
        when first asked for.
    basins : tuple of (str, float)
        The local optima of the multi-starts carried onto the fine grid: the
        initial guess each came from and its T there (s), fastest first; the
        fastest is the one refined. More than one only on a long motion
        (see :func:`~somersault.planners.time_optimal.pipeline._long_motion_basins`).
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
    basins: tuple[tuple[str, float], ...] = field(default=(), repr=False)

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
            "basins": [{"guess": guess, "T": T} for guess, T in self.basins],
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
                           f"singular {check.singular_residual:.1e}"
                           + (f", limits {check.limit_violation:.1e}" if any(
                               "limit" in kind for arc in self.arcs for kind in arc.kind)
                              else "") + ")"),
            ("solve time [s]", f"{self.solve_time:.3f}"),
        ]
        if len(self.basins) > 1:
            rows.insert(1, ("basins on the fine grid [s]",
                            ", ".join(f"{T:.6f}" for _, T in self.basins)))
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


__dir__ = public_dir(__all__)
