"""``python -m gridcover`` runs the CLI."""

from gridcover.cli import main

main()
