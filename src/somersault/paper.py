"""Dive and paper layer: the worked example of Nam & So (2003), section 5, as printed.

Used by ``somersault reproduce``, the demo and the tests: the example's
inputs in one place, and a comparison of what the paper prints with what
this package computes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ._namespace import public_dir
from .body import Body
from .planners import Plan, plan
from .simulation import Simulation, simulate

__all__ = ["EXAMPLE", "PaperExample", "Comparison", "compare_with_paper"]


@dataclass(frozen=True)
class PaperExample:
    """Inputs of the paper's planar dive and the switching times it prints."""

    x0: tuple[float, float, float] = (-0.5, 0.0, -0.5 * math.pi)
    target: tuple[float, float, float] = (0.0, 0.0, 2.5 * math.pi)
    momentum: float = 70.0  # kg·m²/s
    u_max: float = 4.0  # rad/s (printed "[s]", docs/paper-notes.md §3)
    printed: tuple[tuple[str, float], ...] = (("t1", 0.0625), ("t2", 0.9628), ("T", 1.9256))
    printed_digits: int = 4

    def body(self) -> Body:
        """The preset :meth:`Body.nam2003` (J = 1.054 kg·m² fitted, docs/paper-notes.md §5)."""
        return Body.nam2003()

    def plan(self) -> Plan:
        """The two-switch plan for the example."""
        return plan(self.body(), self.x0, self.target, u_max=self.u_max, momentum=self.momentum)


EXAMPLE = PaperExample()


@dataclass(frozen=True)
class Comparison:
    """One row of the paper-versus-computed table.

    ``tolerance`` is half a unit of the last printed digit for the printed
    switching times, and 1e-9 rad for the final errors, which the paper states
    are zero (Fig. 5a).
    """

    quantity: str
    unit: str
    paper: float
    computed: float
    tolerance: float

    @property
    def difference(self) -> float:
        """``computed − paper``."""
        return self.computed - self.paper

    @property
    def agrees(self) -> bool:
        """True if ``|computed − paper| <= tolerance``."""
        return abs(self.difference) <= self.tolerance


def compare_with_paper(
        example: PaperExample = EXAMPLE) -> tuple[Plan, Simulation, list[Comparison]]:
    """Plan and simulate the example and compare with the printed values.

    Returns
    -------
    plan : Plan
    simulation : Simulation
        The independent simulation of the plan.
    rows : list of Comparison
        t1, t2, T against the paper, then the simulated final errors of q1, q2, q3.
    """
    the_plan = example.plan()
    simulation = simulate(the_plan)
    half_digit = 0.5 * 10.0 ** -example.printed_digits
    rows = [Comparison(name, "s", value, getattr(the_plan, name), half_digit)
            for name, value in example.printed]
    for index, name in enumerate(("q1(T)", "q2(T)", "q3(T)")):
        rows.append(Comparison(name, "rad", 0.0, float(simulation.final_error[index]), 1e-9))
    return the_plan, simulation, rows

__dir__ = public_dir(__all__)
