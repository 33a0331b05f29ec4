"""Pilot interface: stick → flight-path reference (thesis §4.3)."""

from dlc.pilot.stick import StickConfig, StickMapper

__all__ = ["StickConfig", "StickMapper"]
