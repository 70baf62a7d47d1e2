"""Atomic file output: readers see the old file or the whole new one, never a part.

The one implementation for both packages (``vbi_exudyn._util.files`` re-exports it;
``bridge_fem`` is the lowest layer, so it lives here). The temporary file is created in
the target's folder with mode 0666 filtered by the process umask — the permissions an
ordinary ``open(path, "w")`` would give (0644 with the usual umask 022) — and moved over
the target with :func:`os.replace`. :func:`tempfile.mkstemp` is not used: it creates
files 0600, which would make results unreadable to colleagues sharing a folder.
"""
from __future__ import annotations

import os
import secrets
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["atomic_path", "write_text_atomically"]


@contextmanager
def atomic_path(path: str | os.PathLike[str], suffix: str = "") -> Iterator[Path]:
    """Yield a fresh temporary path next to ``path``; on success move it onto ``path``.

    The body writes the temporary file by name (e.g. h5py, matplotlib, meshio). On an
    exception the temporary file is removed and ``path`` is left untouched.

    Parameters
    ----------
    path : path-like
        The final file; its folder must exist.
    suffix : str
        Suffix of the temporary name (some writers choose the format by it, e.g. ".png").
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{secrets.token_hex(6)}.tmp{suffix}")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    os.close(fd)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text_atomically(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; return ``path``."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return Path(path)
