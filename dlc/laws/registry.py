"""The law sets every command can fly: one :class:`LawSet` per name, listed in :func:`_law_sets`.

A law set is what ``--law NAME`` selects: a frozen configuration class (ranged
fields, one check in ``__post_init__``), a ``build(model, trim, config) ->
list[Law]`` and the stick it offers the pilot. The laws never linearise: a law
set that needs a linear design model names its states and inputs
(:attr:`LawSet.model_states`, :attr:`LawSet.model_inputs`) and the caller
(:func:`dlc.flight.build_laws`) hands ``build`` our linearisation at the trim.

A new law = its class (with its config and ``build``) + one line in
:func:`_law_sets`. The CLI maps its options onto the config's fields with
``dataclasses.replace`` (:func:`dlc.commands.law_config`); no argparse
namespace reaches a law.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Callable

#: stick kinds: "gamma" = the DLC laws' flight-path stick (delta / set-point modes,
#: :mod:`dlc.pilot.stick`); "pitch_rate" = the conventional XML law's pitch-rate stick
STICK_KINDS = ("gamma", "pitch_rate")


@dataclass(frozen=True)
class LawSet:
    """One entry of the registry.

    Attributes
    ----------
    name : the ``--law`` name
    config_class : frozen dataclass of the law's settings
    build : ``build(model, trim, config) -> list[Law]`` (``model`` is a
        :class:`dlc.linear_model.LinearModel` when :attr:`model_states` is set, else None)
    stick : one of :data:`STICK_KINDS`
    defaults : config fields that differ from the class defaults for this name
        (e.g. ``{"solver": "osqp"}`` for ``mpc-osqp``)
    model_states, model_inputs : states and inputs of the linear design model
        ``build`` needs (empty: no model)
    """

    name: str
    config_class: type
    build: Callable[..., list]
    stick: str
    defaults: dict = field(default_factory=dict)
    model_states: tuple = ()
    model_inputs: tuple = ()

    def __post_init__(self):
        if not isinstance(self.name, str) or not self.name or not self.name.replace("-", "_").isidentifier():
            raise ValueError(f"law name must be a non-empty identifier-like string, got {self.name!r}")
        if not callable(self.build):
            raise ValueError(f"build of law {self.name!r} must be callable")
        if self.stick not in STICK_KINDS:
            raise ValueError(f"stick of law {self.name!r} must be one of {STICK_KINDS}, got {self.stick!r}")
        if not dataclasses.is_dataclass(self.config_class):
            raise ValueError(f"config_class of law {self.name!r} must be a dataclass")

    @property
    def gamma_stick(self) -> bool:
        """True for a DLC law (flight-path stick with delta / set-point modes)."""
        return self.stick == "gamma"

    @property
    def needs_model(self) -> bool:
        return bool(self.model_states)

    @property
    def predictive(self) -> bool:
        """True for a predictive law (its config has a prediction ``horizon``: the MPC settings apply)."""
        return "horizon" in {f.name for f in dataclasses.fields(self.config_class)}

    def config(self, config=None, **changes):
        """The law's configuration: ``config`` (or the name's default) with ``changes``
        (fields of :attr:`config_class`) applied by ``dataclasses.replace``."""
        if config is None:
            config = self.config_class(**self.defaults)
        elif not isinstance(config, self.config_class):
            raise ValueError(f"law {self.name!r} takes a {self.config_class.__name__}, got {type(config).__name__}")
        known = {f.name for f in dataclasses.fields(self.config_class)}
        bad = sorted(set(changes) - known)
        if bad:
            raise ValueError(f"law {self.name!r} has no setting {', '.join(bad)}; settings: {', '.join(sorted(known))}")
        return dataclasses.replace(config, **changes) if changes else config


def _law_sets() -> tuple[LawSet, ...]:
    """The registry: one line per law set (imports here, so that importing the
    registry stays cheap)."""
    from dlc.laws.conventional import ConventionalConfig, build_conventional_laws
    from dlc.laws.lq import INPUTS, MODEL_STATES as LQ_STATES, LQConfig, build_lq_laws
    from dlc.laws.mpc import MODEL_STATES as MPC_STATES, MPCConfig, build_mpc_laws

    return (
        LawSet("conventional", ConventionalConfig, build_conventional_laws, stick="pitch_rate"),
        LawSet("lq", LQConfig, build_lq_laws, stick="gamma", model_states=LQ_STATES, model_inputs=INPUTS),
        LawSet("mpc", MPCConfig, build_mpc_laws, stick="gamma", defaults={"solver": "fast"},
               model_states=MPC_STATES, model_inputs=INPUTS),
        LawSet("mpc-osqp", MPCConfig, build_mpc_laws, stick="gamma", defaults={"solver": "osqp"},
               model_states=MPC_STATES, model_inputs=INPUTS),
    )


_REGISTRY: dict[str, LawSet] = {}


def _registry() -> dict[str, LawSet]:
    if not _REGISTRY:
        for ls in _law_sets():
            _REGISTRY.setdefault(ls.name, ls)
    return _REGISTRY


def register_law(law_set: LawSet) -> None:
    """Add (or replace) a law set, e.g. a test's own law."""
    if not isinstance(law_set, LawSet):
        raise ValueError(f"register_law takes a LawSet, got {type(law_set).__name__}")
    _registry()[law_set.name] = law_set


def get_law(name) -> LawSet:
    """The law set ``name`` (a LawSet is returned as it is).

    Raises
    ------
    ValueError
        If no law of that name is registered; the message lists the known names.
    """
    if isinstance(name, LawSet):
        return name
    reg = _registry()
    try:
        return reg[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown law {name!r}; known laws: {', '.join(sorted(reg))}") from None


def law_names(stick: str | None = None) -> list[str]:
    """Sorted names of the registered law sets (only those with ``stick`` if given)."""
    return sorted(n for n, ls in _registry().items() if stick is None or ls.stick == stick)
