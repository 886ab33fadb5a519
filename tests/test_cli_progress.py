"""What the commands show on stderr: a compile notice and tqdm bars, on a terminal only."""

from __future__ import annotations

import sys

import numba

from mintraj.cli.progress import CompileNotice, Progress


def _terminal(monkeypatch, yes: bool = True):
    monkeypatch.setattr(sys.stderr, "isatty", lambda: yes, raising=False)


def test_the_notice_appears_when_numba_compiles_and_only_then(monkeypatch, capsys):
    _terminal(monkeypatch)
    add_one = numba.njit(lambda x: x + 1)  # not cached: this call compiles
    with CompileNotice(quiet=False):
        assert add_one(1) == 2
    err = capsys.readouterr().err
    assert "compiling mintraj's numba kernels" in err and "compiled the kernels in" in err
    with CompileNotice(quiet=False):  # compiled now: nothing to say
        assert add_one(2) == 3
    assert capsys.readouterr().err == ""


def test_the_notice_is_off_when_quiet_or_not_a_terminal(monkeypatch, capsys):
    for quiet, tty in ((True, True), (False, False)):
        _terminal(monkeypatch, tty)
        fresh = numba.njit(lambda x: x * 2)
        with CompileNotice(quiet=quiet):
            assert fresh(2) == 4
        assert capsys.readouterr().err == ""


def test_progress_bar_on_a_terminal_only(monkeypatch, capsys):
    _terminal(monkeypatch)
    with Progress(False, total=3, unit="segment", desc="racetrack") as bar:
        for k in range(3):
            bar.step(f"segment {k + 1}/3")
    err = capsys.readouterr().err
    assert "racetrack" in err and "3/3" in err and "segment 3/3" in err
    for quiet, tty in ((True, True), (False, False)):
        _terminal(monkeypatch, tty)
        with Progress(quiet, total=3) as bar:
            bar.step("x")
            bar.note("y")
        assert capsys.readouterr().err == ""


def test_stages_count_when_they_end(monkeypatch, capsys):
    _terminal(monkeypatch)
    with Progress(False, unit="stage", desc="warehouse") as bar:
        for text in ("optimising path F", "optimising path N", "timing the legs"):
            bar.stage(text)
            assert bar.done == bar.stages - 1  # the running stage is not done yet
    err = capsys.readouterr().err
    assert "3stage" in err.replace(" ", "") and "timing the legs" in err
