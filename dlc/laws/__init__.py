"""Control laws. Pure Python/NumPy: no JSBSim import anywhere in this package.

Each law takes a :class:`~dlc.laws.base.Measurement` (and the pilot's
:class:`~dlc.laws.base.PilotInput`) and returns :class:`~dlc.laws.base.Commands`.
"""
