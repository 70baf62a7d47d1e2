"""Validation of user values with one-line :class:`~vbi_exudyn.errors.InputError` messages.

Every failure is a single line ``"<where>: <what is wrong>"`` (``where`` names the file and
the key, or the argument), so the CLI can print it as it is. The helpers are generic; the
modules that own a file format declare which keys are required, which are optional, and
which rule each numeric value must satisfy.

Value rules
-----------
``"positive"``
    a finite number > 0 (masses, inertias, stiffnesses, lengths);
``"nonnegative"``
    a finite number >= 0 (dampings, gaps);
``"finite"``
    any finite number (signed offsets).

Integers are accepted where a number is expected (TOML ``42400`` and ``42400.0`` are the
same mass), numpy scalars too; booleans are not numbers here.
"""
from __future__ import annotations

import difflib
import math
import numbers
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from vbi_exudyn.errors import InputError

__all__ = ["VALUE_RULES", "check_keys", "check_number", "check_numbers", "check_integer",
           "check_seed", "check_choice"]

#: The numeric rules understood by :func:`check_number`.
VALUE_RULES = ("positive", "nonnegative", "finite")


def check_keys(
    table: Mapping[str, Any],
    required: Iterable[str],
    optional: Iterable[str],
    prefix: Callable[[str], str],
) -> None:
    """Check that ``table`` has every required key and no unknown key.

    Parameters
    ----------
    table : Mapping
        The table read from the file.
    required, optional : iterable of str
        Keys that must be present / may be present.
    prefix : callable
        ``key -> "<file>: <key>"`` (see :func:`file_prefix`).

    Raises
    ------
    InputError
        ``"<file>: <key>: unknown key (did you mean ...?)"`` (or the allowed keys) for the
        first unknown key, else
        ``"<file>: <key>: missing required key"`` for the first missing one.
    """
    required = list(required)
    allowed = required + [key for key in optional if key not in required]
    for key in table:
        if key not in allowed:
            close = difflib.get_close_matches(str(key), allowed, n=1)
            hint = f"did you mean {close[0]!r}?" if close else f"allowed: {', '.join(allowed)}"
            raise InputError(f"{prefix(key)}: unknown key ({hint})")
    for key in required:
        if key not in table:
            raise InputError(f"{prefix(key)}: missing required key")


def check_number(value: Any, rule: str, where: str) -> float:
    """Check one numeric value against a rule and return it as a float.

    Parameters
    ----------
    value : object
        The value to check.
    rule : {"positive", "nonnegative", "finite"}
        The rule it must satisfy.
    where : str
        Start of the error message, e.g. ``"pioneer_m.toml: m_carbody"``.

    Returns
    -------
    float
        ``float(value)``.

    Raises
    ------
    InputError
        ``"<where>: must be a number, got ..."`` or ``"<where>: must be > 0, got ..."``, etc.
    """
    if rule not in VALUE_RULES:
        raise InputError(f"rule: must be one of {VALUE_RULES}, got {rule!r}")
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise InputError(f"{where}: must be a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise InputError(f"{where}: must be finite, got {value!r}")
    if rule == "positive" and not number > 0.0:
        raise InputError(f"{where}: must be > 0, got {value!r}")
    if rule == "nonnegative" and not number >= 0.0:
        raise InputError(f"{where}: must be >= 0, got {value!r}")
    return number


def check_numbers(
    table: Mapping[str, Any],
    rules: Mapping[str, str],
    prefix: Callable[[str], str],
) -> dict[str, float]:
    """Check every key of ``rules`` that is present in ``table``.

    Parameters
    ----------
    table : Mapping
        Values by key.
    rules : Mapping
        Rule (see :data:`VALUE_RULES`) by key.
    prefix : callable
        ``key -> "<file>: <key>"``.

    Returns
    -------
    dict
        The checked values as floats (only the keys present in ``table``).
    """
    return {key: check_number(table[key], rule, prefix(key))
            for key, rule in rules.items() if key in table}


def check_integer(value: Any, where: str, minimum: int | None = None) -> int:
    """Check an integer (``bool`` is not one) with an optional lower bound; return it."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise InputError(f"{where}: must be an integer, got {value!r}")
    if minimum is not None and value < minimum:
        raise InputError(f"{where}: must be an integer >= {minimum}, got {value!r}")
    return int(value)


def check_seed(seed: Any, where: str = "seed") -> int:
    """Check a random seed: a non-negative integer."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise InputError(f"{where}: must be a non-negative integer, got {seed!r}")
    return int(seed)


def check_choice(value: Any, options: Sequence[Any], where: str) -> Any:
    """Check that ``value`` is one of ``options``; return it."""
    if value not in options:
        raise InputError(f"{where}: must be one of {list(options)}, got {value!r}")
    return value
