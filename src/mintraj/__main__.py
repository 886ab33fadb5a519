"""``python -m mintraj`` runs the command line."""

from .cli import main

main()
