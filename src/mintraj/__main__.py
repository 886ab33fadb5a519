"""``python -m mintraj`` runs the command line."""

from .cli import main

# Guarded: Dask's worker processes start by importing the parent's main module.
if __name__ == "__main__":
    main()
