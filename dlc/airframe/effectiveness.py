"""Control effectiveness of the six pitch/roll surfaces, from the ADMIRE build-up.

The matrix ``B`` (virtual controls per surface deflection) that
:mod:`dlc.laws.allocation` receives as data: the laws never import the airframe
generator or the simulator, so it is computed here and handed over.

Each column is the central finite difference (±``step_deg``) of the Python twin of
the coefficient build-up (:func:`dlc.airframe.aero.coefficients`, the same tables
JSBSim runs) about a trimmed surface setting, one surface at a time:

* row 0: pitching moment about the c.g., ``Cm_cg = Cm + (−z_ref) CT / c`` (the
  aerodata reference point sits ``ref_offset_m`` from the c.g.; body x forward,
  z down; BUILDUP.md §7), per rad;
* row 1: lift coefficient ``CL = CN cos α − CT sin α`` per rad;
* row 2: rolling moment about the c.g., ``Cl_cg = Cl + z_ref CC / b``, per rad.

Column order: :data:`dlc.laws.allocation.SURFACES`.
"""

from __future__ import annotations

import math

import numpy as np

from dlc.airframe import aero
from dlc.airframe.build import Airframe

#: column order (the FCS names of the surfaces, docs/interface.md)
SURFACES = ("canard-left", "canard-right", "elevon-left-inner", "elevon-left-outer",
            "elevon-right-inner", "elevon-right-outer")
_INPUT_OF = {"canard-left": "left_canard_deg", "canard-right": "right_canard_deg",
             "elevon-left-inner": "left_inner_elevon_deg", "elevon-left-outer": "left_outer_elevon_deg",
             "elevon-right-inner": "right_inner_elevon_deg", "elevon-right-outer": "right_outer_elevon_deg"}

#: the approach condition of the study (M 0.28 at 600 m; α, canard and elevator of the
#: trim, docs/aircraft.md): where the laws are designed
APPROACH = dict(altitude_m=600.0, mach=0.28, alpha_deg=6.6, canard_deg=0.0, elevator_deg=1.5)


def _isa(altitude_m: float) -> tuple[float, float]:
    """(density kg/m³, speed of sound m/s) of the ISA troposphere."""
    t = 288.15 - 0.0065 * altitude_m
    p = 101325.0 * (t / 288.15) ** 5.25588
    return p / (287.05287 * t), math.sqrt(1.4 * 287.05287 * t)


def _twin_input(altitude_m: float, mach: float, alpha_deg: float, canard_deg: float, elevator_deg: float) -> dict:
    """The build-up twin's input at a condition: wings level, no rates, gear up, both canards at
    ``canard_deg``, the four elevons at ``elevator_deg``."""
    rho, a = _isa(altitude_m)
    v = mach * a
    return {"altitude_m": altitude_m, "mach": mach, "V_mps": v, "qbar_Pa": 0.5 * rho * v * v,
            "alpha_deg": alpha_deg, "beta_deg": 0.0, "p_radps": 0.0, "q_radps": 0.0, "r_radps": 0.0,
            "right_canard_deg": canard_deg, "left_canard_deg": canard_deg,
            "right_outer_elevon_deg": elevator_deg, "right_inner_elevon_deg": elevator_deg,
            "left_inner_elevon_deg": elevator_deg, "left_outer_elevon_deg": elevator_deg,
            "rudder_deg": 0.0, "le_flap_deg": 0.0, "gear_down": 0, "capture_ratio": 0.245,
            "alpha_dot_radps": 0.0, "beta_dot_radps": 0.0, "nz_g": 1.0, "q_dot_radps2": 0.0}


