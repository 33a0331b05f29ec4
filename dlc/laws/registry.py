"""A small registry of control-law factories for ``dlc fly --law NAME``.

Law owners register a factory at import time of their module::

    from dlc.laws.registry import register_law
    register_law("lq", make_lq_laws)   # make_lq_laws(sim, trim, args) -> list[Law]

``dlc fly`` imports the known law modules (see :data:`LAW_MODULES`) before it
looks a name up, so a law module that does not exist yet simply does not
offer its law (any other import error is raised). ``"conventional"`` is always present (the XML law flies).
"""

from __future__ import annotations

import importlib
from typing import Callable

#: factory(sim, trim, args) -> list[Law]; ``args`` is the argparse namespace (may be None)
LawFactory = Callable[..., list]

_REGISTRY: dict[str, LawFactory] = {}

#: modules imported by :func:`load_known_laws` (each may call :func:`register_law`)
LAW_MODULES = (
    "dlc.laws.conventional",
    "dlc.laws.lq",
    "dlc.laws.mpc",
    "dlc.laws.fastmpc",
)


def register_law(name: str, factory: LawFactory) -> None:
    """Register ``factory(sim, trim, args) -> list[Law]`` under ``name``.

    Re-registering the same name replaces the previous factory (module
    reloads in tests). ``name`` must be a non-empty identifier-like string.
    """
    if not isinstance(name, str) or not name or not name.replace("-", "_").isidentifier():
        raise ValueError(f"law name must be a non-empty identifier-like string, got {name!r}")
    if not callable(factory):
        raise ValueError(f"factory for law {name!r} must be callable")
    _REGISTRY[name] = factory


def get_law(name: str) -> LawFactory:
    """The factory registered under ``name``.

    Raises
    ------
    ValueError
        If no law of that name is registered; the message lists the known names.
    """
    load_known_laws()
    try:
        return _REGISTRY[name]
    except KeyError:
        raise ValueError(f"unknown law {name!r}; known laws: {', '.join(sorted(_REGISTRY)) or '(none)'}") from None


def law_names() -> list[str]:
    """Sorted names of the registered laws (after importing the known law modules)."""
    load_known_laws()
    return sorted(_REGISTRY)


def load_known_laws() -> None:
    """Import every module of :data:`LAW_MODULES` that exists.

    Only a missing law module itself (:class:`ModuleNotFoundError` for that
    module or a package on its path) is skipped, so a law not written yet
    simply does not offer its name; any other error while importing a law
    module (a bug, a missing dependency of an existing module) is raised.
    """
    for mod in LAW_MODULES:
        try:
            importlib.import_module(mod)
        except ModuleNotFoundError as exc:
            parts = mod.split(".")
            missing_self = exc.name in {".".join(parts[: i + 1]) for i in range(len(parts))}
            if not missing_self:
                raise
