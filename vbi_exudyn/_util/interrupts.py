"""Ctrl-C (SIGINT) told apart from a failure, whatever a library made of it.

Python raises ``KeyboardInterrupt`` where the signal arrives. Code that catches broad
exceptions can hide it: Exudyn calls the Python pre-step function from C++, catches the
``KeyboardInterrupt`` raised there and raises its own solver error (a chained message that
reads like a solver bug), and a sweep case that catches ``Exception`` would record it as a
failed case. :func:`handle_interrupts` therefore installs a SIGINT handler that sets a
flag before raising, and :func:`is_interrupt` says whether an exception (or the exception
chain, or the flag) comes from an interrupt. The CLI turns any such exception into one
line and exit status 130; a sweep case never records it as a result.
"""
from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType
from typing import Any

__all__ = ["handle_interrupts", "interrupted", "is_interrupt", "raise_if_interrupted",
           "ignore_interrupts_when_idle", "case_running"]

_state = {"seen": False, "raise": True}


def _handler(signum: int, frame: FrameType | None) -> None:
    _state["seen"] = True
    if _state["raise"]:
        raise KeyboardInterrupt


def interrupted() -> bool:
    """Whether SIGINT arrived since :func:`handle_interrupts` was entered."""
    return _state["seen"]


def is_interrupt(exc: BaseException) -> bool:
    """Whether ``exc`` comes from an interrupt: a ``KeyboardInterrupt`` itself or in its
    ``__cause__`` / ``__context__`` chain, or any exception raised after SIGINT arrived."""
    if _state["seen"]:
        return True
    seen: set[int] = set()
    current: BaseException | None = exc
    while current is not None and id(current) not in seen:
        if isinstance(current, KeyboardInterrupt):
            return True
        seen.add(id(current))
        current = current.__cause__ or current.__context__
    return False


def raise_if_interrupted() -> None:
    """Raise ``KeyboardInterrupt`` if SIGINT arrived (after a library swallowed it)."""
    if _state["seen"]:
        raise KeyboardInterrupt


@contextmanager
def handle_interrupts() -> Iterator[None]:
    """Install the flag-setting SIGINT handler for the body (main thread only; elsewhere
    a no-op), restoring the previous handler afterwards."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGINT)
    previous_hook = sys.unraisablehook
    _state["seen"], _state["raise"] = False, True
    signal.signal(signal.SIGINT, _handler)
    sys.unraisablehook = _quiet_interrupts
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        sys.unraisablehook = previous_hook


def _quiet_interrupts(unraisable: Any) -> None:
    """``sys.unraisablehook`` inside :func:`handle_interrupts`: an interrupt raised where
    Python cannot propagate it (a weakref or ``__del__`` callback run by the garbage
    collector) is not printed as a traceback; the flag is set, and the caller checks it
    (:func:`raise_if_interrupted`). Anything else goes to the default hook."""
    if isinstance(unraisable.exc_value, KeyboardInterrupt):
        return
    sys.__unraisablehook__(unraisable)


def ignore_interrupts_when_idle() -> None:
    """Initializer of a sweep's worker process: SIGINT (Ctrl-C reaches the whole process
    group) sets the flag, and raises only while a case runs (:func:`case_running`), so an
    idle worker does not die with a traceback."""
    _state["seen"], _state["raise"] = False, False
    signal.signal(signal.SIGINT, _handler)


@contextmanager
def case_running() -> Iterator[None]:
    """While the body runs, SIGINT raises ``KeyboardInterrupt`` (in a worker set up by
    :func:`ignore_interrupts_when_idle`; in the main process it always does)."""
    before = _state["raise"]
    _state["raise"] = True
    if _state["seen"]:
        raise KeyboardInterrupt
    try:
        yield
    finally:
        _state["raise"] = before
