"""The check of a motion against Pontryagin's first-order conditions."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np
from scipy.integrate import solve_ivp

from ._model import symbolic_model

if TYPE_CHECKING:  # pragma: no cover
    from . import TimeOptimalPlan

__all__ = ["PontryaginCheck", "pontryagin_check"]


@dataclass(frozen=True)
class PontryaginCheck:
    """How well a motion satisfies Pontryagin's necessary conditions.

    The costate is integrated backwards along the motion from λ(T) = ν, the
    refinement's multipliers of the terminal constraints (λ0 = 1, λ3 constant).
    Switching functions are compared with ``scale``, their largest magnitude
    over the motion.

    Attributes
    ----------
    costate_final : (float, float, float)
        ν = λ(T).
    hamiltonian : float
        max |H(t)|, which must vanish for a free final time.
    sign_violation : float
        Largest σ_i(t)·sign(u_i(t))/scale on the bang arcs (<= 0 if
        ``u_i = −u_m sign σ_i`` holds everywhere; a positive value is a
        violation).
    switch_residual : float
        Largest |σ_i|/scale at the switches of joint i.
    singular_residual : float
        Largest |σ_j|/scale on the singular arcs of joint j (0 without any).
    entry_multipliers : tuple of float
        Multipliers of the imposed conditions g(ψ) = 0 at the singular arcs'
        entries; near zero when the condition is a consequence of optimality
        rather than a restriction.
    scale : float
    tolerance : float
        The tolerance the conditions are held to.
    holds : bool
        All four checked conditions hold to ``tolerance``.
    """

    costate_final: tuple[float, float, float]
    hamiltonian: float
    sign_violation: float
    switch_residual: float
    singular_residual: float
    entry_multipliers: tuple[float, ...]
    scale: float
    tolerance: float
    holds: bool

    NOT_CHECKED: ClassVar[str] = ("second-order conditions (generalised Legendre–Clebsch on "
                                  "singular arcs, no conjugate points) are not checked")

    def summary(self) -> dict[str, Any]:
        """Plain values for JSON."""
        return {"holds": self.holds, "tolerance": self.tolerance,
                "hamiltonian": self.hamiltonian, "sign_violation": self.sign_violation,
                "switch_residual": self.switch_residual,
                "singular_residual": self.singular_residual,
                "entry_multipliers": list(self.entry_multipliers),
                "costate_final": list(self.costate_final), "not_checked": self.NOT_CHECKED}


def pontryagin_check(plan: TimeOptimalPlan, terminal_multipliers, entry_multipliers=(),
                     *, tolerance: float = 1e-5) -> PontryaginCheck:
    """Integrate the costate backwards and test the first-order conditions (see PontryaginCheck)."""
    if plan.T == 0.0:  # nothing moves: the conditions hold vacuously
        return PontryaginCheck(costate_final=(0.0, 0.0, 0.0), hamiltonian=0.0,
                               sign_violation=0.0, switch_residual=0.0, singular_residual=0.0,
                               entry_multipliers=(), scale=1.0, tolerance=tolerance, holds=True)
    model = symbolic_model(plan.body, float(plan.momentum))
    nu = np.asarray(terminal_multipliers, float)

    def backwards(arc):
        def f(_, y):
            rates, _, _ = model.augmented(y[:3], y[3:], arc.input(0.0, y[:3]))
            return np.asarray(rates).ravel()
        return f

    samples = []  # (t, u, arc), with σ and H − 1 alongside
    sigma, hamiltonian = [], []
    y = np.concatenate([np.asarray(plan.x(plan.T)), nu])
    for arc in reversed(plan.arcs):
        times = np.linspace(arc.t_end, arc.t_start, 21)
        solution = solve_ivp(backwards(arc), (arc.t_end, arc.t_start), y, method="DOP853",
                             rtol=1e-10, atol=1e-12, t_eval=times)
        for t, state in zip(solution.t, solution.y.T):
            u = arc.input(t, state[:3])
            _, h_minus_one, s = model.augmented(state[:3], state[3:], u)
            samples.append((t, u, arc))
            sigma.append(np.asarray(s).ravel())
            hamiltonian.append(1.0 + float(h_minus_one))
        y = solution.y[:, -1]
    sigma = np.array(sigma)
    scale = float(np.max(np.abs(sigma))) or 1.0
    sign_violation, switch_residual, singular_residual = -np.inf, 0.0, 0.0
    for (t, u, arc), s in zip(samples, sigma):
        for j in (0, 1):
            if arc.kind[j] in ("singular", "0"):
                singular_residual = max(singular_residual, abs(s[j]) / scale)
            else:
                interior = arc.t_start < t < arc.t_end
                if interior:
                    sign_violation = max(sign_violation, s[j] * math.copysign(1.0, u[j]) / scale)
    # At each switch of joint j (its kind changes between consecutive arcs).
    by_time = {}
    for (t, _, _), s in zip(samples, sigma):
        by_time.setdefault(round(t, 12), s)
    for before, after in zip(plan.arcs, plan.arcs[1:]):
        s = by_time[round(after.t_start, 12)]
        for j in (0, 1):
            if before.kind[j] != after.kind[j]:
                switch_residual = max(switch_residual, abs(s[j]) / scale)
    hamiltonian_max = float(np.max(np.abs(hamiltonian)))
    sign_violation = float(sign_violation if np.isfinite(sign_violation) else -1.0)
    holds = bool(hamiltonian_max <= tolerance and sign_violation <= tolerance
                 and switch_residual <= tolerance and singular_residual <= tolerance)
    return PontryaginCheck(
        costate_final=tuple(float(v) for v in nu), hamiltonian=hamiltonian_max,
        sign_violation=sign_violation, switch_residual=float(switch_residual),
        singular_residual=float(singular_residual),
        entry_multipliers=tuple(float(v) for v in entry_multipliers), scale=scale,
        tolerance=tolerance, holds=holds)
