"""Planners layer, time-optimal method: the check against Pontryagin's first-order conditions."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from numpy.typing import NDArray

from ..._namespace import public_dir
from ...body import JOINT_LIMIT_TOLERANCE
from ...controls import LIMIT_KINDS
from .._motion import Plan
from ..casadi_model import NumericFunction, serialized, symbolic_model

__all__ = ["PontryaginCheck", "pontryagin_check"]


@dataclass(frozen=True)
class PontryaginCheck:
    """How well a motion satisfies Pontryagin's first-order necessary conditions.

    With λ0 = 1 (the normal case) the costate is linear in its final value
    ν = λ(T): λ(t) = Λ(t) ν, with Λ the adjoint of the variational equations
    integrated backwards from Λ(T) = I along the motion. ν is the least-squares
    solution of the conditions that fix it: H(t) = 0 at every sample (free
    final time), σ_j = 0 at the switches of joint j and along its singular
    arcs. The residuals of that fit, and the sign condition
    ``u_j = −u_max sign σ_j`` on the bang arcs (which is not fitted), are the
    check. Switching functions are compared with ``scale``, their largest
    magnitude over the motion.

    Where a joint j is held at a limit of its range (the state constraint
    ψ_j <= high or ψ_j >= low, of first order: its derivative is u_j), the
    conditions are those of the direct adjoining form (Hartl, Sethi &
    Vickson, SIAM Review 37(2):181–218, 1995): on the boundary arc σ_j ≡ 0
    and the constraint's multiplier μ = ∓λ3 g_j(ψ, u_other) >= 0 (the sign
    of the upper limit first; g_j as on a singular arc); it enters only
    λ̇_j, and no other costate depends on λ_j (θ is cyclic and the joints'
    rates do not depend on the state), so before the arc λ_j is the
    unconstrained costate's plus a constant, one more unknown of the fit
    per boundary arc, and σ_j = 0 where the joint reaches and where it
    leaves the limit. Where a joint is held to the end, ν_j and that arc's
    constant enter only as their sum: ``costate_final[j]`` is the least-norm
    split and means nothing there. The check also asks that the motion keep
    to the body's ranges and that a held joint be at its limit
    (``range_residual``).

    Attributes
    ----------
    costate_final : (float, float, float)
        The fitted ν = λ(T).
    refinement_costate : (float, float, float)
        The refinement's multipliers of its terminal constraints, for
        comparison (they agree with ν unless a singular or held arc's entry
        condition, which the refinement imposes, shares the sensitivity).
        Where the fit's costate meets every condition, they should agree.
    hamiltonian : float
        max |H(t)|, which must vanish for a free final time.
    sign_violation : float
        Largest σ_j(t)·sign(u_j(t))/scale on the bang arcs (<= 0 where
        ``u_j = −u_max sign σ_j`` holds everywhere; positive is a violation).
    switch_residual : float
        Largest |σ_j|/scale at the switches of joint j (and where it reaches
        or leaves a limit of its range).
    singular_residual : float
        Largest |σ_j|/scale on the singular arcs of joint j (0 without any).
    limit_violation : float
        On arcs where a joint is held at a limit of its range, the largest
        −μ(t)·T/scale, with μ the multiplier of that state constraint (<= 0
        where μ >= 0 holds everywhere; 0 without such arcs).
    range_residual : float
        rad: how far the motion leaves the body's ranges, or a held joint
        is from its limit, at the samples (0 within
        :data:`~somersault.body.JOINT_LIMIT_TOLERANCE`; 0 for a body
        without ranges).
    sign_violations : tuple of (float, int, float)
        Where the sign condition fails: per bang arc and joint whose σ_j
        takes the wrong sign beyond ``tolerance``, (t in s, joint 0 or 1,
        violation) at its worst sample, worst first. An arc of the joint's
        other bound inserted there shortens the motion, to first order by
        2·u_max·|σ_j| (with λ0 = 1) times its length; violations on both
        sides of a switch of the joint ask for a singular arc there: the
        time-optimal method's ``repairs``.
    failures : dict of str to float
        The conditions that fail, each with its measure (a property; empty
        where the check holds).
    entry_multipliers : tuple of float
        The refinement's multipliers of the entry conditions g(ψ) = 0 of its
        singular arcs.
    scale : float
    tolerance : float
        The tolerance the conditions are held to.
    holds : bool
        The first-order conditions (H, sign, switches, singular arcs,
        limits) hold to ``tolerance`` and ``range_residual`` is 0.
    """

    costate_final: tuple[float, float, float]
    refinement_costate: tuple[float, float, float]
    hamiltonian: float
    sign_violation: float
    switch_residual: float
    singular_residual: float
    entry_multipliers: tuple[float, ...]
    scale: float
    tolerance: float
    holds: bool
    limit_violation: float = 0.0
    range_residual: float = 0.0
    sign_violations: tuple[tuple[float, int, float], ...] = ()

    NOT_CHECKED: ClassVar[str] = ("second-order conditions (generalised Legendre–Clebsch on "
                                  "singular arcs, no conjugate points) and the abnormal case "
                                  "λ0 = 0 are not checked")

    @property
    def failures(self) -> dict[str, float]:
        """The conditions that fail, each with its measure beyond ``tolerance`` (empty if none)."""
        measures = {"hamiltonian": self.hamiltonian, "sign_violation": self.sign_violation,
                    "switch_residual": self.switch_residual,
                    "singular_residual": self.singular_residual,
                    "limit_violation": self.limit_violation}
        out = {name: value for name, value in measures.items() if not value <= self.tolerance}
        if self.range_residual != 0.0:
            out["range_residual"] = self.range_residual
        return out

    def summary(self) -> dict[str, Any]:
        """Plain values for JSON."""
        return {"holds": self.holds, "tolerance": self.tolerance, "failures": self.failures,
                "sign_violations": [list(place) for place in self.sign_violations],
                "hamiltonian": self.hamiltonian, "sign_violation": self.sign_violation,
                "switch_residual": self.switch_residual,
                "singular_residual": self.singular_residual,
                "limit_violation": self.limit_violation,
                "range_residual": self.range_residual,
                "entry_multipliers": list(self.entry_multipliers),
                "costate_final": list(self.costate_final),
                "refinement_costate": list(self.refinement_costate),
                "not_checked": self.NOT_CHECKED}


SAMPLES_PER_ARC = 21


@serialized
def pontryagin_check(plan: Plan, terminal_multipliers=(0.0, 0.0, 0.0),
                     entry_multipliers=(), *, tolerance: float = 1e-5) -> PontryaginCheck:
    """Fit the costate to the first-order conditions and test them (see PontryaginCheck)."""
    from scipy.integrate import solve_ivp  # noqa: PLC0415  (imported when used)
    refinement = tuple(float(v) for v in terminal_multipliers)
    entries = tuple(float(v) for v in entry_multipliers)
    if plan.T == 0.0:  # nothing moves: the conditions hold vacuously
        return PontryaginCheck(costate_final=(0.0, 0.0, 0.0), refinement_costate=refinement,
                               hamiltonian=0.0, sign_violation=0.0, switch_residual=0.0,
                               singular_residual=0.0, entry_multipliers=entries, scale=1.0,
                               tolerance=tolerance, holds=True)
    variational = NumericFunction(symbolic_model(plan.body, float(plan.momentum)).variational)

    def backwards(arc):
        def f(_, y):
            rates, _, _ = variational(y[:3], y[3:], arc.input(0.0, y[:3]))
            return rates
        return f

    samples = []  # (t, u, arc, row of H − 1, rows of σ)
    y = np.concatenate([np.asarray(plan.x(plan.T)), np.eye(3).ravel(order="F")])
    for arc in reversed(plan.arcs):
        if arc.duration <= 0.0:
            continue
        times = np.linspace(arc.t_end, arc.t_start, SAMPLES_PER_ARC)
        if not np.all(np.diff(times) < 0.0):  # an arc of a few ulps: its ends alone
            times = np.array([arc.t_end, arc.t_start])
        solution = solve_ivp(backwards(arc), (arc.t_end, arc.t_start), y, method="DOP853",
                             rtol=1e-10, atol=1e-12, t_eval=times)
        for t, state in zip(solution.t, solution.y.T):
            u = arc.input(t, state[:3])
            _, h_row, s_rows = variational(state[:3], state[3:], u)
            samples.append((t, u, arc, h_row.ravel(), s_rows))
        y = solution.y[:, -1]

    def singular(kind: str) -> bool:
        return kind in ("singular", "0")

    # Boundary arcs: (joint, start) of each run of arcs holding a joint at a
    # limit; λ_j before one is offset by an unknown.
    boundaries = [(j, arc.t_start) for index, arc in enumerate(plan.arcs) for j in (0, 1)
                  if arc.kind[j] in LIMIT_KINDS
                  and (index == 0 or plan.arcs[index - 1].kind[j] != arc.kind[j])]

    def offsets(arc, j: int) -> NDArray:
        """The columns of the unknown offsets that add to λ_j on ``arc`` (1 where they do)."""
        return np.array([1.0 if jb == j and arc.t_end <= start + 1e-12 else 0.0
                         for jb, start in boundaries])

    # The conditions that fix ν (and the offsets): H = 0 everywhere, σ_j = 0
    # at the switches of joint j and on its singular arcs (not on its
    # boundary arcs, where the constraint's multiplier takes σ_j's place).
    switches = [(after.t_start, j) for before, after in zip(plan.arcs, plan.arcs[1:])
                for j in (0, 1) if before.kind[j] != after.kind[j]]
    rows, rhs = [], []
    for t, u, arc, h_row, s_rows in samples:
        rows.append(np.concatenate([h_row, sum(u[j] * offsets(arc, j) for j in (0, 1))]))
        rhs.append(-1.0)
        for j in (0, 1):
            at_switch = any(abs(t - ts) <= 1e-12 and j == js for ts, js in switches)
            if arc.kind[j] not in LIMIT_KINDS and (singular(arc.kind[j]) or at_switch):
                rows.append(np.concatenate([s_rows[j], offsets(arc, j)]))
                rhs.append(0.0)
    unknowns, *_ = np.linalg.lstsq(np.array(rows), np.array(rhs), rcond=None)
    nu, shift = unknowns[:3], unknowns[3:]
    sigma = np.array([s_rows @ nu + [offsets(arc, j) @ shift for j in (0, 1)]
                      for _, _, arc, _, s_rows in samples])
    hamiltonian = np.array([1.0 + h_row @ nu + sum(u[j] * (offsets(arc, j) @ shift)
                                                   for j in (0, 1))
                            for _, u, arc, h_row, _ in samples])
    scale = float(np.max(np.abs(sigma))) or 1.0
    sign_violation, switch_residual, singular_residual = -np.inf, 0.0, 0.0
    limit_violation, range_residual, worst = -np.inf, 0.0, {}
    model = symbolic_model(plan.body, float(plan.momentum))
    singular_g = [NumericFunction(model.singular[j]) for j in (0, 1)]
    ranges = plan.body.joint_ranges
    postures = plan.x(np.array([sample[0] for sample in samples]))[:, :2]
    for (t, u, arc, _, _), s, psi in zip(samples, sigma, postures):
        range_residual = max(range_residual, plan.body.joint_excursion(*psi)[0])
        for j in (0, 1):
            if arc.kind[j] in LIMIT_KINDS:
                # μ = ∓λ3 g_j(ψ, u_other) >= 0 at the upper (lower) limit.
                upper = arc.kind[j] == "upper limit"
                range_residual = max(range_residual, abs(psi[j] - ranges[j][int(upper)]))
                g = float(singular_g[j](psi, u[1 - j])[0][0])
                limit_violation = max(limit_violation,
                                      (1.0 if upper else -1.0) * nu[2] * g * plan.T / scale)
                continue
            if singular(arc.kind[j]):
                singular_residual = max(singular_residual, abs(s[j]) / scale)
            elif arc.t_start < t < arc.t_end:
                violation = s[j] * math.copysign(1.0, u[j]) / scale
                sign_violation = max(sign_violation, violation)
                if violation > max(tolerance, worst.get((id(arc), j), (0, 0, -np.inf))[2]):
                    worst[id(arc), j] = (float(t), j, float(violation))
            if any(abs(t - ts) <= 1e-12 and j == js for ts, js in switches):
                switch_residual = max(switch_residual, abs(s[j]) / scale)
    hamiltonian_max = float(np.max(np.abs(hamiltonian)))
    sign_violation = float(sign_violation if np.isfinite(sign_violation) else -1.0)
    limit_violation = float(limit_violation if np.isfinite(limit_violation) else 0.0)
    range_residual = float(range_residual) if range_residual > JOINT_LIMIT_TOLERANCE else 0.0
    holds = bool(hamiltonian_max <= tolerance and sign_violation <= tolerance
                 and switch_residual <= tolerance and singular_residual <= tolerance
                 and limit_violation <= tolerance and range_residual == 0.0)
    return PontryaginCheck(
        costate_final=tuple(float(v) for v in nu), refinement_costate=refinement,
        hamiltonian=hamiltonian_max, sign_violation=sign_violation,
        switch_residual=float(switch_residual), singular_residual=float(singular_residual),
        entry_multipliers=entries, scale=scale, tolerance=tolerance, holds=holds,
        limit_violation=float(limit_violation), range_residual=range_residual,
        sign_violations=tuple(sorted(worst.values(), key=lambda place: -place[2])))

__dir__ = public_dir(__all__)
