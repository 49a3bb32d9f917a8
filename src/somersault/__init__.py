"""somersault: plan, verify and show how a free-flying jointed body reorients in the air.

The model is the planar three-link body of Nam & So (2003): a body (trunk)
with an arm and a leg on revolute joints, flying freely with a constant
angular momentum P0 about its centre of gravity.

Array layout, everywhere in the package
---------------------------------------
* state ``x = (ψ1, ψ2, θ)``: arm and leg joint angles relative to the body,
  and the body's absolute angle from the horizontal, in rad;
* input ``u = (ψ̇1, ψ̇2)``: joint rates in rad/s;
* batches along the first axis; a time series of states has shape ``(N, 3)``,
  of inputs ``(N, 2)``.

Sign conventions and the geometry are drawn in :class:`Body`'s docstring.

Public API
----------
Body, plan, Plan, lower_bound (a proven lower bound on a request's
minimum time), simulate, Simulation, verify (an independent physics
engine, MuJoCo) and the error types; the modules
:mod:`somersault.dynamics`, :mod:`somersault.kinematics` and
:mod:`somersault.reduced` hold the model's functions. The other modules
(``somersault.dive``, ``somersault.figures``, ``somersault.animation``, …)
are imported when first used, so ``import somersault`` stays light.
"""

import importlib

from .body import Body
from .errors import (
    BodyFileError,
    InvalidInputError,
    JointLimitError,
    MissingDependencyError,
    NoDriftError,
    OptimizationError,
    SomersaultError,
    UnreachableTargetError,
)
from .planners import METHODS, LowerBound, Plan, lower_bound, plan
from .simulation import Simulation, SimulationError, simulate
from .verification import Verification, VerificationError, verify

__all__ = [
    "Body",
    "plan",
    "Plan",
    "METHODS",
    "lower_bound",
    "LowerBound",
    "simulate",
    "Simulation",
    "SomersaultError",
    "InvalidInputError",
    "BodyFileError",
    "UnreachableTargetError",
    "JointLimitError",
    "NoDriftError",
    "SimulationError",
    "verify",
    "Verification",
    "VerificationError",
    "MissingDependencyError",
    "OptimizationError",
]

__version__ = "0.1.0"

#: Submodules reached as attributes of the package, imported when first used.
SUBMODULES = ("animation", "anthropometry", "body", "cli", "control", "controls", "deleva", "dive",
              "dynamics", "errors", "figures", "kinematics", "paper", "planners", "quadrature",
              "reduced", "report", "robustness", "simulation", "verification")


def __getattr__(name: str):
    if name in SUBMODULES:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*__all__, *SUBMODULES, "__version__"})
