"""Body layer (its helpers): what ``dir()`` shows of a public module, its public names."""

from __future__ import annotations

from typing import Callable, Iterable

__all__ = ["public_dir"]


def public_dir(names: Iterable[str]) -> Callable[[], list[str]]:
    """A module-level ``__dir__`` (PEP 562) that lists ``names``, sorted.

    Use as ``__dir__ = public_dir(__all__)`` at the end of a module.
    """
    listed = sorted(names)
    return lambda: list(listed)
