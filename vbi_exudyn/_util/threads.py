"""The BLAS thread limit of the time loops.

The solvers' time loops work on small dense matrices (at most a few hundred rows), for
which a multi-threaded BLAS spends more on waking its threads than it saves; they run
with one BLAS thread through :mod:`threadpoolctl`, which restores the previous limits
on exit.
"""
from __future__ import annotations

from contextlib import AbstractContextManager
from typing import Any

from threadpoolctl import threadpool_limits

__all__ = ["single_threaded_blas"]


def single_threaded_blas() -> AbstractContextManager[Any]:
    """Context manager: numpy's and scipy's BLAS on one thread inside the block."""
    return threadpool_limits(limits=1, user_api="blas")
