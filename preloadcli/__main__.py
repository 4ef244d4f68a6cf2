"""``python -m preloadcli`` runs the ``preload`` command line."""

from preloadcli.cli import main

main()
