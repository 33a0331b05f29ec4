"""Where the aircraft, scripts and data live, installed or in a checkout.

Search order for the JSBSim root folder (the one holding ``aircraft/``):

1. the environment variable ``DLC_JSBSIM_ROOT``;
2. ``dlc/_data`` inside the installed package (wheel installs copy
   ``aircraft/`` and ``scripts/`` there);
3. the repository root next to the package (editable installs, checkouts).
"""

from __future__ import annotations

import os
from pathlib import Path

AIRCRAFT_NAME = "admire"


def jsbsim_root() -> Path:
    """Return the folder that holds ``aircraft/admire``.

    Raises
    ------
    FileNotFoundError
        If no candidate folder holds ``aircraft/admire/admire.xml``; the
        message lists every place that was searched.
    """
    candidates = []
    env = os.environ.get("DLC_JSBSIM_ROOT")
    if env:
        candidates.append(Path(env))
    here = Path(__file__).resolve().parent
    candidates += [here / "_data", here.parent]
    for root in candidates:
        if (root / "aircraft" / AIRCRAFT_NAME / f"{AIRCRAFT_NAME}.xml").is_file():
            return root
    searched = ", ".join(str(c / "aircraft" / AIRCRAFT_NAME) for c in candidates)
    raise FileNotFoundError(
        f"aircraft '{AIRCRAFT_NAME}' not found: searched {searched} "
        "(set DLC_JSBSIM_ROOT to the folder that holds aircraft/)"
    )


def aircraft_dir() -> Path:
    """The JSBSim aircraft folder ``aircraft/admire``."""
    return jsbsim_root() / "aircraft" / AIRCRAFT_NAME


def data_dir() -> Path:
    """The aerodata folder ``aircraft/admire/data`` (tables, FCS tables, NOTICE)."""
    return aircraft_dir() / "data"


def source_data_dir() -> Path:
    """The aerodata folder used by the generator (always the checkout's copy
    when it exists, so regenerating never depends on an installed copy)."""
    repo = Path(__file__).resolve().parent.parent / "aircraft" / AIRCRAFT_NAME / "data"
    return repo if repo.is_dir() else data_dir()


def scripts_dir() -> Path:
    """The scenario folder ``scripts/``."""
    return jsbsim_root() / "scripts"
