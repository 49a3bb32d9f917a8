"""Body rotation along a straight line in shape space, by Gauss–Legendre quadrature.

While both joints move at constant rates ``u = (u1, u2)`` the body angle
changes by ``∫ θ̇ dt`` with θ̇ from eq. (2); there is no closed form for it
(ERRATA §3: the paper used MATLAB's ``quad8``). The rule here is a fixed
20-point Gauss–Legendre rule on equal panels. The panel width, measured in
the angle swept by the faster joint, is ``min(1, 2·sqrt(I_min/I_max))`` rad,
where ``I_min/I_max`` is the body's inertia ratio over all postures
(:attr:`~somersault.Body.inertia_range`): the closer the inertia comes
to zero, the closer the integrand's complex poles come to the real axis and
the narrower the panels must be. Measured against ``scipy.integrate.quad``
over thousands of random bodies, the relative error stays below 1e-13, and
below 1e-12 for contrived bodies with inertia ratios down to 1e-4 (whose
three CGs nearly coincide; ``tests/test_quadrature.py``). Below a ratio of
about 1e-5 the error grows past 1e-12: no real body comes near that.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .body import Body

__all__ = ["ORDER", "panel_width", "panel_count", "composite_rule", "body_rotation"]

ORDER = 20
"""Number of Gauss–Legendre nodes per panel."""

_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(ORDER)
# Nodes and weights mapped from [-1, 1] to [0, 1].
_UNIT_NODES = 0.5 * (_NODES + 1.0)
_UNIT_WEIGHTS = 0.5 * _WEIGHTS


def panel_width(body: Body) -> float:
    """Largest swept joint angle per panel (rad) for this body."""
    smallest, largest = body.inertia_range
    return min(1.0, 2.0 * math.sqrt(smallest / largest))


def panel_count(body: Body, speed: float, duration: float) -> int:
    """Number of panels for a motion at joint speed ``speed`` (rad/s) lasting ``duration`` (s)."""
    return max(1, math.ceil(abs(speed) * duration / panel_width(body)))


def body_rotation(body: Body, psi_start: tuple[float, float], u: tuple[float, float],
                  momentum: float, duration: ArrayLike, panels: int | None = None) -> NDArray:
    """Change of the body angle while the joints move at constant rates.

    Parameters
    ----------
    body : Body
    psi_start : (float, float)
        Joint angles at the start (rad).
    u : (float, float)
        Constant joint rates (rad/s).
    momentum : float
        P0 (kg·m²/s).
    duration : array_like, shape (N,) or scalar
        Lengths of time over which to integrate (s), each >= 0.
    panels : int, optional
        Number of equal panels; by default enough for the longest duration
        (see the module docstring).

    Returns
    -------
    ndarray, shape like ``duration``
        ``θ(duration) − θ(0)`` in rad.
    """
    duration = np.asarray(duration, dtype=float)
    scalar = duration.ndim == 0
    if panels is None:
        longest = float(duration) if scalar else float(np.max(duration, initial=0.0))
        panels = panel_count(body, max(abs(u[0]), abs(u[1])), longest)
    nodes, weights = composite_rule(panels)
    u1, u2 = float(u[0]), float(u[1])
    psi1, psi2 = float(psi_start[0]), float(psi_start[1])
    # θ̇ = (m0 P0 + (m0 J1 + b) u1 + (m0 J2 + c) u2) / (m0 Ja + a), eq. (2) with
    # ERRATA §2, with a, b, c read off the rows of dynamics.inertia_matrix:
    # numerator and denominator are linear in (1, cos ψ1, cos ψ2, cos(ψ1 − ψ2)).
    # The basis angles move linearly in time, so every basis function is
    # cos(start + rate·t) (the constant 1 is cos(0 + 0·t)); one matrix product
    # gives all angles at all nodes. Few, large NumPy calls: on the planner's
    # hot path the per-call overhead, not the 20 nodes, is what costs.
    k = body.coefficients
    (a0, a1, a2, a3), (b0, b1, _, b3), (c0, _, c2, c3) = k.matrix.tolist()
    basis_weights = np.array((
        (k.m0 * k.Ja + a0, a1, a2, a3),
        (k.m0 * (momentum + body.J1 * u1 + body.J2 * u2) + u1 * b0 + u2 * c0,
         u1 * b1, u2 * c2, u1 * b3 + u2 * c3),
    ))
    if scalar:  # time runs over duration × nodes: fold the duration into the rates
        d = float(duration)
        times = nodes
    else:
        d = 1.0
        t = (duration[..., None] * nodes[1]).ravel()
        times = np.stack([np.ones_like(t), t])
    lines = np.array(((0.0, 0.0), (psi1, u1 * d), (psi2, u2 * d), (psi1 - psi2, (u1 - u2) * d)))
    both = basis_weights @ np.cos(lines @ times)
    rate = both[1] / both[0]
    if scalar:
        return np.float64(d * (rate @ weights))
    return duration * (rate.reshape(duration.shape + weights.shape) @ weights)


@lru_cache(maxsize=64)
def composite_rule(panels: int) -> tuple[NDArray, NDArray]:
    """Nodes (as rows 1 and t on [0, 1]) and weights of the composite rule.

    Returns
    -------
    nodes : ndarray, shape (2, panels·ORDER)
        A row of ones and the node times on [0, 1].
    weights : ndarray, shape (panels·ORDER,)
        The weights on [0, 1].
    """
    fractions = ((np.arange(panels)[:, None] + _UNIT_NODES) / panels).ravel()
    nodes = np.stack([np.ones_like(fractions), fractions])
    weights = np.tile(_UNIT_WEIGHTS / panels, panels)
    nodes.flags.writeable = False
    weights.flags.writeable = False
    return nodes, weights
