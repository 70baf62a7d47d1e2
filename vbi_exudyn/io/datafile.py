"""Reading TOML data files with one-line, key-naming errors.

The value checks are in :mod:`vbi_exudyn._util.checks`.
"""
from __future__ import annotations

import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

from vbi_exudyn.errors import InputError

__all__ = ["read_toml", "file_prefix"]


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
