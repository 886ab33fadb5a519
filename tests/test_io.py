"""atomic_write: complete files or none."""

from __future__ import annotations

import os
import stat

import pytest

from mintraj.io import atomic_write


def test_success_replaces_file_with_ordinary_permissions(tmp_path):
    f = tmp_path / "out.txt"
    f.write_text("old")
    with atomic_write(f) as fh:
        fh.write("new")
    assert f.read_text() == "new"
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(f.stat().st_mode) == 0o666 & ~umask
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_failure_leaves_old_file_and_no_temporary(tmp_path):
    f = tmp_path / "out.txt"
    f.write_text("old")
    with pytest.raises(RuntimeError):
        with atomic_write(f) as fh:
            fh.write("half")
            raise RuntimeError("boom")
    assert f.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]
