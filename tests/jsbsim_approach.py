"""The aircraft at the approach trim on a bare ``jsbsim.FGFDMExec`` (no dlc.sim): the set-up
tests/fcs_test.py and tests/faults_test.py share (600 m, 95 m/s, gear up, canard 0; the trim
values of BUILDUP.md §12), and a loop that records properties."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dlc import paths
from dlc import properties as P

FT = 0.3048
RATE_HZ = 120
#: approach trim, gear up, canard 0 (BUILDUP.md §12)
TRIM_ALPHA_DEG = 6.49
TRIM_ELEVATOR_DEG = 1.348
TRIM_THROTTLE = 0.0975


def approach_fdm(root: Path | None = None, throttle: float = TRIM_THROTTLE, alpha_offset_deg: float = 0.0,
                 all_axes: bool = False):
    """Loaded, initialised (``run_ic``) and running at the approach trim, α offset by
    ``alpha_offset_deg``; the pitch axis held by the external interface at the trim surfaces
    (``all_axes``: lateral and throttle too: the bare airframe, the surfaces do what we say)."""
    import jsbsim

    f = jsbsim.FGFDMExec(str(root or paths.jsbsim_root()), None)
    f.set_debug_level(0)
    assert f.load_model("admire")
    f.set_dt(1.0 / RATE_HZ)
    values = [(P.IC_H_SL_FT, 600.0 / FT), (P.IC_VT_FPS, 95.0 / FT), (P.IC_ALPHA_DEG, TRIM_ALPHA_DEG + alpha_offset_deg),
              (P.IC_GAMMA_DEG, 0.0), (P.GEAR_CMD_NORM, 0.0), (P.GEAR_POS, 0.0), (P.THROTTLE_CMD_NORM, throttle),
              (P.EXT_PITCH_ENGAGE, 1.0), (P.EXT_CANARD_CMD_DEG, 0.0), (P.EXT_ELEVATOR_CMD_DEG, TRIM_ELEVATOR_DEG)]
    if all_axes:
        values += [(P.EXT_LATERAL_ENGAGE, 1.0), (P.EXT_THROTTLE_ENGAGE, 1.0), (P.EXT_AILERON_CMD_DEG, 0.0),
                   (P.EXT_RUDDER_CMD_DEG, 0.0), (P.EXT_THROTTLE_CMD_NORM, throttle)]
    for prop, v in values:
        f[prop.name] = v
    f.run_ic()
    f[P.SET_RUNNING.name] = -1
    return f


def run_props(f, seconds: float, props: dict, each=None) -> dict:
    """Run ``seconds`` at 120 Hz (``each(f)`` before every step); the properties ``props``
    (name → property) after every step, as arrays."""
    out = {k: [] for k in props}
    for _ in range(int(round(seconds * RATE_HZ))):
        if each is not None:
            each(f)
        f.run()
        for k, p in props.items():
            out[k].append(f[p])
    return {k: np.asarray(v) for k, v in out.items()}
