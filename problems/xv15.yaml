# XV-15 reference problem for rotornlp: aeroelastic tailoring of a composite tilt-rotor blade
# (Soykasap & Hodges, "Performance Enhancement of a Composite Tilt-Rotor Using Aeroelastic
# Tailoring"; in shared/paper/). Data come from shared/data/xv15.md, which names each source.
# yaml-language-server: $schema=../docs/problem.schema.json
# Reading this file:
#   DATA        a published value (source named on the block); never tuned to match an output.
#   ASSUMPTION  a choice of this project where the paper gives nothing; the reason is given.
#   CALIBRATION an assumption whose value was solved for to meet a published target.
#
# Units: SI unless a key says otherwise by its suffix, converted at load time:
#   *_deg -> rad, rpm -> rad/s, *_kt -> m/s, *_ft -> m, *_r_R -> m (times rotor.radius).
# Tables are {r_R: [...], <unit>: [...]}, interpolated linearly at the element midpoints.
# Per-element fields take one number (all elements) or a list of blade.elements numbers.
# Any value can be changed from the command line: --set conditions.hover.ct_sigma=0.10
#
# Element layout: the beam runs along the (preconed) reference line -- the quarter-chord pitch
# axis -- from the root cutout r = root_offset_r_R R to the tip r = R, in blade.elements equal
# elements; r is measured along the reference line from the centre of rotation (precone pivot
# at the centre). With 12 elements each is 0.07604 R = 0.2897 m long and the midpoints are at
# r/R = 0.1255, 0.2016, 0.2776, 0.3536, 0.4297, 0.5057, 0.5818, 0.6578, 0.7339, 0.8099,
# 0.8859, 0.9620 -- the per-element lists below are in that order.

name: xv15
description: >-
  XV-15 three-bladed gimballed tilt rotor with a composite box-beam blade (paper Table 1),
  hover C_T/sigma 0.13 at 565 rpm sea level and cruise C_T/sigma 0.046 at 458 rpm, 300 kt,
  25,000 ft; objective 0.5 F_M + 0.5 eta.

# DATA: paper Table 1 (Q, R, c, precone). root_offset_r_R: root cutout of the public XV-15
# models (xv15.md, chord law valid from r/R 0.0875). aero_span_r_R: the paper's productive
# span r/R 0.1-1.0 (xv15.md); aerodynamic loads act only there.
rotor:
  blades: 3
  radius: 3.81
  precone_deg: 2.5
  root_offset_r_R: 0.0875
  reference_chord: 0.356     # m, Table 1; solidity sigma = Q c/(pi R) = 0.0892
  aero_span_r_R: [0.1, 1.0]

blade:
  elements: 12               # DATA: paper, "12 finite elements"
  # DATA: public XV-15 CAMRAD II / XROTOR models (xv15.md): 14 in outboard of r/R 0.25,
  # growing linearly to 17 in at the root cutout (chord_in = -18.4615 r/R + 18.6154).
  chord:
    r_R: [0.0875, 0.25, 1.0]
    m:   [0.4318, 0.3556, 0.3556]
  # DATA: NACA 64-series thickness ratios at the published stations (xv15.md): 64-935, 64-528,
  # 64-118, 64-(1.5)12, 64-208; linear interpolation between stations.
  thickness_ratio:
    r_R: [0.09, 0.17, 0.51, 0.80, 1.00]
    t_c: [0.35, 0.28, 0.18, 0.12, 0.08]
  # DATA: built-in twist relative to 0.75R, NASA/TP-2004-212262 App. A (CAMRAD II TWISTA),
  # positive nose-up (xv15.md). About -33 deg over r/R 0.1-1.0, as the paper's Fig. 4.
  twist:
    r_R: [0.0,   0.1,   0.2,   0.3,   0.4,   0.5,  0.6,  0.7,  0.75, 0.8,   0.9,   1.0]
    deg: [34.43, 30.03, 24.28, 17.53, 11.38, 7.03, 3.83, 1.38, 0.0,  -1.37, -3.72, -5.82]

