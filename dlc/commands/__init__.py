"""Subcommands of the ``dlc`` command line, one module per command.

A module ``dlc/commands/<name>.py`` provides ``register(subparsers)`` (adds a
parser with ``set_defaults(func=run)``) and ``run(args) -> int``; the CLI
(:mod:`dlc.cli`) discovers and imports every module here.
"""
