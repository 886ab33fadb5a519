"""Writing output files completely or not at all."""

from __future__ import annotations

import contextlib
import os
import tempfile
import tomllib
from os import PathLike
from typing import IO, Iterator

__all__ = ["atomic_write", "read_toml"]


@contextlib.contextmanager
def atomic_write(
    file: str | PathLike[str], mode: str = "w", **open_kwargs
) -> Iterator[IO]:
    """Open a temporary file beside `file`, and move it into place on success.

    If the body raises, the temporary file is removed and `file` is left as
    it was: a reader never sees half a file.
    """
    target = os.fspath(file)
    directory = os.path.dirname(os.path.abspath(target))
    fd, tmp = tempfile.mkstemp(dir=directory, prefix=".tmp-", suffix=os.path.basename(target))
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
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def read_toml(file: str | PathLike[str], kind: str, error: type[Exception]) -> dict:
    """Parse a TOML file, or raise `error` saying which `kind` of file failed and why."""
    try:
        with open(file, "rb") as fh:
            return tomllib.load(fh)
    except OSError as exc:
        raise error(f"cannot read {kind} file {str(file)!r}: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{kind} file {str(file)!r} is not valid TOML: {exc}") from None
