"""Read-only arrays for frozen dataclasses."""
from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["frozen_array"]


def frozen_array(values: Any, dtype: Any = None) -> np.ndarray:
    """A read-only array of ``values`` (a copy when ``values`` is an array another object
    may still write to, so freezing never changes the caller's array)."""
    array = np.array(values, dtype=dtype, copy=True)
    array.setflags(write=False)
    return array
