"""The conventional comparison: the JSBSim XML law flies pitch (ADMIRE's
pitch-rate CAS, ``docs/FCS.md``), with the Python auto-throttle and lateral
hold, as in the thesis' comparison (§5).

Registered as ``"conventional"`` -> [AutoThrottle, LateralLaw]. Neither law
commands the canard or elevator, so the simulator leaves the external pitch
interface disengaged and the XML law's surface commands reach the actuators.
"""

from __future__ import annotations

from dlc.laws.autothrottle import AutoThrottle
from dlc.laws.lateral import LateralLaw


def make_conventional_laws(sim=None, trim=None, args=None) -> list:
    """Factory for the registry: [AutoThrottle, LateralLaw] (pitch by the XML law)."""
    return [AutoThrottle(), LateralLaw()]


def _register():
    from dlc.laws.registry import register_law

    register_law("conventional", make_conventional_laws)


_register()
