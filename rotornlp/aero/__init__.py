"""Aerodynamic stage: standard atmosphere, section loads -- thin airfoil (paper eqs. 12, 27),
smooth section data (sections.py) or C81 tables (c81.py) -- Peters–He finite-state inflow
in axial flow (paper eqs. 14-17), with an optional Prandtl finite-blade tip loss at the blade
(tip_loss.py).

Every function accepts floats/numpy and CasADi SX/MX through the same code path.
"""

from rotornlp.aero.airfoil import (
    angle_of_attack,
    compressible_lift_slope,
    section_loads,
    smooth_mach_cap,
)
from rotornlp.aero.atmosphere import FT, KT, Atmosphere, standard_atmosphere
from rotornlp.aero.c81 import C81Set, C81Table, read_c81, write_c81
from rotornlp.aero.inflow import (
    DEFAULT_RADIAL_STATES,
    InflowState,
    PetersHe,
    apparent_mass_coefficient,
    h_coefficient,
    influence_coefficient,
    shape_function,
)
from rotornlp.aero.sections import (
    SectionCoefficients,
    SectionSet,
    section_coefficients,
    section_data_loads,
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
    "C81Set",
    "C81Table",
    "read_c81",
    "write_c81",
    "SectionCoefficients",
    "SectionSet",
    "section_coefficients",
    "section_data_loads",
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
