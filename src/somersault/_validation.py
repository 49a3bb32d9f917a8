"""Small argument checks shared by the public functions.

They work on plain Python floats (``math``), not NumPy, because they sit on
the planner's hot path; each error names the field and the value.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from pathlib import Path

from .errors import InvalidInputError

__all__ = ["finite_scalar", "positive_scalar", "finite_vector", "output_folder"]


def finite_scalar(field: str, value: object) -> float:
    """Return ``value`` as a float, or raise if it is not a finite real number."""
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise InvalidInputError(field, value, "must be a real number") from None
    if not math.isfinite(number):
        raise InvalidInputError(field, value, "must be finite")
    return number


def positive_scalar(field: str, value: object) -> float:
    """Return ``value`` as a float, or raise unless it is finite and > 0."""
    number = finite_scalar(field, value)
    if number <= 0.0:
        raise InvalidInputError(field, value, "must be > 0")
    return number


def finite_vector(field: str, value: object, length: int) -> tuple[float, ...]:
    """Return ``value`` as a tuple of ``length`` finite floats, or raise."""
    if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
        raise InvalidInputError(field, value, f"must be a sequence of {length} numbers")
    try:
        numbers = tuple(map(float, value))  # type: ignore[arg-type]
    except (TypeError, ValueError):
        numbers = None
    if numbers is not None and len(numbers) == length and all(map(math.isfinite, numbers)):
        return numbers
    # Something is wrong: find the first culprit for the message.
    items = list(value)  # type: ignore[call-overload]
    if len(items) != length:
        raise InvalidInputError(
            field, value, f"must have {length} components, not {len(items)}"
        )
    for index, item in enumerate(items):
        try:
            number = float(item)
        except (TypeError, ValueError):
            raise InvalidInputError(
                f"{field}[{index}]", item, "must be a real number"
            ) from None
        if not math.isfinite(number):
            raise InvalidInputError(f"{field}[{index}]", item, "must be finite")
    raise AssertionError("unreachable")  # pragma: no cover


def output_folder(field: str, path: object) -> Path:
    """``path`` as a folder that exists (created with its parents if needed), or raise."""
    folder = Path(path)  # type: ignore[arg-type]
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InvalidInputError(field, str(path), f"must be a folder that can be created "
                                f"({error.strerror or error})") from None
    return folder
