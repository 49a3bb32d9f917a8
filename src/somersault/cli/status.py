"""Command line (the top layer): its exit statuses and landing tolerances."""

from __future__ import annotations

from .._namespace import public_dir

__all__ = ["EXIT_MISSED", "EXIT_USAGE", "EXIT_UNREACHABLE", "EXIT_FAILED", "EXIT_INTERRUPTED",
           "LANDING_TOLERANCE", "LANDING_RTOL"]

#: Exit statuses: 0 done; the plan misses its target in simulation, or
#: ``verify`` says FAIL; a usage error or bad input (a value, a body file, a
#: file that cannot be written); the target cannot be reached (nor the dive
#: done) by the method; a computation failed (an optimiser, the simulation,
#: the physics engine, a missing extra); interrupted by Ctrl-C.
EXIT_MISSED = 1
EXIT_USAGE = 2
EXIT_UNREACHABLE = 3
EXIT_FAILED = 4
EXIT_INTERRUPTED = 130
#: Largest simulated final error (rad) that ``somersault plan`` accepts as a landing,
#: or :data:`LANDING_RTOL` of the angle the motion sweeps where that is larger.
LANDING_TOLERANCE = 1e-6
#: Relative part of the landing tolerance: a motion that sweeps 1e5 rad or more (tens of
#: thousands of turns) is held to 1e-10 of its sweep, near what doubles resolve.
LANDING_RTOL = 1e-10

__dir__ = public_dir(__all__)
