"""Small helpers for reading TOML data files with one-line, key-naming errors.

Every failure raises :class:`vbi_exudyn.errors.InputError` whose message is a single line
``"<file>: <key>: <what is wrong>"``, so the CLI can print it as it is. The helpers are
deliberately generic (a table is a ``dict`` read by :mod:`tomllib`); the modules that own a
file format (e.g. :mod:`vbi_exudyn.vehicle`) declare which keys are required, which are
optional, and which rule each numeric value must satisfy.

Value rules
-----------
``"positive"``
    a finite number > 0 (masses, inertias, stiffnesses, lengths);
``"nonnegative"``
    a finite number >= 0 (dampings, gaps);
``"finite"``
    any finite number (signed offsets).

Integers are accepted where a number is expected (TOML ``42400`` and ``42400.0`` are the
same mass); booleans are not numbers here.
"""
from __future__ import annotations

import difflib
import math
import tomllib
from collections.abc import Callable, Iterable, Mapping
from pathlib import Path
from typing import Any

from vbi_exudyn.errors import InputError

__all__ = [
    "VALUE_RULES",
    "read_toml",
    "check_keys",
    "check_number",
    "check_numbers",
    "file_prefix",
]

#: The numeric rules understood by :func:`check_number`.
VALUE_RULES = ("positive", "nonnegative", "finite")


def file_prefix(source: str | Path) -> Callable[[str], str]:
    """Return a function ``key -> "<source>: <key>"`` used to start error messages.

    Parameters
    ----------
    source : str or Path
        The file the values come from (printed as given).
    """
    name = str(source)
    return lambda key: f"{name}: {key}"


def read_toml(path: str | Path) -> dict[str, Any]:
    """Read a TOML file into a dict.

    Parameters
    ----------
    path : str or Path
        The file to read.

    Returns
    -------
    dict
        The top-level table.

    Raises
    ------
    InputError
        If the file does not exist, cannot be read or is not valid TOML
        (``"<file>: <what is wrong>"``, one line).
    """
    path = Path(path)
    try:
        with path.open("rb") as handle:
            return tomllib.load(handle)
    except FileNotFoundError:
        raise InputError(f"{path}: file not found") from None
    except tomllib.TOMLDecodeError as exc:
        message = " ".join(str(exc).split())
        raise InputError(f"{path}: invalid TOML: {message}") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read: {exc.strerror or exc}") from None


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
        raise ValueError(f"rule: must be one of {VALUE_RULES}, got {rule!r}")
    if isinstance(value, bool) or not isinstance(value, (int, float)):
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