# DATA: paper Table 1 (c_d0, a_hover) and eq. 27 (a = a_incomp / sqrt(1 - M^2)): the
# thin_airfoil model; with section_data / c81 lift_slope still gives the momentum-theory
# starting guess and the c81 non-circulatory slope, and both feed the rigid-blade whirl-flutter
# check (rotornlp.stability.whirl), which stays on the thin-airfoil model.
# mach_cap is an ASSUMPTION: the local Mach number in eq. 27 is capped smoothly at 0.95 so the
# graph stays differentiable (the brief of the aero stage); the XV-15 helical tip Mach numbers
# are 0.66 (hover) and 0.77 (cruise), well below it. Every model uses the same cap.
# ASSUMPTION (issue 13): section_data is the default: with it the baseline hover F_M falls
# from 0.8946 (thin airfoil) to 0.856 and the cruise eta from 0.887 to 0.86 (no tip loss;
# results/airfoil_sections.md), toward the full-scale test's 0.787.
airfoil:
  # thin_airfoil: the paper's model (eq. 12, 27) with lift_slope and cd0 below;
  # section_data: smooth c_l, c_d, c_m of the five XV-15 sections (rotornlp.aero.sections,
  # coefficients below); c81: C81 tables (airfoil.c81.tables). The paper's studies:
  # --set airfoil.model=thin_airfoil.
  model: section_data
  lift_slope: 5.2            # per rad, incompressible
  cd0: 0.008
  compressibility: true
  mach_cap: 0.95
  # Section coefficients (rotornlp.aero.sections.SectionCoefficients; angles in deg, slopes
  # per rad). Sources per block; the stations and t/c are DATA (blade.thickness_ratio).
  section_data:
    # BEGIN tools/fit_airfoils.py (regenerate: python tools/fit_airfoils.py; do not edit by hand)
    defaults:   # ASSUMPTION (tools/fit_airfoils.py docstring: Mach trend of
                # c_l,max, Korn kappa 0.87, flat-plate post-stall, stall blend)
      cl_max_mach_half: 0.55
      cl_max_high_mach_ratio: 0.4
      cd_separation: 0.1
      cd90: 2
      cm_separated: 0.5
      korn_kappa: 0.87
      separation_angle_deg: 30
      separation_width_deg: 3
    sections:
      # 64-935: ASSUMPTION: extrapolated from 64-118 by 64-series trends
      "64-935":
        r_R: 0.09
        t_c: 0.35
        lift_slope: 6.5836
        alpha0_deg: -6.6608
        cl_max: 1.2965
        cl_min: -0.8000
        cd_min: 0.01878
        alpha_cd_min_deg: -6.5807
        cd_alpha2: 0.09995
        cm0: -0.1883
      # 64-528: ASSUMPTION: extrapolated from 64-118 by 64-series trends
      "64-528":
        r_R: 0.17
        t_c: 0.28
        lift_slope: 6.5836
        alpha0_deg: -3.7004
        cl_max: 1.4025
        cl_min: -0.9005
        cd_min: 0.01393
        alpha_cd_min_deg: -3.6204
        cd_alpha2: 0.09995
        cm0: -0.1046
      # 64-118: ASSUMPTION: NeuralFoil xlarge fit (a section tool standing in for test data), Re 2.8e+06, transition 5 % c; c_l,max DATA Abbott & von Doenhoff
      "64-118":
        r_R: 0.51
        t_c: 0.18
        lift_slope: 6.5836
        alpha0_deg: -0.7116
        cl_max: 1.5573
        cl_min: -1.4555
        cd_min: 0.01028
        alpha_cd_min_deg: -0.6315
        cd_alpha2: 0.09995
        cm0: -0.0212
      # 64-(1.5)12: ASSUMPTION: NeuralFoil xlarge fit (a section tool standing in for test data), Re 4.39e+06, transition 5 % c; c_l,max DATA Abbott & von Doenhoff
      "64-(1.5)12":
        r_R: 0.8
        t_c: 0.12
        lift_slope: 6.5438
        alpha0_deg: -1.1182
        cl_max: 1.5572
        cl_min: -1.4048
        cd_min: 0.00817
        alpha_cd_min_deg: -0.7225
        cd_alpha2: 0.10258
        cm0: -0.0312
      # 64-208: ASSUMPTION: NeuralFoil xlarge fit (a section tool standing in for test data), Re 5.49e+06, transition 5 % c; c_l,max DATA Abbott & von Doenhoff
      "64-208":
        r_R: 1
        t_c: 0.08
        lift_slope: 6.4256
        alpha0_deg: -1.5265
        cl_max: 1.0506
        cl_min: -0.8503
        cd_min: 0.00715
        alpha_cd_min_deg: -0.4724
        cd_alpha2: 0.15980
        cm0: -0.0416
    # END tools/fit_airfoils.py
  # C81 tables (airfoil.model: c81), one per section, blended by t/c; paths relative to this
  # file. These are written from the section data above by tools/write_c81.py (the example of
  # the format and its test): bring your own tables here.
  c81:
    tables:
      - {t_c: 0.35, file: airfoils/xv15_64-935.c81}
      - {t_c: 0.28, file: airfoils/xv15_64-528.c81}
      - {t_c: 0.18, file: airfoils/xv15_64-118.c81}
      - {t_c: 0.12, file: airfoils/xv15_64-1.512.c81}
      - {t_c: 0.08, file: airfoils/xv15_64-208.c81}

