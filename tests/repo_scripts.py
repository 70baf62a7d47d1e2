"""Import a script of the repository's ``scenarios/`` folder as a module in a test (the
validation and benchmark scripts are files, not packages)."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

#: The repository root.
REPO = Path(__file__).resolve().parents[1]


def load_script(relative: str) -> ModuleType:
    """The script at ``REPO / relative`` (e.g. ``"scenarios/validation/x.py"``), executed
    as a module named after its file, with its folder first on ``sys.path`` while it is
    imported (as when it is run: it may import its neighbours)."""
    path = REPO / relative
    spec = importlib.util.spec_from_file_location(path.stem, path)
    assert spec is not None and spec.loader is not None, path
    module = importlib.util.module_from_spec(spec)
    sys.path.insert(0, str(path.parent))
    try:
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(path.parent))
    return module
