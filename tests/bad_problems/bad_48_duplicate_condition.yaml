# BAD PROBLEM: a condition given twice under conditions. Expected error: <file> (duplicate key 'hover')
# Valid control problem: every bad_*.yaml is this file with one defect.
name: base
rotor:
  blades: 3
  radius: 3.81
  precone_deg: 2.5
  root_offset_r_R: 0.0875
  reference_chord: 0.356
  aero_span_r_R: [0.1, 1.0]
blade:
  elements: 12
  chord:
    r_R: [0.0875, 0.25, 1.0]
    m: [0.4318, 0.3556, 0.3556]
  thickness_ratio:
    r_R: [0.09, 0.17, 0.51, 0.8, 1.0]
    t_c: [0.35, 0.28, 0.18, 0.12, 0.08]
  twist:
    r_R: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.75, 0.8, 0.9, 1.0]
    deg: [34.43, 30.03, 24.28, 17.53, 11.38, 7.03, 3.83, 1.38, 0.0, -1.37, -3.72, -5.82]
airfoil: {lift_slope: 5.2, cd0: 0.008, compressibility: true, mach_cap: 0.95}
material:
  E1: 142000000000.0
  E2: 9800000000.0
  E3: 9800000000.0
  G12: 6000000000.0
  G13: 6000000000.0
  G23: 4830000000.0
  nu12: 0.42
  nu13: 0.42
  nu23: 0.5
  density: 1603.0
  strength: {Xt: 1950000000.0, Xc: 1480000000.0, Yt: 48000000.0, Yc: 200000000.0, S: 79000000.0}
section:
  model: thin_wall
  layup: {family: cus, ply_angle_deg: 5.0, plies_per_wall: 1}
  box: {width_m: 0.1, height_m: 0.018, wall_thickness_horizontal_m: 0.0015, wall_thickness_vertical_m: 0.0015,
    center_x2_m: 0.0}
  nonstructural_mass_kg_m: 1.0
  fixed_mass:
    distributed_kg_m: 3.7
    x2_m: 0.0
    radius_of_gyration_x2_m: 0.09
    radius_of_gyration_x3_m: 0.015
    lumped:
    - {r_R: 0.0875, mass_kg: 24.0}
conditions:
  hover: {ct_sigma: 0.13, rpm: 565, airspeed_kt: 0, altitude_ft: 0, trim: ct_sigma}
  hover: {ct_sigma: 0.10, rpm: 565, airspeed_kt: 0, altitude_ft: 0, trim: ct_sigma}
  cruise: {ct_sigma: 0.046, rpm: 458, airspeed_kt: 300, altitude_ft: 25000, trim: ct_sigma}
inflow: {radial_states: 6}
objective:
  weights: {hover: 0.5, cruise: 0.5}
constraints:
  blade_mass_max_kg: 47.48
  autorotational_inertia_min_kg_m2: 109.89
  thin_wall_ratio_max: 0.1
  box_inside_airfoil: {enforce: true, clearance_m: 0.002}
  alpha_075_max_deg: {hover: 10.0, cruise: 6.0}
  tsai_wu_max: 1.0
  stability: {enforce: false}
design:
  study: all
  bounds:
    ply_angle_deg: [-45.0, 45.0]
    twist_deg: [-25.0, 45.0]
    box_width_m: [0.02, 0.2]
    box_height_m: [0.005, 0.15]
    wall_thickness_horizontal_m: [0.0005, 0.012]
    wall_thickness_vertical_m: [0.0005, 0.012]
    nonstructural_mass_kg_m: [0.0, 10.0]
solver:
  ipopt: {tol: 1.0e-10, max_iter: 500, linear_solver: mumps, print_level: 0}
  analysis: {tol: 1.0e-10, max_iter: 50}
