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


def parse_mpc_rate_hz(text) -> float:
    """An MPC sample rate from the command line: a rate that divides the 120 Hz loop
    (120, 60, 40, 30, 24, 20, ...); ``argparse.ArgumentTypeError`` naming the rule otherwise."""
    import argparse

    from dlc.laws.base import check_rate_hz

    try:
        r = float(str(text).strip())
        check_rate_hz(r, "--mpc-rate-hz")
    except ValueError as exc:
        msg = str(exc) if "--mpc-rate-hz" in str(exc) else f"--mpc-rate-hz must be a number that divides 120 Hz, got {text!r}"
        raise argparse.ArgumentTypeError(msg) from None
    return r


def parse_kmax(text) -> int:
    """The Fast MPC iteration cap Kmax from the command line (an integer in 1 … 100)."""
    import argparse

    try:
        k = int(str(text).strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"--kmax must be an integer in 1 … 100, got {text!r}") from None
    if not 1 <= k <= 100:
        raise argparse.ArgumentTypeError(f"--kmax must be an integer in 1 … 100, got {k}")
    return k


def add_mpc_options(parser) -> None:
    """``--mpc-rate-hz`` and ``--kmax`` for commands that can fly the MPC law
    (read by :func:`dlc.laws.mpc.make_mpc_laws`; ignored by the other laws)."""
    parser.add_argument("--mpc-rate-hz", dest="mpc_rate", type=parse_mpc_rate_hz, metavar="HZ",
                        help="MPC sample rate, a divisor of the 120 Hz loop (default 30, the thesis' choice)")
    parser.add_argument("--kmax", type=parse_kmax, metavar="K",
                        help="Fast MPC Newton iteration cap Kmax (1 … 100; default the law's, 5)")
