"""Dives (above the verification layer): the flight, and the dive asked for."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._namespace import public_dir
from .._validation import (ANGLE_LIMIT, angle_vector, check_range, finite_scalar,
                          momentum_value, positive_scalar, rate_bound)
from ..body import Body
from ..errors import (
    MISSING,
    InvalidInputError,
    UnreachableTargetError,
)
from ..planners.bang_bang import LONGEST_PLAN

__all__ = ["Flight", "Dive", "DiveError", "DIVE_METHODS", "HORIZONTAL_VELOCITY", "GRAVITY",
           "FLIGHT_RANGES"]


GRAVITY = 9.81
"""m/s², the default gravity."""

HORIZONTAL_VELOCITY = 2.0
"""m/s, the default horizontal velocity of the CG: the paper's dive (P0 = 70 kg·m²/s,
u_max = 4 rad/s, 6 m/s up from 10 m) passes the platform's edge 1 m clear; from about
1.4 m/s down its legs would sweep through the platform
(:func:`somersault.animation.dive_scene`)."""

DIVE_METHODS = ("bang-bang", "min-effort")
"""Methods that plan for a prescribed final time."""


class DiveError(UnreachableTargetError):
    """A dive's flight time is outside what a method can meet; the message says what would help."""


#: Accepted magnitudes of the flight's numbers (low, high, unit), far beyond
#: any dive; the flight they give must also last at most LONGEST_PLAN.
FLIGHT_RANGES = {
    "takeoff_velocity": (0.0, 1e3, "m/s"),
    "drop": (0.0, 1e5, "m"),
    "gravity": (1e-3, 1e3, "m/s²"),
    "horizontal_velocity": (0.0, 1e3, "m/s"),
}


@dataclass(frozen=True)
class Flight:
    """Ballistic flight of the system CG from takeoff to entry.

    Parameters
    ----------
    takeoff_velocity : float
        Vertical velocity of the CG at takeoff (m/s), up positive, finite and >= 0.
    drop : float
        Height of the CG at takeoff above its height at entry (m), finite and >= 0.
    gravity : float
        g (m/s²), finite and > 0; default 9.81.
    horizontal_velocity : float
        Horizontal velocity of the CG (m/s), finite, either sign; default
        :data:`HORIZONTAL_VELOCITY`, with which the paper's dive from a
        platform clears it.

    Each magnitude must also lie in its :data:`FLIGHT_RANGES` entry.
    """

    takeoff_velocity: float = MISSING
    drop: float = MISSING
    gravity: float = GRAVITY
    horizontal_velocity: float = HORIZONTAL_VELOCITY

    def __post_init__(self) -> None:
        for name in ("takeoff_velocity", "drop"):
            if getattr(self, name) is MISSING:
                raise InvalidInputError(name, MISSING, "is required (m/s or m)")
        v0 = finite_scalar("takeoff_velocity", self.takeoff_velocity)
        if v0 < 0:
            raise InvalidInputError("takeoff_velocity", self.takeoff_velocity,
                                    "must be >= 0 m/s (up positive; a dive leaves upwards or "
                                    "level)")
        drop = finite_scalar("drop", self.drop)
        if drop < 0:
            raise InvalidInputError("drop", self.drop,
                                    "must be >= 0 m: the water is below the CG at takeoff")
        g = positive_scalar("gravity", self.gravity)
        vx = finite_scalar("horizontal_velocity", self.horizontal_velocity)
        if v0 == 0.0 and drop == 0.0:
            raise InvalidInputError("drop", self.drop,
                                    "and takeoff_velocity are both 0: the flight never leaves the "
                                    "water line, so it never reaches the water (give a drop or a "
                                    "takeoff velocity)")
        for name, value in (("takeoff_velocity", v0), ("drop", drop), ("gravity", g),
                            ("horizontal_velocity", vx)):
            low, high, unit = FLIGHT_RANGES[name]
            check_range(name, getattr(self, name), abs(value), low, high,
                        unit + (" in magnitude" if name == "horizontal_velocity" else ""))
            object.__setattr__(self, name, value)
        if self.flight_time > LONGEST_PLAN:
            raise InvalidInputError("drop", self.drop,
                                    f"with takeoff_velocity {v0:g} m/s and gravity {g:g} m/s² "
                                    f"gives a flight of {self.flight_time:.6g} s, longer than "
                                    f"any plan ({LONGEST_PLAN:g} s)")

    @property
    def flight_time(self) -> float:
        """T_f = (v0 + sqrt(v0² + 2 g H)) / g (s)."""
        v0, g = self.takeoff_velocity, self.gravity
        return (v0 + math.sqrt(v0 * v0 + 2.0 * g * self.drop)) / g

    @property
    def apex(self) -> float:
        """Largest height of the CG above takeoff (m)."""
        return self.takeoff_velocity**2 / (2.0 * self.gravity)

    def cg(self, t: ArrayLike) -> NDArray:
        """Position of the system CG relative to takeoff at time(s) ``t`` (m), shape (..., 2)."""
        t = np.asarray(t, dtype=float)
        return np.stack([self.horizontal_velocity * t,
                         self.takeoff_velocity * t - 0.5 * self.gravity * t * t], axis=-1)


