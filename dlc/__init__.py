"""dlc: direct lift control of a Gripen-like delta-canard fighter in JSBSim.

The package flies the ADMIRE/GAM-based JSBSim aircraft in ``aircraft/admire``
with Python control laws (LQ, Fast MPC) that replace the longitudinal flight
control system, and runs scenarios and landing studies with them.
"""

__version__ = "0.1.0"
