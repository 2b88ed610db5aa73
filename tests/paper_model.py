"""problems/xv15.yaml as it was on main at 4f7215f (before issue 13): the thin airfoil, the box
built with the NACA 4-digit envelope, its fixed-mass calibration, no tip loss -- as --set
overrides, for tests
whose scenario (which mode is critical, how many rows a method needs) was written for it."""

MAIN_BOX_HEIGHT = [0.0940, 0.0721, 0.0616, 0.0557, 0.0498, 0.0439, 0.0397, 0.0355, 0.0314,
                   0.0273, 0.0233, 0.0192]
MAIN_WALLS = [0.00752, 0.00577, 0.00493, 0.00446, 0.00398, 0.00351, 0.00318, 0.00284, 0.00251,
              0.00218, 0.00186, 0.00154]
MAIN_DISTRIBUTED = [4.343, 3.969] + [3.731] * 10
MAIN_LUMPED = 24.31


def _list(values) -> str:
    return "[" + ", ".join(repr(v) for v in values) + "]"


MAIN_OVERRIDES = [
    f"section.box.height_m={_list(MAIN_BOX_HEIGHT)}",
    f"section.box.wall_thickness_horizontal_m={_list(MAIN_WALLS)}",
    f"section.box.wall_thickness_vertical_m={_list(MAIN_WALLS)}",
    f"section.fixed_mass.distributed_kg_m={_list(MAIN_DISTRIBUTED)}",
    "section.fixed_mass.lumped=[{r_R: 0.0875, mass_kg: 24.31, "
    "label: 'root fitting, cuff and retention'}]",
    "constraints.box_inside_airfoil.thickness_form=naca4",
    "inflow.tip_loss=none",
    "airfoil.model=thin_airfoil",
]


#: the paper's problem as posed on that problem file: its model (above) and its constraints --
#: Tsai-Wu at the root only, none of the design guards of issue 14, no structural damping in
#: the perturbation equations, stability a post-check (rotornlp reproduces the stored
#: results of the paper's studies with these)
PAPER_PROBLEM = MAIN_OVERRIDES + [
    "constraints.tsai_wu_elements=root",
    "constraints.elastic_twist_max_deg=null",
    "constraints.torsion_frequency_min_per_rev=null",
    "constraints.collective_075_range_deg=null",
    "constraints.stability.structural_damping.damping_ratio=0",
    "constraints.stability.enforce=false",
]

#: the same as command-line arguments (--set PATH=VALUE ...)
PAPER_SET = [arg for item in PAPER_PROBLEM for arg in ("--set", item)]
