"""Writing output files completely or not at all."""

from __future__ import annotations

import contextlib
import os
import tempfile
import tomllib
from os import PathLike
from typing import IO, Iterator

from .errors import OutputError

__all__ = [
    "atomic_write", "check_figure_file", "check_output_dir", "check_output_file", "make_output_dir",
    "read_text", "read_toml",
]


@contextlib.contextmanager
def atomic_write(
    file: str | PathLike[str], mode: str = "w", **open_kwargs
) -> Iterator[IO]:
    """Open a temporary file beside `file`, and move it into place on success.

    If the body raises, the temporary file is removed and `file` is left as
    it was: a reader never sees half a file.

    Raises
    ------
    OutputError
        If the file cannot be created or written (the message names it); an
        ``OSError`` from the body is turned into one too.
    """
    target = os.fspath(file)
    directory = os.path.dirname(os.path.abspath(target))
    try:
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=".tmp-",
                                   suffix=os.path.basename(target))
    except OSError as exc:
        raise OutputError(f"cannot write {target!r}: {exc.strerror} "
                          f"(directory {directory!r})") from None
    # mkstemp creates the file 0600; give it the mode an ordinary open() would.
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)
    try:
        with os.fdopen(fd, mode, **open_kwargs) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError):
            # a full disk or a target that is a directory, say; the body's
            # own errors of other kinds pass through unchanged
            raise OutputError(f"cannot write {target!r}: {exc.strerror or exc}") from None
        raise


def make_output_dir(directory: str | PathLike[str]) -> str:
    """Create `directory` (and its parents) if needed; return it as a string.

    Raises
    ------
    OutputError
        If it cannot be created or is not a writable directory.
    """
    path = os.fspath(directory)
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create the output directory {path!r}: "
                          f"{exc.strerror or exc}") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise OutputError(f"the output directory {path!r} is not writable")
    return path


def check_output_dir(directory: str | PathLike[str]) -> str:
    """Check, without creating anything, that `directory` can be made and written.

    It is either a writable directory, or missing with a writable directory
    as its nearest existing ancestor.  Commands call this before their work
    (a bad ``--out`` must not cost a long run) and create the directory only
    once there is something to write into it.

    Raises
    ------
    OutputError
        If a part of the path is a file, or nothing can be written there.
    """
    path = os.fspath(directory)
    probe = os.path.abspath(path)
    while not os.path.exists(probe):
        parent = os.path.dirname(probe)
        if parent == probe:
            break
        probe = parent
    if not os.path.isdir(probe):
        raise OutputError(f"cannot create the output directory {path!r}: {probe!r} is a file")
    if not os.access(probe, os.W_OK | os.X_OK):
        what = "output directory" if probe == os.path.abspath(path) else "directory"
        raise OutputError(f"cannot write the output directory {path!r}: the {what} "
                          f"{probe!r} is not writable")
    return path


def check_output_file(file: str | PathLike[str]) -> str:
    """Check, without creating anything, that `file` can be written.

    Its directory must exist and be writable, and `file` must not be a
    directory.

    Raises
    ------
    OutputError
        Naming the file and what is wrong.
    """
    name = os.fspath(file)
    directory = os.path.dirname(os.path.abspath(name))
    if os.path.isdir(name):
        raise OutputError(f"cannot write {name!r}: it is a directory")
    if not os.path.isdir(directory):
        raise OutputError(f"cannot write {name!r}: the directory {directory!r} does not exist")
    if not os.access(directory, os.W_OK | os.X_OK):
        raise OutputError(f"cannot write {name!r}: the directory {directory!r} is not writable")
    return name


def check_figure_file(file: str | PathLike[str]) -> str:
    """The matplotlib format of a figure file name (its extension), checked.

    Raises
    ------
    OutputError
        If the extension is missing or not a format matplotlib can write,
        or the file cannot be written (see :func:`check_output_file`).
    """
    from matplotlib.backend_bases import FigureCanvasBase

    name = os.fspath(file)
    formats = FigureCanvasBase.get_supported_filetypes()
    ext = os.path.splitext(name)[1].lstrip(".").lower()
    if ext not in formats:
        raise OutputError(
            f"figure file {name!r}: unknown format {ext or '(no extension)'!r}; "
            f"use one of {', '.join(sorted(formats))}"
        )
    check_output_file(name)
    return ext


def read_text(file: str | PathLike[str], kind: str, error: type[Exception],
              encoding: str = "utf-8") -> str:
    """The text of a file, or `error` saying which `kind` of file could not be
    read and why (missing, a directory, not permitted, not `encoding`: the
    offending byte and its position)."""
    try:
        with open(file, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise error(f"cannot read {kind} file {str(file)!r}: {exc.strerror or exc}") from None
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as exc:
        raise error(f"{kind} file {str(file)!r} is not {encoding.upper()} text: byte "
                    f"{data[exc.start]:#04x} at position {exc.start}") from None


def read_toml(file: str | PathLike[str], kind: str, error: type[Exception]) -> dict:
    """Parse a TOML file, or raise `error` saying which `kind` of file failed and why."""
    text = read_text(file, kind, error)
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{kind} file {str(file)!r} is not valid TOML: {exc}") from None
