"""Body layer (its helpers): small argument checks shared by the public functions.

They work on plain Python floats (``math``), not NumPy, because they sit on
the planner's hot path; each error names the field and the value.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Set
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from .errors import InvalidInputError, quoted

__all__ = ["ANGLE_LIMIT", "real_number", "finite_scalar", "positive_scalar", "finite_vector",
           "angle_vector", "integer_option", "check_range", "is_sequence", "rate_bound",
           "momentum_value", "RATE_RANGE", "MOMENTUM_LIMIT", "output_folder", "flag", "check_plan",
           "is_plan", "PLAN_ATTRIBUTES",
           "END_POINT_ULPS", "end_point_slack", "times_in_interval"]

#: Largest accepted |angle| (rad), about 159 000 turns. Beyond it the spacing
#: of doubles (1.9e-9 rad at 1e7) eats into the planners' 1e-9 accuracy, and
#: whole-turn arithmetic on 1e300 would return nonsense.
ANGLE_LIMIT = 1e6


def real_number(value: object) -> float | None:
    """``value`` as a float, or None if it is not a real number.

    A real number is what :class:`numbers.Real` holds (Python's and NumPy's
    integers and floats), less ``True`` and ``False``: a flag passed where a
    number belongs is a mistake. Text is parsed where it is read (the
    command line, a body file), not here. An integer too large for a double
    is read as ±inf.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return None
    try:
        return float(value)
    except OverflowError:  # an integer beyond the largest double: infinite as a float
        return math.inf if value > 0 else -math.inf


def finite_scalar(field: str, value: object) -> float:
    """``value`` as a float, or raise if it is not a finite real number (:func:`real_number`)."""
    number = real_number(value)
    if number is None:
        raise InvalidInputError(field, value, "must be a real number")
    if not math.isfinite(number):
        raise InvalidInputError(field, value, "must be finite")
    return number


def positive_scalar(field: str, value: object) -> float:
    """Return ``value`` as a float, or raise unless it is finite and > 0."""
    number = finite_scalar(field, value)
    if number <= 0.0:
        raise InvalidInputError(field, value, "must be > 0")
    return number


#: Accepted joint-speed bounds u_max (rad/s) and momenta |P0| (kg·m²/s): wide
#: enough for any body, narrow enough that m0·P0/u_max stays a sane double.
RATE_RANGE = (1e-6, 1e6)
MOMENTUM_LIMIT = 1e9


def check_range(field: str, value: object, number: float, low: float, high: float,
                unit: str = "") -> float:
    """Return ``number`` (``value`` as read), or raise unless ``low <= number <= high``."""
    if not low <= number <= high:
        raise InvalidInputError(field, value, f"must lie in [{low:g}, {high:g}]"
                                + (f" {unit}" if unit else ""))
    return number


def rate_bound(field: str, value: object) -> float:
    """A joint-speed bound (rad/s): finite, > 0 and inside :data:`RATE_RANGE`."""
    return check_range(field, value, positive_scalar(field, value), *RATE_RANGE, "rad/s")


def momentum_value(field: str, value: object) -> float:
    """An angular momentum (kg·m²/s): finite, of either sign, ``|P0| <= MOMENTUM_LIMIT``."""
    number = finite_scalar(field, value)
    if abs(number) > MOMENTUM_LIMIT:
        raise InvalidInputError(field, value, f"must be within ±{MOMENTUM_LIMIT:g} kg·m²/s")
    return number


def is_sequence(value: object) -> bool:
    """Whether ``value`` can be read as an ordered, one-dimensional sequence of items.

    Strings, sets and mappings cannot (a set has no order, a dict would give
    its keys), nor can arrays of other than one dimension.
    """
    return not (isinstance(value, (str, bytes, Set, Mapping)) or not isinstance(value, Iterable)
                or getattr(value, "ndim", 1) != 1)


def finite_vector(field: str, value: object, length: int) -> tuple[float, ...]:
    """Return ``value`` as a tuple of ``length`` finite floats, or raise.

    Whatever :func:`is_sequence` refuses is refused, and so is a component
    that :func:`real_number` refuses.
    """
    if type(value) in (tuple, list):  # the common case, without the ABC checks below
        items = value
    elif not is_sequence(value):
        raise InvalidInputError(field, value, f"must be a sequence of {length} numbers")
    else:
        items = list(value)
    if isinstance(value, np.ndarray) and value.dtype.kind not in "iuf":
        raise InvalidInputError(field, value, f"must be a sequence of {length} real numbers "
                                f"(not an array of dtype {value.dtype})")
    if len(items) != length:
        raise InvalidInputError(
            field, value, f"must have {length} components, not {len(items)}"
        )
    if all(type(item) is float for item in items) and all(map(math.isfinite, items)):
        return tuple(items)  # the common case, on the planner's hot path
    return tuple(finite_scalar(f"{field}[{index}]", item) for index, item in enumerate(items))