# DATA: AS4/3501-6 moduli, Poisson ratios and density from the paper (Pa, kg/m^3).
# strength: the paper gives none; these are the World-Wide Failure Exercise lamina strengths
# for AS4/3501-6 (Soden, Hinton & Kaddour, Compos. Sci. Technol. 58, 1998), whose moduli differ
# slightly from the paper's -- ASSUMPTION: the paper's moduli with these strengths (Pa; Xc, Yc
# are magnitudes).
material:
  name: AS4/3501-6
  E1: 1.42e+11
  E2: 9.8e+9
  E3: 9.8e+9
  G12: 6.0e+9
  G13: 6.0e+9
  G23: 4.83e+9
  nu12: 0.42
  nu13: 0.42
  nu23: 0.5
  density: 1603.0
  strength: {Xt: 1.95e+9, Xc: 1.48e+9, Yt: 4.8e+7, Yc: 2.0e+8, S: 7.9e+7}

section:
  model: thin_wall           # closed-form thin-walled box (Berdichevsky, Armanios & Badir)
  pretwist_in_section: false # the paper's thin-wall results neglect pretwist in the section
  # DATA: the paper's baseline is a circumferentially uniform (CUS) layup with a 5 deg ply angle
  # over the whole box. plies_per_wall: ASSUMPTION (one ply angle through the thickness, so the
  # ply count does not change the thin-wall stiffness; it only sets the ply thickness used in
  # stress recovery).
  # Other layup families (rotornlp.section.thinwall.LayupRule; paper "Bending-Twist Coupled Box
  # Beam", "Other Couplings"): cas_flap, cas_lag (one angle); ext_flap, ext_lag (two angles,
  # balanced walls: plies_per_wall even, 4 for symmetric walls), ext_twist_bending (two),
  # fully_coupled (four: top, bottom, leading, trailing); explicit (walls_deg, fixed lists).
  # ply_angle_deg: one number for every design angle or a list of the family's angles;
  # vary: none | element (one set per element) | ply (one angle per ply position). E.g.
  #   --set section.layup.family=ext_flap --set section.layup.plies_per_wall=4
  #   --set "section.layup.ply_angle_deg=[-5, 5]"
  layup: {family: cus, ply_angle_deg: 5.0, plies_per_wall: 1}
  # ASSUMPTION (baseline box; the paper's is in the thesis, not the paper). Outer dimensions.
  # Rule used to construct it, element by element:
  #   width  W = 0.30 c, centred on the quarter chord (center_x2 = 0): faces at 0.10c and 0.40c,
  #          the usual spar region, and the shear centre on the pitch axis;
  #   height H = 95% of the largest height that keeps both front corners 2 mm (the skin
  #          allowance, constraints.box_inside_airfoil.clearance_m) inside the envelope
  #          (constraints.box_inside_airfoil.thickness_form: the NACA 64-series thickness form
  #          at the local t/c, rotornlp.section.geometry), floored to 0.1 mm;
  #   walls  t_h = t_v = 0.08 H (rounded to 0.01 mm): thin-wall ratios t_h/H = 0.08 and
  #          t_v/W <= 0.07, inside the paper's 0.1.
  # The numbers below are generated by `python results/make_baseline_box.py --write`
  # (geometry.baseline_box; margins and masses in results/baseline_box.md). The earlier box,
  # built by the same rule with the NACA 4-digit envelope (thicker than the 64-series at the
  # front face, 0.10c), pierced the 64-series skin allowance at every element.
  box:
    width_m: [0.1242, 0.1135, 0.1067, 0.1067, 0.1067, 0.1067, 0.1067, 0.1067, 0.1067, 0.1067, 0.1067, 0.1067]
    height_m: [0.0767, 0.0586, 0.0500, 0.0451, 0.0403, 0.0355, 0.0320, 0.0286, 0.0252, 0.0218, 0.0184, 0.0151]
    wall_thickness_horizontal_m: [0.00614, 0.00469, 0.00400, 0.00361, 0.00322, 0.00284, 0.00256, 0.00229, 0.00202, 0.00174, 0.00147, 0.00121]
    wall_thickness_vertical_m: [0.00614, 0.00469, 0.00400, 0.00361, 0.00322, 0.00284, 0.00256, 0.00229, 0.00202, 0.00174, 0.00147, 0.00121]
    center_x2_m: 0.0         # box centre offset from the quarter chord, + toward the LE
  # ASSUMPTION: baseline non-structural (tuning) mass at the quarter chord, a design variable.
  # 1 kg/m uniform (3.48 kg) gives the optimizer mass to redistribute while the mass
  # constraint is active.
  nonstructural_mass_kg_m: 1.0
  # The rest of the blade (skin, foam core, trailing edge, erosion strip, balance weights and
  # the root fitting / cuff / retention): fixed, not designed.
  fixed_mass:
    # CALIBRATION: skin-like distribution proportional to the airfoil perimeter (2.04 c) with
    # one areal density (a fibreglass skin, foam core and erosion strip of a
    # metal-blade-equivalent weight), solved together with the lumped root mass below so that
    # the baseline blade meets paper Table 1: mass 47.48 kg and autorotational inertia
    # 109.89 kg m^2 (per blade, about the shaft). Both limits are then active at the baseline.
    # Solved and written by results/make_baseline_box.py (5.488 kg/m^2 with the 64-series box;
    # the same procedure on the earlier 4-digit box gives its 5.143 kg/m^2 and 24.31 kg).
    distributed_kg_m: [4.63460, 4.23539, 3.98111, 3.98111, 3.98111, 3.98111, 3.98111, 3.98111, 3.98111, 3.98111, 3.98111, 3.98111]
    # ASSUMPTION: mass-balanced sections, the fixed mass centroid on the quarter chord (rotor
    # blades are balanced near 0.25c with leading-edge weights to keep the centre of gravity
    # on the aerodynamic centre).
    x2_m: 0.0
    # ASSUMPTION: radii of gyration of the fixed mass about its own centroid: chordwise
    # 0.25 c (typical of balanced blade sections), thickness-wise 0.30 t (skin and core spread
    # over the thickness t). They set the section mass moments i33 = m k_x2^2, i22 = m k_x3^2.
    radius_of_gyration_x2_m: [0.1035, 0.0946, 0.0889, 0.0889, 0.0889, 0.0889, 0.0889, 0.0889, 0.0889, 0.0889, 0.0889, 0.0889]
    radius_of_gyration_x3_m: [0.0396, 0.0307, 0.0265, 0.0241, 0.0217, 0.0193, 0.0176, 0.0159, 0.0143, 0.0126, 0.0110, 0.0093]
    # CALIBRATION: root fitting, cuff and retention lumped at the root cutout. 109.89/47.48
    # is a radius of gyration of only 0.40 R, so much of the mass must sit inboard. At the
    # cantilever root it adds to mass and inertia but loads no element of the beam.
    lumped:
      - {r_R: 0.0875, mass_kg: 24.9586, label: "root fitting, cuff and retention"}

