"""Standard JSON text for the files a run or a sweep writes.

RFC 8259 JSON has no ``Infinity`` or ``NaN``; Python's ``json`` writes them by default and
strict readers (jq, JavaScript, many JSON libraries) then refuse the file. Every
non-finite float becomes ``null`` here; where such a value has a meaning (an index that
is undefined because a wheel unloaded), the writer of the dict says so beside it
(:func:`vbi_exudyn.results.safety.safety_summary`).
"""
from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

__all__ = ["finite_or_none", "json_text"]


def finite_or_none(value: Any) -> Any:
    """``value`` with every non-finite float (also inside dicts, lists and tuples)
    replaced by None; numpy scalars become Python numbers."""
    if isinstance(value, dict):
        return {k: finite_or_none(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_or_none(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def json_text(value: Any, indent: int | None = 1) -> str:
    """Standard JSON text of ``value`` (non-finite floats written as null)."""
    return json.dumps(finite_or_none(value), indent=indent, allow_nan=False)
