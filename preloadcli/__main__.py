"""``python -m preloadcli`` runs the ``preload`` command line."""

from preloadcli.cli import main

if __name__ == "__main__":  # not when a spawned batch worker imports the main module
    main()