def surface_effectiveness(altitude_m: float = APPROACH["altitude_m"], mach: float = APPROACH["mach"],
                          alpha_deg: float = APPROACH["alpha_deg"], canard_deg: float = APPROACH["canard_deg"],
                          elevator_deg: float = APPROACH["elevator_deg"], step_deg: float = 1.0,
                          airframe: Airframe | None = None, yaw: bool = False) -> np.ndarray:
    """B (3×6): rows (Cm about the c.g., CL, Cl about the c.g.) per rad of each surface
    (columns :data:`SURFACES`) at the given condition, wings level, no rates, gear up;
    ``yaw``: a fourth row Cn (about the c.g.: the reference point is only 0.15 m above it,
    a vertical offset does not move the yawing moment)."""
    for name, v, lo, hi in (("altitude_m", altitude_m, 0.0, 12000.0), ("mach", mach, 0.1, 0.6),
                            ("alpha_deg", alpha_deg, -10.0, 30.0), ("canard_deg", canard_deg, -50.0, 25.0),
                            ("elevator_deg", elevator_deg, -28.72, 28.72), ("step_deg", step_deg, 0.01, 5.0)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
            raise ValueError(f"{name} must be a finite number in [{lo:g}, {hi:g}], got {v!r}")
    af = airframe if airframe is not None else Airframe()
    zc = af.ref_offset_m[2]
    base = _twin_input(altitude_m, mach, alpha_deg, canard_deg, elevator_deg)
    ca, sa = math.cos(math.radians(alpha_deg)), math.sin(math.radians(alpha_deg))

    def virtual(inp):
        c = aero.coefficients(inp)
        return np.array([c["Cm"] - zc * c["CT"] / aero.C_REF_M,  # eq. BUILDUP §7 moment transfer
                         c["CN"] * ca - c["CT"] * sa,
                         c["Cl"] + zc * c["CC"] / aero.B_REF_M] + ([c["Cn"]] if yaw else []))

    cols = []
    for s in SURFACES:
        k = _INPUT_OF[s]
        hi_, lo_ = dict(base), dict(base)
        hi_[k] += step_deg
        lo_[k] -= step_deg
        cols.append((virtual(hi_) - virtual(lo_)) / math.radians(2.0 * step_deg))
    return np.column_stack(cols)


def pitch_stiffness_per_rad(altitude_m: float = APPROACH["altitude_m"], mach: float = APPROACH["mach"],
                            alpha_deg: float = APPROACH["alpha_deg"], step_deg: float = 1.0,
                            airframe: Airframe | None = None) -> float:
    """Cm_α about the c.g. [1/rad] at the approach surface setting (central difference ±``step_deg``
    of the build-up twin, no rates, gear up): what ``AircraftSection.cm_alpha_scale`` scales."""
    af = airframe if airframe is not None else Airframe()
    zc = af.ref_offset_m[2]

    def cm(al):
        c = aero.coefficients(_twin_input(altitude_m, mach, al, APPROACH["canard_deg"], APPROACH["elevator_deg"]))
        return c["Cm"] - zc * c["CT"] / aero.C_REF_M

    return (cm(alpha_deg + step_deg) - cm(alpha_deg - step_deg)) / math.radians(2.0 * step_deg)


def rudder_effectiveness(altitude_m: float = APPROACH["altitude_m"], mach: float = APPROACH["mach"],
                         alpha_deg: float = APPROACH["alpha_deg"], step_deg: float = 1.0,
                         airframe: Airframe | None = None) -> np.ndarray:
    """(Cl about the c.g., Cn) per rad of rudder at the approach point (central difference
    ±``step_deg`` of the build-up twin, wings level, no rates, gear up; the surfaces at the
    approach setting of :func:`surface_effectiveness`)."""
    af = airframe if airframe is not None else Airframe()
    zc = af.ref_offset_m[2]
    base = _twin_input(altitude_m, mach, alpha_deg, APPROACH["canard_deg"], APPROACH["elevator_deg"])

    def lat(r):
        c = aero.coefficients(dict(base, rudder_deg=r))
        return np.array([c["Cl"] + zc * c["CC"] / aero.B_REF_M, c["Cn"]])

    return (lat(step_deg) - lat(-step_deg)) / math.radians(2.0 * step_deg)