@dataclass(frozen=True)
class Dive:
    """A dive: who, with how much spin, from which posture, into which, how many somersaults.

    Defaults are the paper's example: takeoff posture (−0.5, 0, −π/2), entry
    joints (0, 0), 1.5 somersaults, so the default target is (0, 0, 5π/2).

    Parameters
    ----------
    body : Body
    momentum : float
        P0 about the CG (kg·m²/s). The somersaults go its way (forwards for 0).
    u_max : float
        Joint speed bound (rad/s), > 0.
    flight : Flight
    takeoff_posture : (float, float, float)
        (ψ1, ψ2, θ) at takeoff (rad).
    entry_joints : (float, float)
        (ψ1, ψ2) at entry (rad).
    somersaults : float
        Number of whole or half turns, finite and >= 0.
    """

    body: Body = MISSING
    momentum: float = MISSING
    u_max: float = MISSING
    flight: Flight = MISSING
    takeoff_posture: tuple[float, float, float] = (-0.5, 0.0, -0.5 * math.pi)
    entry_joints: tuple[float, float] = (0.0, 0.0)
    somersaults: float = 1.5

    def __post_init__(self) -> None:
        for name in ("body", "momentum", "u_max", "flight"):
            if getattr(self, name) is MISSING:
                raise InvalidInputError(name, MISSING, "is required")
        if not isinstance(self.body, Body):
            raise InvalidInputError("body", self.body, "must be a somersault.Body")
        if not isinstance(self.flight, Flight):
            raise InvalidInputError("flight", self.flight, "must be a somersault.dive.Flight")
        object.__setattr__(self, "momentum", momentum_value("momentum", self.momentum))
        object.__setattr__(self, "u_max", rate_bound("u_max", self.u_max))
        object.__setattr__(self, "takeoff_posture",
                           angle_vector("takeoff_posture", self.takeoff_posture, 3))
        object.__setattr__(self, "entry_joints", angle_vector("entry_joints", self.entry_joints, 2))
        count = finite_scalar("somersaults", self.somersaults)
        if count < 0:
            raise InvalidInputError("somersaults", self.somersaults, "must be >= 0")
        object.__setattr__(self, "somersaults", count)
        if abs(self.target[2]) > ANGLE_LIMIT:
            raise InvalidInputError("somersaults", self.somersaults,
                                    f"puts the entry angle beyond ±{ANGLE_LIMIT:g} rad")

    @property
    def flight_time(self) -> float:
        """T_f of the flight (s)."""
        return self.flight.flight_time

    @property
    def target(self) -> tuple[float, float, float]:
        """Entry joints and the takeoff angle plus ``somersaults`` turns along the momentum."""
        direction = -1.0 if self.momentum < 0 else 1.0
        theta = self.takeoff_posture[2] + direction * 2.0 * math.pi * self.somersaults
        return (self.entry_joints[0], self.entry_joints[1], theta)


def _check_dive(dive: object) -> None:
    if not isinstance(dive, Dive):
        raise InvalidInputError("dive", dive, "must be a somersault.dive.Dive")


__dir__ = public_dir(__all__)
