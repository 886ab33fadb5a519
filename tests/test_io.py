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


def test_missing_directory_is_an_output_error_naming_the_file(tmp_path):
    from mintraj.errors import MintrajError, OutputError
    from mintraj.io import make_output_dir

    target = tmp_path / "nope" / "out.txt"
    with pytest.raises(OutputError, match="nope/out.txt"):
        with atomic_write(target) as fh:
            fh.write("x")
    assert issubclass(OutputError, MintrajError)
    # a target that is a directory fails at the rename: no temporary is left
    (tmp_path / "dir").mkdir()
    with pytest.raises(OutputError, match="dir"):
        with atomic_write(tmp_path / "dir") as fh:
            fh.write("x")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["dir"]
    (tmp_path / "file").write_text("")
    with pytest.raises(OutputError, match="cannot create the output directory"):
        make_output_dir(tmp_path / "file" / "sub")
    assert make_output_dir(tmp_path / "new" / "deep") == str(tmp_path / "new" / "deep")
    assert (tmp_path / "new" / "deep").is_dir()
