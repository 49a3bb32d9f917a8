"""The registry of planning methods, chosen by name as ``solve_ivp`` chooses its solvers."""

from __future__ import annotations

from typing import Callable

from ..errors import InvalidInputError

__all__ = ["METHODS", "register", "get_method"]

METHODS: dict[str, Callable] = {}
"""Method name → planning function ``f(body, x0, target, *, u_max, momentum, modulo_2pi, **options)``."""


def register(name: str) -> Callable[[Callable], Callable]:
    """Decorator that adds a planning function to :data:`METHODS` under ``name``."""

    def decorator(function: Callable) -> Callable:
        METHODS[name] = function
        return function

    return decorator


def get_method(name: str) -> Callable:
    """The planning function registered as ``name``, or a clear error listing the others."""
    try:
        return METHODS[name]
    except KeyError:
        raise InvalidInputError("method", name, f"must be one of {sorted(METHODS)}") from None
