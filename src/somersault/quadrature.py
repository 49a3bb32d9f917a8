"""Model layer: body rotation along a straight line in shape space (Gauss–Legendre).

While both joints move at constant rates ``u = (u1, u2)`` the body angle
changes by ``∫ θ̇ dt`` with θ̇ from eq. (2); there is no closed form for it
(docs/paper-notes.md §3: the paper used MATLAB's ``quad8``). The rule here is a fixed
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

from ._namespace import public_dir
from .body import Body
from .dynamics import momentum_map_coefficients

__all__ = ["ORDER", "panel_width", "panel_count", "composite_rule", "body_rotation", "shape_period",
           "less_turns", "TWO_PI_PARTS", "CACHED_PANELS", "CHUNK_NODES"]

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


#: 2π in three parts, the first two of 30 significant bits (Cody and Waite's
#: argument reduction): a whole number of turns up to 2**23 times either is
#: exact in doubles, so angles up to 5e7 rad lose their turns to about 1e-16 rad.
TWO_PI_PARTS = (6.283185310661793, -3.4822062768002926e-09, -1.401373759235972e-18)


def less_turns(angles: ArrayLike) -> NDArray:
    """``angles`` (rad) less their nearest whole turns, to about 1e-16 rad (up to 5e7 rad).

    ``numpy.remainder(angles, 2π)`` subtracts turns of a rounded 2π, which at
    1e5 rad is off by 1e-11 rad, and by different amounts for two angles.
    """
    angles = np.asarray(angles, dtype=float)
    turns = np.round(angles / (2.0 * math.pi))
    first, second, third = TWO_PI_PARTS
    return ((angles - turns * first) - turns * second) - turns * third


def shape_period(u: tuple[float, float]) -> float | None:
    """Period (s) of the integrand of eq. (2) while the joints move at constant rates ``u``.

    The integrand depends on the shape through cos ψ1, cos ψ2 and
    cos(ψ1 − ψ2) only. When one rate is zero or both have the same size, as on
    every bang arc, all three repeat after ``2π / max(|u1|, |u2|)``; for other
    rates (or none) there is no common period and None is returned.
    """
    fast, slow = sorted((abs(float(u[0])), abs(float(u[1]))), reverse=True)
    if fast == 0.0 or (slow != 0.0 and slow != fast):
        return None
    return 2.0 * math.pi / fast


#: Largest number of nodes evaluated in one NumPy call (2 MB a row of doubles).
CHUNK_NODES = 1 << 18


def body_rotation(body: Body, psi_start: tuple[float, float], u: tuple[float, float],
                  momentum: float, duration: ArrayLike, panels: int | None = None) -> NDArray:
    """Change of the body angle while the joints move at constant rates.

    Where the rates have a common period (:func:`shape_period`) and a
    duration spans more than one, the rotation over one period is computed
    once and multiplied: the work and memory are those of at most one
    period, however far the joints travel.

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
        (see the module docstring), or for one period where the rotation is
        reduced to one.

    Returns
    -------
    ndarray, shape like ``duration``
        ``θ(duration) − θ(0)`` in rad.
    """
    duration = np.asarray(duration, dtype=float)
    scalar = duration.ndim == 0
    speed = max(abs(u[0]), abs(u[1]))
    longest = float(duration) if scalar else float(np.max(duration, initial=0.0))
    period = shape_period(u)
    if period is not None and longest > period:
        one_period = panel_count(body, speed, period)
        panels = one_period if panels is None else min(panels, one_period)
        whole = np.floor(duration / period)
        rest = np.clip(duration - whole * period, 0.0, period)
        per_period = _rotation(body, psi_start, u, momentum, np.float64(period), panels)
        return whole * per_period + _rotation(body, psi_start, u, momentum, rest, panels)
    if panels is None:
        panels = panel_count(body, speed, longest)
    return _rotation(body, psi_start, u, momentum, duration, panels)


def _rotation(body: Body, psi_start, u, momentum: float, duration: NDArray,
              panels: int) -> NDArray:
    """:func:`body_rotation` on ``panels`` equal panels, without the periodic reduction."""
    scalar = duration.ndim == 0
    nodes, weights = composite_rule(panels)
    u1, u2 = float(u[0]), float(u[1])
    # The angles less their turns: at 1e5 rad the nodes' angles start + rate·t
    # would be rounded to 1e-11 rad, which a motion of many turns adds up.
    psi1, psi2 = (float(angle) for angle in less_turns(psi_start))
    # θ̇ = γ1 + γ2 u1 + γ3 u2 = (q12 + N2 u1 + N3 u2) / D, eq. (2) with the
    # numbers of dynamics.momentum_map_coefficients: numerator and denominator
    # are linear in the basis (1, cos ψ1, cos ψ2, cos(ψ1 − ψ2)). The basis
    # angles move linearly in time, so every basis function is
    # cos(start + rate·t) (the constant 1 is cos(0 + 0·t)); one matrix product
    # gives all angles at all nodes. Few, large NumPy calls: on the planner's
    # hot path the per-call overhead, not the 20 nodes, is what costs.
    d0, d1, d2, d3, b0, b1, b2, b3, c0, c1, c2, c3, drift = momentum_map_coefficients(
        body, momentum)
    basis_weights = np.array((
        (d0, d1, d2, d3),
        (drift + u1 * b0 + u2 * c0, u1 * b1 + u2 * c1, u1 * b2 + u2 * c2, u1 * b3 + u2 * c3),
    ))
    if scalar:  # time runs over duration × nodes: fold the duration into the rates
        d = float(duration)
        lines = np.array(((0.0, 0.0), (psi1, u1 * d), (psi2, u2 * d),
                          (psi1 - psi2, (u1 - u2) * d)))
        both = basis_weights @ np.cos(lines @ nodes)
        return np.float64(d * ((both[1] / both[0]) @ weights))
    lines = np.array(((0.0, 0.0), (psi1, u1), (psi2, u2), (psi1 - psi2, u1 - u2)))
    flat = duration.ravel()
    out = np.empty(flat.shape)
    # A chunk of durations at a time, so that memory stays bounded however many
    # times and panels there are.
    step = max(1, CHUNK_NODES // nodes.shape[1])
    for first in range(0, flat.size, step):
        chunk = flat[first:first + step]
        t = (chunk[:, None] * nodes[1]).ravel()
        times = np.stack([np.ones_like(t), t])
        both = basis_weights @ np.cos(lines @ times)
        rate = (both[1] / both[0]).reshape(chunk.shape + weights.shape)
        out[first:first + step] = chunk * (rate @ weights)
    return out.reshape(duration.shape)


#: Largest rule kept by :func:`composite_rule`'s cache (panels); larger rules
#: (long motions of nearly singular bodies) are built when asked and dropped.
CACHED_PANELS = 512


def composite_rule(panels: int) -> tuple[NDArray, NDArray]:
    """Nodes (as rows 1 and t on [0, 1]) and weights of the composite rule.

    Rules of up to :data:`CACHED_PANELS` panels are cached.

    Returns
    -------
    nodes : ndarray, shape (2, panels·ORDER)
        A row of ones and the node times on [0, 1].
    weights : ndarray, shape (panels·ORDER,)
        The weights on [0, 1].
    """
    if panels <= CACHED_PANELS:
        return _cached_rule(panels)
    return _rule(panels)


@lru_cache(maxsize=64)
def _cached_rule(panels: int) -> tuple[NDArray, NDArray]:
    return _rule(panels)


def _rule(panels: int) -> tuple[NDArray, NDArray]:
    """The rule of :func:`composite_rule`, built anew, read-only."""
    fractions = ((np.arange(panels)[:, None] + _UNIT_NODES) / panels).ravel()
    nodes = np.stack([np.ones_like(fractions), fractions])
    weights = np.tile(_UNIT_WEIGHTS / panels, panels)
    nodes.flags.writeable = False
    weights.flags.writeable = False
    return nodes, weights

__dir__ = public_dir(__all__)
