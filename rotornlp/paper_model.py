"""The paper's model and problem as posed, one setting away from the shipped default.

problems/xv15.yaml carries the new default (section-data airfoils with stall and drag rise,
Prandtl tip loss, the NACA 64-series box envelope, Tsai-Wu at every element, the design
guards, structural damping, stability imposed). The paper's studies stay reproducible with
these overrides of that file, which restore it as it was on main at 4f7215f (before issue 13):

* ``MODEL_OVERRIDES``: the paper's section model and blade -- the thin airfoil (paper eq. 12
  and 27, c_d0 0.008), no tip loss, the baseline box built with the NACA 4-digit envelope
  and that box's fixed-mass calibration to Table 1 (the numbers below are that file's);
* ``PROBLEM_OVERRIDES``: the same and the paper's constraints as posed -- Tsai-Wu at the
  root element only, none of the design guards of issue 14, no structural damping in the
  perturbation equations, stability a post-check.

Command line: ``python -m rotornlp.solve problems/xv15.yaml --paper-model`` (= every entry of
PROBLEM_OVERRIDES as ``--set``, before the user's own ``--set``); Python:
``rotornlp.load("problems/xv15.yaml", PROBLEM_OVERRIDES)``. tests/ check that the baseline
analysis with MODEL_OVERRIDES reproduces the stored pre-issue-13 baseline to 1e-8.
"""

from __future__ import annotations

#: box height (m) of the 12 elements, root to tip (the 4-digit-envelope baseline box)
BOX_HEIGHT_M = [0.0940, 0.0721, 0.0616, 0.0557, 0.0498, 0.0439, 0.0397, 0.0355, 0.0314,
                0.0273, 0.0233, 0.0192]
#: wall thickness (m), horizontal and vertical walls alike
WALL_THICKNESS_M = [0.00752, 0.00577, 0.00493, 0.00446, 0.00398, 0.00351, 0.00318, 0.00284,
                    0.00251, 0.00218, 0.00186, 0.00154]
#: distributed fixed (non-structural) mass per element (kg/m): that box's calibration
DISTRIBUTED_MASS_KG_M = [4.343, 3.969] + [3.731] * 10
#: lumped root mass (kg) at r/R 0.0875: that box's calibration
LUMPED_ROOT_MASS_KG = 24.31


def _list(values) -> str:
    return "[" + ", ".join(repr(v) for v in values) + "]"


MODEL_OVERRIDES = [
    f"section.box.height_m={_list(BOX_HEIGHT_M)}",
    f"section.box.wall_thickness_horizontal_m={_list(WALL_THICKNESS_M)}",
    f"section.box.wall_thickness_vertical_m={_list(WALL_THICKNESS_M)}",
    f"section.fixed_mass.distributed_kg_m={_list(DISTRIBUTED_MASS_KG_M)}",
    f"section.fixed_mass.lumped=[{{r_R: 0.0875, mass_kg: {LUMPED_ROOT_MASS_KG!r}, "
    "label: 'root fitting, cuff and retention'}]",
    "constraints.box_inside_airfoil.thickness_form=naca4",
    "inflow.tip_loss=none",
    "airfoil.model=thin_airfoil",
]

PROBLEM_OVERRIDES = MODEL_OVERRIDES + [
    "constraints.tsai_wu_elements=root",
    "constraints.elastic_twist_max_deg=null",
    "constraints.torsion_frequency_min_per_rev=null",
    "constraints.collective_075_range_deg=null",
    "constraints.stability.structural_damping.damping_ratio=0",
    "constraints.stability.enforce=false",
]