# DATA: paper, "Optimization Results" section. trim ct_sigma: the collective of each condition
# is an unknown closed by the thrust target (paper eq. 26). metric: figure of merit in hover,
# axial efficiency T V / P in cruise.
# trim: thrust holds the THRUST (N) instead of C_T/sigma when the rotor speed changes (the
# aircraft weight in hover, its drag in cruise): thrust_N, or by default the thrust that
# ct_sigma gives at the condition's rpm (hover 32,929 N, cruise 3,431 N). At a fixed rpm both
# trims are the same equations; they differ only when the rotor speed is a design variable
# (design.rotor_speed) or the rpm is changed with the thrust given.
conditions:
  hover:  {ct_sigma: 0.13,  rpm: 565, airspeed_kt: 0,   altitude_ft: 0,     trim: ct_sigma, metric: figure_of_merit}
  cruise: {ct_sigma: 0.046, rpm: 458, airspeed_kt: 300, altitude_ft: 25000, trim: ct_sigma, metric: axial_efficiency}

# ASSUMPTION: 16 axisymmetric (m = 0) Peters-He radial states per condition (the paper does not
# say how many it used). Chosen by convergence on this blade (6 Gauss points per element for
# the loads, rotornlp.model): baseline F_M 0.8935 / 0.8944 / 0.8946 / 0.8945 with 8 / 12 / 16 /
# 20 states. With fewer than ~16 states the twist optimization exploits the coarse inflow: a
# saw-tooth twist whose element-scale loading the inflow cannot see (results/paper_comparison.md).
# ASSUMPTION: Prandtl's finite-blade tip loss on top of Peters-He (rotornlp.aero.tip_loss: the
# blade sees lambda_disk / F). Peters-He is an actuator disk (infinitely many blades); the XV-15
# has three. The paper states no tip loss (its model is `tip_loss: none`, which reproduces the
# paper's stated section model). Effect on the baseline and the check against an independent
# BEM with swirl and tip loss: results/tip_loss_bem.md (python results/make_tip_loss_bem.py).
inflow: {radial_states: 16, tip_loss: prandtl}

