"""Verification layer: what an engine run of a plan found (:class:`Verification`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from numpy.typing import NDArray

from .._namespace import public_dir
from ..errors import SomersaultError

__all__ = ["Verification", "VerificationError"]


class VerificationError(SomersaultError):
    """The engine run failed or diverged, or disagrees with the model beyond the drive's lag."""


@dataclass(frozen=True)
class Verification:
    """What an engine made of a plan.

    Attributes
    ----------
    engine : str
    theta_error : float
        The engine's body angle at T minus the target angle (rad).
    final_error : ndarray, shape (3,)
        The engine's (ψ1, ψ2, θ) at T minus the target (rad).
    momentum_drift : float
        Largest change of the angular momentum about the CG during the
        motion, relative to its initial value (or, for a plan with P0 = 0, to
        I_max·u_max).
    initial_momentum : float
        The engine's angular momentum about the CG at t = 0 (kg·m²/s).
    joint_tracking_error : float
        Largest |ψ_engine(t) − ψ_plan(t)| over the run (rad).
    simulated_theta_error : float
        θ(T) of :func:`somersault.simulate` (DOP853 on eq. 3) minus the target.
    drive_lag : float
        θ(T) predicted by eq. (2) along the engine's *own* joint motion,
        minus the simulated θ(T): what the drive's imperfect tracking costs.
    model_discrepancy : float
        Largest |θ_engine(t) − θ_eq2(t)| over the run, where θ_eq2 integrates
        eq. (2) along the engine's joint motion: physics against the model.
    settings : dict
        The settings used.
    steps : int
        Number of engine steps.
    wall_time : float
        Seconds the engine run took.
    t : ndarray, shape (N,)
        Times of the recorded engine states (s).
    qpos : ndarray, shape (N, 5)
        Engine coordinates: CG-free base position (x, z), θ, ψ1, ψ2.
    cg : ndarray, shape (N, 2)
        Position of the system CG in the vertical plane (x, z) (m).
    """

    engine: str
    theta_error: float
    final_error: NDArray
    momentum_drift: float
    initial_momentum: float
    joint_tracking_error: float
    simulated_theta_error: float
    drive_lag: float
    model_discrepancy: float
    settings: dict[str, Any]
    steps: int
    wall_time: float
    t: NDArray = field(repr=False)
    qpos: NDArray = field(repr=False)
    cg: NDArray = field(repr=False)

    def summary(self) -> dict[str, Any]:
        """The scalar results and settings as plain Python values (for JSON)."""
        return {
            "engine": self.engine,
            "theta_error": self.theta_error,
            "final_error": [float(e) for e in self.final_error],
            "momentum_drift": self.momentum_drift,
            "initial_momentum": self.initial_momentum,
            "joint_tracking_error": self.joint_tracking_error,
            "simulated_theta_error": self.simulated_theta_error,
            "drive_lag": self.drive_lag,
            "model_discrepancy": self.model_discrepancy,
            "steps": self.steps,
            "wall_time": self.wall_time,
            "settings": dict(self.settings),
        }


__dir__ = public_dir(__all__)
