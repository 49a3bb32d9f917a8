"""Verification layer: check a planned motion in an independent physics engine.

:func:`verify` runs a plan in an engine nobody here wrote (MuJoCo, the
``mujoco`` extra) and compares where the body ends up with the target and
with this package's own simulation. Engines register by name, as planning
methods do; the engine modules import their back end lazily.
"""

from __future__ import annotations

from typing import Callable

from .._namespace import public_dir
from ..body import Body
from .._validation import check_plan, check_plan_body
from ..errors import InvalidInputError
from .result import Verification, VerificationError

__all__ = ["verify", "Verification", "VerificationError", "ENGINES"]


def _mujoco_engine(*args, **kwargs):
    from .mujoco_engine import run

    return run(*args, **kwargs)


ENGINES: dict[str, Callable[..., Verification]] = {"mujoco": _mujoco_engine}
"""Engine name → function ``run(body, plan, **settings) -> Verification``."""


def verify(*args, engine: str = "mujoco", **settings) -> Verification:
    """Run ``plan`` in an independent physics engine and compare.

    Called as ``verify(plan)``; ``verify(body, plan)`` is accepted too, with
    ``body`` the body the plan was made for.

    Parameters
    ----------
    plan : Plan
        Any plan (with ``arcs``, ``x(t)``, ``x0``, ``target``, ``momentum``,
        ``body``), from any planning method.
    engine : str, default ``"mujoco"``
        A name in :data:`ENGINES`.
    **settings
        Engine settings; for MuJoCo see
        :class:`somersault.verification.mujoco_engine.MujocoSettings`
        (``accurate=True`` selects the documented accurate setting).

    Returns
    -------
    Verification

    Raises
    ------
    InvalidInputError
        Not a plan, an unknown engine, a body other than the plan's, bad
        settings.
    MissingDependencyError
        The engine's package is not installed (the message names the extra).
    VerificationError
        The run failed or diverged (with the engine's warning), or the engine
        and this package's simulation disagree by more than the drive's lag.
    """
    given = list(args)
    plan = settings.pop("plan", None)
    body = settings.pop("body", None)
    if plan is None and given:
        plan = given.pop()
    if body is None and given:
        body = given.pop()
    if given:
        raise InvalidInputError("args", args, "must be verify(plan) or verify(body, plan)")
    if body is not None:  # verify(body, plan): the body must be the plan's
        if not isinstance(body, Body):
            raise InvalidInputError("body", body, "must be a somersault.Body")
        check_plan("plan", plan)
        check_plan_body(body, plan.body)
    check_plan("plan", plan)
    try:
        run = ENGINES[engine]
    except (KeyError, TypeError):  # TypeError: an unhashable name, a list say
        raise InvalidInputError("engine", engine, f"must be one of {sorted(ENGINES)}") from None
    return run(plan.body, plan, **settings)

__dir__ = public_dir(__all__)
