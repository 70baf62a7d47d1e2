"""The one atomic-write helper (bridge_fem.atomic, re-exported by vbi_exudyn._util.files):
readers see the old file or the whole new one; files get the permissions of an ordinary
open() (0644 under umask 022, not mkstemp's 0600); a failed write leaves nothing behind."""
import os

import pytest

from bridge_fem import atomic
from bridge_fem.atomic import atomic_path, write_text_atomically
from vbi_exudyn._util import files


def test_vbi_exudyn_uses_the_same_helper():
    assert files.write_text_atomically is write_text_atomically
    assert files.atomic_path is atomic_path


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o077, 0o600), (0o002, 0o664)])
def test_written_files_follow_the_umask(tmp_path, umask, mode):
    old = os.umask(umask)
    try:
        path = write_text_atomically(tmp_path / "a.json", "{}")
        with atomic_path(tmp_path / "b.png", suffix=".png") as tmp:   # written by name
            tmp.write_bytes(b"\x00\x01")
    finally:
        os.umask(old)
    raw = tmp_path / "b.png"
    assert path.read_text() == "{}" and raw.read_bytes() == b"\x00\x01"
    assert (path.stat().st_mode & 0o777, raw.stat().st_mode & 0o777) == (mode, mode)


def test_replaces_an_existing_file_whole(tmp_path):
    path = tmp_path / "case.json"
    path.write_text("old")
    write_text_atomically(path, "new")
    assert path.read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["case.json"]


def test_a_failed_write_leaves_neither_the_file_nor_a_temporary(tmp_path, monkeypatch):
    target = tmp_path / "case.json"

    def refuse(src, dst):
        raise OSError("disk full")

    monkeypatch.setattr(atomic.os, "replace", refuse)
    with pytest.raises(OSError):
        write_text_atomically(target, "{}")
    assert list(tmp_path.iterdir()) == []


def test_a_failing_writer_keeps_the_old_file(tmp_path):
    path = tmp_path / "fig.png"
    path.write_bytes(b"old")
    with pytest.raises(RuntimeError), atomic_path(path, suffix=".png") as tmp:
        assert tmp.suffix == ".png" and tmp.parent == tmp_path
        tmp.write_bytes(b"half")
        raise RuntimeError("plot failed")
    assert path.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["fig.png"]