# DATA: K1 = K2 = 0.5 (paper).
objective:
  weights: {hover: 0.5, cruise: 0.5}

constraints:
  blade_mass_max_kg: 47.48                 # DATA: m_ref, paper Table 1
  autorotational_inertia_min_kg_m2: 109.89 # DATA: I_A,ref, paper Table 1 (per blade)
  thin_wall_ratio_max: 0.1                 # DATA: paper ("less than 10%"); t_h/H and t_v/W
  # DATA (the constraint) + ASSUMPTION (the 2 mm clearance for skin and adhesive).
  box_inside_airfoil: {enforce: true, clearance_m: 0.002, thickness_form: naca64}
  # ASSUMPTION: stall limits on the angle of attack at 0.75R (the paper imposes them but gives
  # no values). NACA 64-(1.5)12 at 0.75R: hover local Mach ~0.50 gives c_l,max ~1.1-1.2 and a
  # compressible lift slope 5.2/sqrt(1-0.25) = 6.0/rad, stall near 11 deg -> 10 deg limit;
  # cruise local (helical) Mach ~0.67 gives c_l,max ~0.8 and slope 7.0/rad, stall near 6.5 deg
  # -> 6 deg limit. The baseline needs ~7.5 deg (hover, mean c_l = 6 C_T/sigma = 0.78) and
  # ~2.5 deg (cruise, c_l ~0.28), so neither limit is active at the start.
  alpha_075_max_deg: {hover: 10.0, cruise: 6.0}
  # Option (off here): the same per-condition limits at EVERY aerodynamic station (the 72 Gauss
  # points of the loads; rotornlp.nlp block alpha_span_<condition>, reported at its worst
  # station), e.g. --set constraints.alpha_max_deg.hover=10
  # --set constraints.alpha_max_deg.cruise=6.
  # Off by default because the paper's fixed-twist studies cannot meet it: the baseline twist
  # puts the inboard hover sections far above 10 deg, so a ply-only study with it is
  # infeasible. For studies with the twist free it is the physically meaningful limit (without
  # it the 73-variable optimum runs inboard sections far beyond stall):
  # results/alpha_span.md (python results/make_alpha_span.py).
  # alpha_max_deg: {hover: 10.0, cruise: 6.0}
  tsai_wu_max: 1.0                         # DATA: the paper's limit, Tsai-Wu index <= 1
  # ASSUMPTION (issue 14): strength everywhere -- every element, every ply and contour point
  # (corners and mid-wall of the four walls), every condition, from the converged beam's
  # stress resultants. The paper checks the root only: tsai_wu_elements: root reproduces it.
  tsai_wu_elements: all
  # Design guards (rotornlp.guards; issue 14: without them the 73-variable optimum was a
  # blade with a torsional hinge in element 1, -137 deg of elastic twist, collective 153 deg).
  # ASSUMPTION: |elastic twist| <= 15 deg at every node in every condition: five times the
  # baseline's tip value (2.8 deg hover) and half the built-in twist range (~33 deg); beyond
  # it the blade's shape in flight is set by the loads rather than by its manufacture.
  elastic_twist_max_deg: 15.0
  # ASSUMPTION: first collective torsion frequency >= 2.5/rev in every condition, by the
  # Rayleigh static-deflection estimate of rotornlp.guards (baseline box of this file: 2.69/rev
  # hover, 3.09/rev cruise; the collapsed design: 1.03/rev). Midway between the 2/rev and
  # 3/rev airloads, it forbids a torsional hinge; the eigenvalue frequencies are reported by
  # the stability post-check (frequency_placement below). (3.0/rev, chosen on the earlier
  # 4-digit-envelope box where the baseline estimate was 3.61/rev, makes this baseline and
  # every ply-only study infeasible.)
  torsion_frequency_min_per_rev: 2.5
  # ASSUMPTION: collective pitch at 0.75R within the range a pitch-change system sets,
  # -10 .. 65 deg (baseline 9.0 deg hover, 48.2 deg cruise at 300 kt): no wrap-around.
  collective_075_range_deg: [-10.0, 65.0]
  # DATA: the paper's optimization has stability among its constraints. Every optimum of the
  # command line is post-checked (eigenvalues of the converged SAND Jacobians, whirl flutter;
  # status unstable, exit 3, if it fails); enforce: true re-solves an unstable one with the
  # linearized eigenvalue constraints (rotornlp.stability.constraint) until it is a certified
  # optimum of the stability-constrained problem, or says not_converged (exit 4). Those work
  # at fixed rotor speeds: with design.rotor_speed.free the optimum is post-checked at its
  # rotor speed instead (a warning says so). enforce: false is the paper's post-check only.
  stability:
    enforce: true
    # Structural damping of the perturbation equations (rotornlp.beam.model: Kelvin-Voigt,
    # stiffness-proportional, [F; M] = S (strain + mu strain_rate), mu = 2 zeta / (2 pi f_ref)).
    # ASSUMPTION: zeta = 1 % critical at f_ref = 9.417 Hz (1/rev of the 565-rpm hover): a mode
    # whose stiffness is elastic gets zeta = 1 % x f / f_ref (the lag modes at 1.2-1.3/rev about
    # 1.2 % on their elastic part, centrifugal stiffness undamped); the order of the 0.5-2 %
    # critical usually assumed for composite blade structure in rotor stability analyses (e.g.
    # Johnson, Rotorcraft Aeromechanics, Cambridge 2013); not a measurement of this blade. The
    # paper's model has none: damping_ratio: 0 reproduces it (the post-check reports the real
    # parts with and without this damping).
    structural_damping: {damping_ratio: 0.01, reference_frequency_hz: 9.417}
  # Frequency placement (the paper's open problem: "frequencies near integer multiples of the
  # rotor speed"). ASSUMPTION: margin 0.1/rev, the first cantilever (collective) flap, lag and
  # torsion modes in both conditions; reported in the stability post-check, enforced (with
  # stability, by rotornlp.stability.constraint) only with enforce: true.
  frequency_placement:
    enforce: false
    margin_per_rev: 0.1
    modes: [flap 1, lag 1, torsion 1]     # [collective|cyclic] <flap|lag|torsion|axial> <k>
    # conditions: [hover, cruise]         # default: every condition of the problem
  # DATA: maximum steady-state torque of the XV-15 rotor shaft, 130,000 lb-in = 14,688 N m
  # (paper, rotor-speed study). One number: every condition (or {hover: .., cruise: ..}).
  # Rotor torque Q_r = -Q M_hub.a3, the torque the rotor absorbs (rotornlp.rotor); baseline
  # 10,680 N m in hover and 12,449 N m in cruise, so inactive at the nominal speeds.
  shaft_torque_max_N_m: 14688
  # ASSUMPTION: helical tip Mach limits sqrt((Omega R)^2 + V^2)/a, from drag divergence of the
  # NACA 64-208 tip section (t/c 0.08). Korn's relation M_dd = 0.87 - t/c - c_l/10 (kappa 0.87,
  # conventional section; 64-series sections reach ~0.02 more) gives ~0.76-0.77 at the hover
  # tip c_l ~0.4 -> 0.75 hover limit (650 rpm); in cruise the tip c_l ~0.1-0.2 and the
  # sections inboard see a lower Mach, so the tip may run at the onset of divergence ->
  # 0.80 cruise limit (486 rpm at 300 kt, 25,000 ft). Nominal: 0.662 hover, 0.772 cruise.
  # With a fixed rotor speed these rows are constants, checked once at the start.
  tip_mach_max: {hover: 0.75, cruise: 0.80}