def integer_option(field: str, value: object, minimum: int, maximum: int | None = None) -> int:
    """Return ``value`` as an int in ``[minimum, maximum]``, or raise (bools refused)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InvalidInputError(field, value, "must be an integer")
    if value < minimum or (maximum is not None and value > maximum):
        bound = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
        raise InvalidInputError(field, value, f"must be {bound}")
    return int(value)


def angle_vector(field: str, value: object, length: int) -> tuple[float, ...]:
    """:func:`finite_vector` for angles (rad): also ``|angle| <= ANGLE_LIMIT``."""
    numbers = finite_vector(field, value, length)
    if max(map(abs, numbers)) > ANGLE_LIMIT:
        index = next(i for i, number in enumerate(numbers) if abs(number) > ANGLE_LIMIT)
        raise InvalidInputError(f"{field}[{index}]", numbers[index],
                                f"must be within ±{ANGLE_LIMIT:g} rad")
    return numbers


#: How many units in the last place an interval's end points may be missed by:
#: a time computed another way (a flight time, T from other switching times)
#: may differ from the interval's end in its last bits, as SciPy's
#: interpolators and ``OdeSolution`` allow.
END_POINT_ULPS = 4


def end_point_slack(start: float, end: float) -> float:
    """How far (s) a time may lie outside ``[start, end]`` and still count as inside."""
    return END_POINT_ULPS * float(np.spacing(max(abs(start), abs(end))))


def times_in_interval(field: str, t: object, start: float, end: float,
                      interval: str = "interval") -> NDArray:
    """``t`` as a float array inside ``[start, end]``, or raise naming ``field``.

    Times within :func:`end_point_slack` of an end point are moved onto it;
    anything else outside the interval, or not finite, is refused.

    Parameters
    ----------
    field : str
        The argument's name, for the message.
    t : array_like
        Times (s), any shape.
    start, end : float
        The interval (s).
    interval : str
        What the interval is, for the message ("the plan's interval").

    Returns
    -------
    ndarray, the shape of ``t``
    """
    try:
        raw = np.asarray(t)
        times = raw.astype(float) if raw.dtype.kind in "iuf" else None
    except (TypeError, ValueError):
        times = None
    if times is None:  # text, flags, objects: not times
        raise InvalidInputError(field, t, "must be a time or an array of times (s)")
    if times.size:
        slack = end_point_slack(start, end)
        if (not np.all(np.isfinite(times)) or times.min() < start - slack
                or times.max() > end + slack):
            raise InvalidInputError(field, t, f"must lie in {interval} [{start!r}, {end!r}] s")
        times = np.asarray(np.clip(times, start, end))
    return times


def flag(field: str, value: object) -> bool:
    """``value`` as a bool, or raise: only True and False (also NumPy's) are flags."""
    if not isinstance(value, (bool, np.bool_)):
        raise InvalidInputError(field, value, "must be True or False")
    return bool(value)


#: What every plan has (see :class:`somersault.Plan`).
PLAN_ATTRIBUTES = ("body", "x0", "target", "momentum", "u_max", "T", "arcs")


def is_plan(value: object) -> bool:
    """Whether ``value`` has what every plan has (:data:`PLAN_ATTRIBUTES`)."""
    return all(hasattr(value, name) for name in PLAN_ATTRIBUTES)


def check_plan(field: str, value: object) -> None:
    """Raise unless ``value`` has what every plan has (a result of :func:`somersault.plan`)."""
    if not is_plan(value):
        raise InvalidInputError(field, value, "must be a plan (a result of somersault.plan)")


def check_plan_body(body: object, planned_for: object, hint: str = "") -> None:
    """Raise unless ``body`` is the body a plan was made for (``planned_for``)."""
    if planned_for != body:
        raise InvalidInputError("body", body, f"is not the body the plan was made for "
                                f"({quoted(planned_for)})" + (f"; {hint}" if hint else ""))


def output_folder(field: str, path: object) -> Path:
    """``path`` as a folder that exists (created with its parents if needed), or raise."""
    if not isinstance(path, (str, Path)) or str(path) == "":
        raise InvalidInputError(field, path, "must be the path of a folder")
    folder = Path(path)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except (OSError, ValueError) as error:  # ValueError: a NUL in the path
        raise InvalidInputError(field, str(path), f"must be a folder that can be created "
                                f"({error.strerror or error})") from None
    return folder
