r"""Model layer: the reduced-order system on q1 = q2 = η, in closed form (eqs. 11–20).

With both joints at ``ψi = φir + η`` and moving together at ``u = ±u_m``, the
body angle error ``q3`` is a function of η alone along each arc:

.. math::

    \frac{dq_3}{d\eta} = \frac{\tfrac{W_1}{2}\sin\eta + \tfrac{W_2}{2}\cos\eta + W_{4|5}}
                              {W_1\sin\eta + W_2\cos\eta + W_3}

(eq. 16 with the m0 correction of docs/paper-notes.md §2), whose integral is

.. math::

    h(\eta) = \frac{\eta}{2} + \frac{2W - W_3}{S}\,A(\eta), \qquad
    S = \sqrt{W_3^2 - W_1^2 - W_2^2},

where ``A`` is the branch-continuous arctangent of eq. (17). ``h1`` belongs to
``u = −u_m`` (W4) and ``h2`` to ``u = +u_m`` (W5). Following the definition
in eq. (15), ``h1(η) = −(1/u_m) ∫_0^η (α1 − β1 u_m) dp``, both are anchored
at ``h(0) = 0``; the printed closed forms differ from that by a constant.

The formulas are written once and evaluated either with :mod:`math` (scalars,
on the planner's hot path) or with NumPy (arrays), through the ``xp``
argument of the private helpers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import ModuleType

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._namespace import public_dir
from .body import Body

__all__ = ["ReducedSystem"]


def _branch_arctan(eta, W1, W2, W3, S, xp: ModuleType):
    # eq. (17): k π + atan(((W3 − W2) tan(η/2 − kπ) + W1) / S) with k the
    # nearest integer to η/(2π), so that A is continuous and increasing.
    # Taking tan of the reduced argument η/2 − kπ, as (17) writes it, keeps
    # the sign of tan consistent with k when η/2 rounds onto an odd multiple
    # of π/2 (tan(η/2) alone would then give the wrong branch).
    k = xp.floor(eta / (2.0 * math.pi) + 0.5)
    return k * math.pi + xp.atan(((W3 - W2) * xp.tan(0.5 * eta - k * math.pi) + W1) / S)


def _inverse_branch_arctan(value, W1, W2, W3, S, xp: ModuleType):
    # Inverse of eq. (17) (docs/paper-notes.md §4): k = round(A/π), ρ = A − kπ,
    # η = 2kπ + 2 atan((S tan ρ − W1) / (W3 − W2)).
    k = xp.floor(value / math.pi + 0.5)
    rho = value - k * math.pi
    return 2.0 * k * math.pi + 2.0 * xp.atan((S * xp.tan(rho) - W1) / (W3 - W2))


def _rise(eta, W1, W2, W3, S, xp: ModuleType):
    # A(η) − A(0). Near η = 0 the difference of the two arctangents cancels
    # (for a strong drift the arcs' η are far below A(0)'s ulp): there it is
    # one arctangent, by the tangent of a difference, tan(A(η) − A(0)) =
    # k t / (1 + b (b + k t)) with t = tan(η/2), b = W1/S, k = (W3 − W2)/S,
    # which the principal arctangent inverts while |A(η) − A(0)| < 1/2.
    difference = _branch_arctan(eta, W1, W2, W3, S, xp) - xp.atan(W1 / S)
    b, k = W1 / S, (W3 - W2) / S
    if xp is math:
        if abs(difference) >= 0.5:
            return difference
        t = math.tan(0.5 * eta)
        return math.atan(k * t / (1.0 + b * (b + k * t)))
    t = np.tan(0.5 * eta)
    with np.errstate(divide="ignore", invalid="ignore"):  # only where the difference is kept
        close = np.arctan(k * t / (1.0 + b * (b + k * t)))
    return np.where(np.abs(difference) < 0.5, close, difference)


@dataclass(frozen=True)
class ReducedSystem:
    """Constants W1 … W5 and S of the reduced-order system for one target.

    Build it with :meth:`for_target`. All W are in kg²·m² (the m0-scaled
    inertia units of Appendix I), S likewise.

    Attributes
    ----------
    W1, W2, W3, W4, W5 : float
        eqs. (16), (20), with ``W4 = −m0 P0/u_m + m0 (J1 + J2) + k4 + k5 +
        2 k8 cos(φ1r − φ2r)`` and ``W5`` the same with ``+m0 P0/u_m``
        (docs/paper-notes.md §2).
    S : float
        ``sqrt(W3² − W1² − W2²)`` (> 0 for every physical body).
    u_max : float
        Joint speed of the arcs (rad/s).
    drift : float
        ``m0 P0 / u_m`` (kg²·m²): W5 − W4 is twice this, kept on its own
        because W4 and W5 round it away when it is tiny against the inertias.
    """

    W1: float
    W2: float
    W3: float
    W4: float
    W5: float
    S: float
    u_max: float
    drift: float

    @classmethod
    def for_target(cls, body: Body, joint_target: tuple[float, float],
                   momentum: float, u_max: float) -> "ReducedSystem":
        """Constants for the surface through the target joint angles ``(φ1r, φ2r)`` (rad)."""
        k = body.coefficients
        phi1, phi2 = joint_target
        cos_difference = math.cos(phi1 - phi2)
        W1 = -2.0 * (k.k6 * math.sin(phi1) + k.k7 * math.sin(phi2))
        W2 = 2.0 * (k.k6 * math.cos(phi1) + k.k7 * math.cos(phi2))
        W3 = k.m0 * k.Ja + k.k1 + k.k2 + k.k3 + 2.0 * k.k8 * cos_difference
        common = k.m0 * (body.J1 + body.J2) + k.k4 + k.k5 + 2.0 * k.k8 * cos_difference
        drift = k.m0 * momentum / u_max
        S_squared = W3 * W3 - W1 * W1 - W2 * W2
        # W3 + W1 sin η + W2 cos η is m0 × the inertia about the system CG,
        # positive for every Body (its validation excludes the one zero).
        S = math.sqrt(S_squared)
        return cls(W1=W1, W2=W2, W3=W3, W4=common - drift, W5=common + drift, S=S,
                   u_max=u_max, drift=drift)

    @property
    def arc_difference_factor(self) -> float:
        """c in ``h1(η) − h2(η) = c·(A(η) − A(0))``: ``c = 2(W4 − W5)/S = −4 m0 P0/(u_m S)``.

        (docs/paper-notes.md §4.) From the drift itself, not from W4 − W5, in
        which rounding leaves few correct digits, or none, when the drift is
        tiny against the inertias.
        """
        return -4.0 * self.drift / self.S

    @property
    def branch_arctan_at_zero(self) -> float:
        """A(0) = atan(W1/S)."""
        return math.atan(self.W1 / self.S)

    # -- branch-continuous arctangent, eq. (17) ------------------------------

    def branch_arctan(self, eta: ArrayLike) -> NDArray:
        """A(η) of eq. (17), continuous and increasing in η (rad → rad)."""
        return _branch_arctan(np.asarray(eta, dtype=float), self.W1, self.W2, self.W3,
                              self.S, np)

    def raw_arctan(self, eta: ArrayLike) -> NDArray:
        """The arctangent of eqs. (16)/(20) without the correction: jumps at η = ±π, ±3π, …"""
        eta = np.asarray(eta, dtype=float)
        return np.arctan(((self.W3 - self.W2) * np.tan(0.5 * eta) + self.W1) / self.S)

    def inverse_branch_arctan(self, value: ArrayLike) -> NDArray:
        """η such that A(η) = value (docs/paper-notes.md §4)."""
        return _inverse_branch_arctan(np.asarray(value, dtype=float), self.W1, self.W2,
                                      self.W3, self.S, np)

    # -- closed-form trajectories, eqs. (15)-(20) ---------------------------

    def h1(self, eta: ArrayLike) -> NDArray:
        """q3 − C1 along an arc with u = −u_m, eq. (16), anchored at h1(0) = 0 (rad)."""
        return self._h(np.asarray(eta, dtype=float), self.W4, np)

    def h2(self, eta: ArrayLike) -> NDArray:
        """q3 − C2 along an arc with u = +u_m, eq. (20), anchored at h2(0) = 0 (rad)."""
        return self._h(np.asarray(eta, dtype=float), self.W5, np)

    def h(self, eta: ArrayLike, direction: int) -> NDArray:
        """``h1`` for ``direction = -1`` (u = −u_m), ``h2`` for ``+1``."""
        return self._h(np.asarray(eta, dtype=float), self.W5 if direction > 0 else self.W4, np)

    def slope(self, eta: ArrayLike, direction: int) -> NDArray:
        """dq3/dη along an arc with u = direction·u_m, the integrand of eqs. (16)/(20)."""
        eta = np.asarray(eta, dtype=float)
        W = self.W5 if direction > 0 else self.W4
        s, c = np.sin(eta), np.cos(eta)
        return (0.5 * self.W1 * s + 0.5 * self.W2 * c + W) / (self.W1 * s + self.W2 * c + self.W3)

    def rise(self, eta: ArrayLike) -> NDArray:
        """A(η) − A(0), accurate to the last bits also where η is tiny (rad → rad)."""
        return _rise(np.asarray(eta, dtype=float), self.W1, self.W2, self.W3, self.S, np)

    def eta_for_rise(self, rise: float) -> float:
        """η such that A(η) − A(0) = ``rise`` (docs/paper-notes.md §4, §7).

        A small rise is inverted through the tangent of the difference (see
        :meth:`rise`), exactly and without the cancellation that A(0) + rise
        suffers where the rise is below A(0)'s ulp; the answer is checked
        against :meth:`rise`, and otherwise eq. (17) is inverted directly.
        """
        if abs(rise) < 0.5:
            b, k = self.W1 / self.S, (self.W3 - self.W2) / self.S
            tangent = math.tan(rise)
            denominator = k * (1.0 - b * tangent)
            if denominator != 0.0:
                eta = 2.0 * math.atan(tangent * (1.0 + b * b) / denominator)
                if abs(self._rise_scalar(eta) - rise) <= 1e-12 * (1.0 + abs(rise)):
                    return eta
        return self._inverse_branch_arctan_scalar(self.branch_arctan_at_zero + rise)

    def _h(self, eta, W, xp):
        rise = _rise(eta, self.W1, self.W2, self.W3, self.S, xp)
        return 0.5 * eta + (2.0 * W - self.W3) / self.S * rise

    # scalar versions for the planner (math instead of NumPy: ~20× faster per call)

    def _h_scalar(self, eta: float, direction: int) -> float:
        return self._h(eta, self.W5 if direction > 0 else self.W4, math)

    def _branch_arctan_scalar(self, eta: float) -> float:
        return _branch_arctan(eta, self.W1, self.W2, self.W3, self.S, math)

    def _rise_scalar(self, eta: float) -> float:
        return _rise(eta, self.W1, self.W2, self.W3, self.S, math)

    def _inverse_branch_arctan_scalar(self, value: float) -> float:
        return _inverse_branch_arctan(value, self.W1, self.W2, self.W3, self.S, math)

__dir__ = public_dir(__all__)