design:
  # ply | ply_twist | all (73 variables with 12 elements, the paper's full study) | custom
  # (then give design.free: {ply_angle: true, twist: false, ...}).
  study: all
  # ASSUMPTION: side constraints ("to ensure a meaningful design", paper). Twist in absolute
  # degrees relative to 0.75R (baseline +28.6 .. -5.0 deg at the midpoints); wall thickness
  # from 4 plies of 0.127 mm to 12 mm; box dimensions wide, the geometric constraints bind.
  bounds:
    ply_angle_deg: [-45.0, 45.0]
    twist_deg: [-25.0, 45.0]
    box_width_m: [0.02, 0.20]
    box_height_m: [0.005, 0.15]
    wall_thickness_horizontal_m: [0.0005, 0.012]
    wall_thickness_vertical_m: [0.0005, 0.012]
    nonstructural_mass_kg_m: [0.0, 10.0]
  # Rotor speed of each condition as an NLP variable (paper, rotor-speed study); works with
  # any study. free: a list of condition names (default none: the rpm of each condition is
  # fixed). bounds_rpm: [lower, upper] per free condition (required for it; lower == upper
  # pins it). ASSUMPTION: -12% / +15% about the nominal hover 565 rpm (the upper bound from
  # the centrifugal load path, CF ~ Omega^2 +32%) and -24% / +9% about the cruise 458 rpm (the
  # paper's optima 617.5 and 394.5-414.6 rpm are inside); the tip Mach limits above and the
  # shaft torque limit are the physical limits. Example: --set design.rotor_speed.free=[hover]
  rotor_speed:
    free: []
    bounds_rpm: {hover: [500, 650], cruise: [350, 500]}

