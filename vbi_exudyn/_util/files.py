"""Atomic file output (the implementation lives in :mod:`bridge_fem.atomic`)."""
from bridge_fem.atomic import atomic_path, write_text_atomically

__all__ = ["atomic_path", "write_text_atomically"]
