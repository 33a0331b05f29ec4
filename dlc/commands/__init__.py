"""Subcommands of the ``dlc`` command line, one module per command.

A module ``dlc/commands/<name>.py`` provides ``register(subparsers)`` (adds a
parser with ``set_defaults(func=run)``) and ``run(args) -> int``; the CLI
(:mod:`dlc.cli`) discovers and imports every module here.
"""

from pathlib import Path


def output_folder(path, option: str) -> Path:
    """Create the output folder ``path`` (given with the command-line ``option``) if needed.

    Raises
    ------
    ValueError
        ``path`` is a file, cannot be created or is not writable; the message names
        the option and the path. Commands call this before their run, so that a bad
        folder fails at once and not after minutes of flying.
    """
    import os

    out = Path(path)
    if out.exists() and not out.is_dir():
        raise ValueError(f"{option} {str(out)!r} exists and is not a folder")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise ValueError(f"{option} {str(out)!r} cannot be used as the output folder: {exc.strerror or exc}") from None
    if not os.access(out, os.W_OK):
        raise ValueError(f"{option} {str(out)!r} is not a writable folder")
    return out
