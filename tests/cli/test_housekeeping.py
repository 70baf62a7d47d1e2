"""What users expect of a package: `vbi --version`, a LICENSE, a changelog and a
CITATION.cff that parses (with PyYAML when installed, else a line-based check of the
required top-level keys)."""
import re
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import pytest

from vbi_exudyn.cli import main

ROOT = Path(__file__).resolve().parents[2]
#: the keys CFF 1.2.0 requires at the top level
CFF_REQUIRED = ("cff-version", "message", "title", "authors")


def test_version_prints_the_package_version_and_exits_0(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    version = metadata.version("vbi-exudyn")
    assert capsys.readouterr().out == f"vbi-exudyn {version}\n"
    assert re.fullmatch(r"\d+\.\d+\.\d+\S*", version)


def test_version_from_a_fresh_process():
    done = subprocess.run([sys.executable, "-m", "vbi_exudyn.cli", "--version"],
                          capture_output=True, text=True, timeout=120)
    assert (done.returncode, done.stderr) == (0, "")
    assert done.stdout == f"vbi-exudyn {metadata.version('vbi-exudyn')}\n"


def test_license_is_bsd_3_clause_as_pyproject_declares():
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert text.startswith("BSD 3-Clause License")
    assert "Copyright (c) 2026, the vbi-exudyn developers" in text
    assert 'license = { text = "BSD-3-Clause" }' in (ROOT / "pyproject.toml").read_text()


def test_changelog_has_unreleased_and_the_package_version():
    text = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    headings = re.findall(r"^## \[([^\]]+)\]", text, flags=re.MULTILINE)
    assert headings[:2] == ["Unreleased", metadata.version("vbi-exudyn")]


def _top_level_keys(text: str) -> dict[str, str]:
    """The top-level ``key: value`` lines of a YAML file (no YAML library needed)."""
    keys = {}
    for line in text.splitlines():
        match = re.match(r"^([A-Za-z][\w-]*):(?:\s+(.*))?$", line)
        if match:
            keys[match[1]] = (match[2] or "").strip()
    return keys


def test_citation_cff_has_the_required_keys_and_the_paper():
    text = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    try:
        import yaml
    except ImportError:  # pragma: no cover - depends on the environment
        yaml = None
    keys = _top_level_keys(text)
    assert set(CFF_REQUIRED) <= set(keys)
    assert keys["cff-version"] == "1.2.0"
    assert keys["version"] == metadata.version("vbi-exudyn")
    assert keys["license"] == "BSD-3-Clause"
    assert "steel-truss arch bridge" in text
    if yaml is not None:
        data = yaml.safe_load(text)
        assert data["cff-version"] == "1.2.0" and data["type"] == "software"
        assert data["message"] and data["title"] and data["authors"]
        assert str(data["version"]) == metadata.version("vbi-exudyn")
        (paper,) = data["references"]
        assert {"type", "title", "authors"} <= set(paper)
        assert paper["title"].startswith("Three-dimensional numerical simulation")
        assert [a["family-names"] for a in paper["authors"]] == ["Zeng", "Dimitrakopoulos"]
