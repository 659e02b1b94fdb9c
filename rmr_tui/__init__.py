"""rmr-tui: a terminal console and headless commands for the Kobuki robot with an RPLidar."""

__version__ = "0.1.0"  # the one place it is written: pyproject.toml reads it