# Whirl flutter of the rotor on the XV-15 wing/pylon, airplane mode (rotornlp.stability.whirl:
# rigid-blade gimballed rotor with the design's twist and polar inertia on three wing modes).
# Sources as in shared/data/xv15.md, "Whirl flutter: wing, pylon and hub".
whirl_flutter:
  requirement_kt: 360        # DATA: paper and NASA TM X-62407: 1.2 V_dive at sea level
  altitude_m: 0.0            # DATA: the requirement is at sea level (ICAO atmosphere)
  # ASSUMPTION (a setting): the post-check also runs the elastic-blade whirl model
  # (rotornlp.stability.whirl_elastic, ~2-3 min); false keeps the paper's rigid-blade check only.
  elastic_blades: false
  # ASSUMPTION (a setting): with constraints.stability.enforce, true makes the elastic-blade
  # modes at the sweep's airspeeds up to requirement_kt (min, min + step, ..., requirement)
  # linearized rows of the sequential stability constraint (rotornlp.stability.
  # whirl_constraint; implies elastic_blades). Off in the main job: its optimum keeps the
  # requirement without it (results/whirl_elastic.md), and the rows cost 14 trims and
  # eigen-analyses per re-solve; results/whirl_constraint.md uses it.
  elastic_constraint: false
  # ASSUMPTION: the sweep that finds the lowest flutter speed (bisection to the tolerance);
  # the maximum 600 kt is 1.67 x the requirement.
  airspeed_sweep_kt: {min: 100, max: 600, step: 20, tolerance: 0.5}
  rotor:
    rpm: 458                 # DATA: airplane-mode rotor speed (NASA TM X-62407)
    mass_kg: 253.55813483    # DATA: 1,118 lb for both rotors (CAMRAD II XV-15 model, Acree,
                             # Peyran & Johnson, NASA/TP-2004-212262): 559 lb per side
    delta3_deg: -15.0        # DATA: NASA TM X-62407
    gimbal_frequency_per_rev: 1.02  # DATA: Kim, Shin & Kim (J. Mech. Sci. Tech. 23, 2009),
                             # from Johnson, NASA TN D-7677 (rotating-frame gimbal flap)
  # DATA: CAMRAD II XV-15 model (NASA/TP-2004-212262; 1999 AHS Forum), as transcribed in
  # public code: nacelles 3,166 lb for both sides (1,583 lb per side), rigid, 91.9 in long,
  # centred 1.35 in aft of the wing elastic axis; hub 47.3 in ahead of the elastic axis.
  pylon:
    nacelle_mass_kg: 718.03672171
    nacelle_length_m: 2.33426
    nacelle_cg_aft_of_ea_m: 0.03429
    hub_ahead_of_ea_m: 1.20142
  wing:
    semispan_m: 4.902708     # DATA: rotor centreline span 32.17 ft (same source), half
    # DATA: symmetric wing modes at 458 rpm (same source): beam 3.3 Hz, chord 6.3 Hz,
    # torsion 8.3 Hz -- the uncoupled non-spinning frequencies with the rotor mass (the
    # stiffness is set to give them). ASSUMPTION: tip-mass mode shapes at the hub (the wing's
    # own mass and distributed shapes are not in the data): beam = hub heave (+Z), chord =
    # hub fore-aft (+X) with the cantilever tip slope 3/(2 L) yawing the shaft (L = semispan),
    # torsion = shaft pitch about +Y (the hub hub_ahead_of_ea_m ahead of the pivot);
    # generalized masses of the rigid nacelle, m_n |T|^2 + I_n |R|^2 (no generalized_mass
    # key). ASSUMPTION: 1 % critical viscous damping in every mode (not in the sources).
    modes:
      beam:    {frequency_hz: 3.3, damping_ratio: 0.01, hub_translation: [0, 0, 1]}
      chord:   {frequency_hz: 6.3, damping_ratio: 0.01, hub_translation: [1, 0, 0],
                shaft_rotation_per_semispan: [0, 0, -1.5]}
      torsion: {frequency_hz: 8.3, damping_ratio: 0.01, shaft_rotation: [0, 1, 0]}

solver:
  ipopt: {tol: 1.0e-10, max_iter: 500, linear_solver: mumps, print_level: 0}
  analysis: {tol: 1.0e-10, max_iter: 50}
