"""Writing output files completely or not at all."""

from __future__ import annotations

import contextlib
import os
import tempfile
import tomllib
from os import PathLike
from typing import IO, Iterator

from .errors import OutputError

__all__ = ["atomic_write", "make_output_dir", "read_toml"]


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


def read_toml(file: str | PathLike[str], kind: str, error: type[Exception]) -> dict:
    """Parse a TOML file, or raise `error` saying which `kind` of file failed and why."""
    try:
        with open(file, "rb") as fh:
            return tomllib.load(fh)
    except OSError as exc:
        raise error(f"cannot read {kind} file {str(file)!r}: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{kind} file {str(file)!r} is not valid TOML: {exc}") from None
