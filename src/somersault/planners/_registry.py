"""Planners layer: the registry of methods, chosen by name as ``solve_ivp`` chooses solvers."""

from __future__ import annotations

import importlib
import inspect
from collections.abc import Iterator, MutableMapping
from functools import lru_cache
from typing import Callable

from ..errors import InvalidInputError

__all__ = ["METHODS", "MethodRegistry", "register", "get_method", "check_options",
           "COMMON_ARGUMENTS"]

class MethodRegistry(MutableMapping):
    """Method name → planning function; a built-in method's module is imported when first used.

    Listing the names (``sorted(METHODS)``, ``name in METHODS``) imports
    nothing, so that the command line can offer them as choices without
    loading the time-optimal and min-effort planners.
    """

    def __init__(self, modules: dict[str, str]):
        self._functions: dict[str, Callable] = {}
        self._modules = dict(modules)  # name → module that registers it when imported

    def __getitem__(self, name: str) -> Callable:
        if name not in self._functions and name in self._modules:
            importlib.import_module(self._modules[name])
        return self._functions[name]

    def __setitem__(self, name: str, function: Callable) -> None:
        self._functions[name] = function

    def __delitem__(self, name: str) -> None:
        del self._functions[name]
        self._modules.pop(name, None)

    def __contains__(self, name: object) -> bool:
        return name in self._functions or name in self._modules

    def __iter__(self) -> Iterator[str]:
        return iter({**dict.fromkeys(self._modules), **self._functions})

    def __len__(self) -> int:
        return len({*self._modules, *self._functions})

    def __repr__(self) -> str:
        return f"MethodRegistry({sorted(self)})"


METHODS = MethodRegistry({"min-effort": "somersault.planners.min_effort",
                          "time-optimal": "somersault.planners.time_optimal"})
"""Method name → planning function.

Each takes ``f(body, x0, target, *, u_max, momentum, modulo_2pi, **options)``.
"""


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
    except (KeyError, TypeError):  # TypeError: an unhashable name, a list say
        raise InvalidInputError("method", name, f"must be one of {sorted(METHODS)}") from None


#: Arguments that :func:`somersault.plan` passes to every method itself.
COMMON_ARGUMENTS = frozenset({"body", "x0", "target", "u_max", "momentum", "modulo_2pi"})


def check_options(name: str, function: Callable, options: dict) -> None:
    """Raise if ``options`` holds a keyword that the method ``name`` does not take."""
    if not options:  # the common case, on the planner's hot path
        return
    try:
        known = _keywords(function)
    except TypeError:  # an unhashable callable: no cache
        known = _keywords.__wrapped__(function)
    if known is None:
        return
    for key in options:
        if key not in known:
            raise InvalidInputError(key, options[key], f"is not an option of the {name!r} "
                                    f"method; it takes {sorted(known) or 'none'}")


@lru_cache(maxsize=None)
def _keywords(function: Callable) -> frozenset[str] | None:
    """The options ``function`` takes by keyword; None if it takes ``**kwargs``."""
    try:
        parameters = inspect.signature(function).parameters
    except (TypeError, ValueError):  # no signature to read: let the call decide
        return None
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters.values()):
        return None
    by_keyword = (inspect.Parameter.KEYWORD_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    return frozenset(key for key, p in parameters.items()
                     if p.kind in by_keyword and key not in COMMON_ARGUMENTS)
