"""The ``mintraj`` command line: parses arguments, calls the library, prints.

Every subcommand lives in a module of its own beside this file; this module
only gathers them and turns errors into one line on stderr: an input error
(:class:`~mintraj.errors.MintrajError`) exits with status 2, a result that
breaks a limit or leaves its corridor
(:class:`~mintraj.errors.LimitViolationError`) with status 1.
"""

from __future__ import annotations

import importlib
import sys

import click

from ..errors import LimitViolationError, MintrajError


class _Group(click.Group):
    def invoke(self, ctx: click.Context):
        try:
            return super().invoke(ctx)
        except MintrajError as exc:
            click.echo(f"mintraj: error: {exc}", err=True)
            ctx.exit(2)
        except LimitViolationError as exc:
            click.echo(f"mintraj: error: {exc}", err=True)
            ctx.exit(1)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="mintraj")
def main() -> None:
    """Minimum-time, jerk-limited trajectories for wheeled mobile robots."""


def _register() -> None:
    # each module of .commands adds its command to `main` when imported
    importlib.import_module(".commands", __name__)


_register()

if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
