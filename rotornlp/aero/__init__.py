"""Aerodynamic stage: standard atmosphere, thin-airfoil section loads (paper eqs. 12, 27) and
Peters–He finite-state inflow in axial flow (paper eqs. 14-17), with an optional Prandtl
finite-blade tip loss at the blade (rotornlp.aero.tip_loss).

Every function accepts floats/numpy and CasADi SX/MX through the same code path.
"""

from rotornlp.aero.airfoil import (
    angle_of_attack,
    compressible_lift_slope,
    section_loads,
    smooth_mach_cap,
)
from rotornlp.aero.atmosphere import FT, KT, Atmosphere, standard_atmosphere
from rotornlp.aero.inflow import (
    DEFAULT_RADIAL_STATES,
    InflowState,
    PetersHe,
    apparent_mass_coefficient,
    h_coefficient,
    influence_coefficient,
    shape_function,
)
from rotornlp.aero.tip_loss import TIP_LOSS_MODELS, blade_inflow, prandtl_factor

__all__ = [
    "FT",
    "KT",
    "Atmosphere",
    "standard_atmosphere",
    "angle_of_attack",
    "compressible_lift_slope",
    "section_loads",
    "smooth_mach_cap",
    "DEFAULT_RADIAL_STATES",
    "InflowState",
    "PetersHe",
    "apparent_mass_coefficient",
    "h_coefficient",
    "influence_coefficient",
    "shape_function",
    "TIP_LOSS_MODELS",
    "blade_inflow",
    "prandtl_factor",
]
