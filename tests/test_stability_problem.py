"""The problem-file blocks of issue 6: whirl_flutter (the wing/pylon data of
rotornlp.stability.whirl) and constraints.frequency_placement, parsed and validated by
rotornlp.problem.

References:
* the whirl_flutter block of problems/xv15.yaml against the constants the whirl model used
  before they moved into the problem file (rotornlp/stability/whirl.py XV15_WHIRL_DATA, commit
  6be2eed, written out below in the units of the sources: lb, in, ft) and the tip-mass formulas
  of that version (xv15_support_modes), evaluated here by hand: the same support modes to
  round-off, hence the same whirl model (baseline flutter speed 426.7 kt, results/stability.md);
* bad input: one ProblemError naming the dotted path of the defect.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from rotornlp.errors import ProblemError
from rotornlp.problem import load_problem, read_document
from rotornlp.stability.whirl import support_modes

PROBLEM = "problems/xv15.yaml"
LB, INCH, FT = 0.45359237, 0.0254, 0.3048
FORMER = {  # rotornlp/stability/whirl.py XV15_WHIRL_DATA at commit 6be2eed
    "wing_beam_hz": 3.3, "wing_chord_hz": 6.3, "wing_torsion_hz": 8.3,
    "nacelle_mass_kg": 3166 * LB / 2, "nacelle_length_m": 91.9 * INCH,
    "nacelle_cg_aft_of_ea_m": 1.35 * INCH, "rotor_mass_kg": 1118 * LB / 2,
    "hub_ahead_of_ea_m": 47.3 * INCH, "semispan_m": 32.17 * FT / 2,
    "delta3_deg": -15.0, "gimbal_frequency_per_rev": 1.02, "rpm": 458.0,
    "structural_damping_ratio": 0.01, "requirement_kt": 360.0,
}


def former_support_modes(rotor_disk_inertia):
    """xv15_support_modes of commit 6be2eed: (name, T, R, m_support, K, C) of the beam,
    chord and torsion tip-mass modes."""
    d = FORMER
    m_n, m_r, h = d["nacelle_mass_kg"], d["rotor_mass_kg"], d["hub_ahead_of_ea_m"]
    slope = 1.5 / d["semispan_m"]
    i_n = m_n * (d["nacelle_length_m"] ** 2 / 12 + d["nacelle_cg_aft_of_ea_m"] ** 2)
    specs = [((0, 0, 1), (0, 0, 0), m_n, m_r, d["wing_beam_hz"]),
             ((1, 0, 0), (0, 0, -slope), m_n + i_n * slope**2,
              m_r + (m_r * h**2 + rotor_disk_inertia) * slope**2, d["wing_chord_hz"]),
             ((0, 0, 0), (0, 1, 0), i_n, m_r * h**2 + rotor_disk_inertia, d["wing_torsion_hz"])]
    out = []
    for trans, rot, m_s, m_rot, f in specs:
        w = 2 * np.pi * f
        out.append((trans, rot, m_s, (m_s + m_rot) * w**2,
                    2 * d["structural_damping_ratio"] * (m_s + m_rot) * w))
    return out


def test_whirl_block_reproduces_the_former_constants():
    """Every number of the whirl model from the yaml block equals the former constants
    (1e-12 relative: the yaml writes the unit conversions to 11 significant digits, e.g.
    718.03672171 kg = 3166 lb / 2 exactly); the support modes (translation, rotation,
    generalized mass, stiffness, damping) to 1e-12 for a disk inertia of 330 kg m^2 (about
    the XV-15 baseline's, J/2 = 3 I_A/2 with I_A = 110 kg m^2)."""
    wf = load_problem(PROBLEM).whirl_flutter
    d = FORMER
    assert wf.requirement_kt == d["requirement_kt"] and wf.altitude == 0.0
    assert (wf.sweep_min_kt, wf.sweep_max_kt, wf.sweep_step_kt, wf.sweep_tolerance_kt) == \
        (100.0, max(600.0, 1.5 * d["requirement_kt"]), 20.0, 0.5)  # the former sweep
    assert wf.rpm == d["rpm"] and wf.gimbal_frequency_per_rev == d["gimbal_frequency_per_rev"]
    assert wf.delta3 == pytest.approx(np.radians(d["delta3_deg"]), rel=1e-15)
    for key, value in (("rotor_mass", d["rotor_mass_kg"]), ("nacelle_mass", d["nacelle_mass_kg"]),
                       ("nacelle_length", d["nacelle_length_m"]),
                       ("nacelle_cg_aft_of_ea", d["nacelle_cg_aft_of_ea_m"]),
                       ("hub_ahead_of_ea", d["hub_ahead_of_ea_m"]), ("semispan", d["semispan_m"])):
        assert getattr(wf, key) == pytest.approx(value, rel=1e-12), key
    disk = 330.0
    new = support_modes(wf, rotor_disk_inertia=disk)
    old = former_support_modes(disk)
    assert [m.name for m in new] == ["wing_beam", "wing_chord", "wing_torsion"]
    for mode, (trans, rot, m_s, k, c) in zip(new, old, strict=True):
        np.testing.assert_allclose(mode.translation, trans, rtol=0, atol=1e-15)
        np.testing.assert_allclose(mode.rotation, rot, rtol=1e-12, atol=1e-15)
        for value, reference in ((mode.mass, m_s), (mode.stiffness, k), (mode.damping, c)):
            assert value == pytest.approx(reference, rel=1e-12)


def _doc():
    return copy.deepcopy(read_document(PROBLEM))


def _wing_mode(doc, name="beam"):
    return doc["whirl_flutter"]["wing"]["modes"][name]


BAD = [
    (lambda d: _wing_mode(d).update(frequency_hz=-3.3),
     "whirl_flutter.wing.modes.beam.frequency_hz"),
    (lambda d: _wing_mode(d).update(freq_hz=3.3), "whirl_flutter.wing.modes.beam.freq_hz"),
    (lambda d: _wing_mode(d).update(hub_translation=[0, 1]),
     "whirl_flutter.wing.modes.beam.hub_translation"),
    (lambda d: _wing_mode(d).update(hub_translation=[0, 0, 0]),
     "whirl_flutter.wing.modes.beam"),
    (lambda d: _wing_mode(d).update(damping_ratio=1.5),
     "whirl_flutter.wing.modes.beam.damping_ratio"),
    (lambda d: d["whirl_flutter"]["airspeed_sweep_kt"].update(max=50),
     "whirl_flutter.airspeed_sweep_kt.max"),
    (lambda d: d["whirl_flutter"].pop("requirement_kt"), "whirl_flutter.requirement_kt"),
    (lambda d: d["whirl_flutter"]["rotor"].update(gimbal_frequency_per_rev=0.9),
     "whirl_flutter.rotor.gimbal_frequency_per_rev"),
    (lambda d: d["whirl_flutter"].update(altitude_m=40000.0), "whirl_flutter.altitude_m"),
    (lambda d: d["constraints"]["frequency_placement"].update(modes=["lag one"]),
     "constraints.frequency_placement.modes.0"),
    (lambda d: d["constraints"]["frequency_placement"].update(modes=["fixed lag 1"]),
     "constraints.frequency_placement.modes.0"),
    (lambda d: d["constraints"]["frequency_placement"].update(modes=["lag 1", "inflow 1"]),
     "constraints.frequency_placement.modes.1"),
    (lambda d: d["constraints"]["frequency_placement"].update(conditions=["hover", "climb"]),
     "constraints.frequency_placement.conditions.1"),
    (lambda d: d["constraints"]["frequency_placement"].update(margin_per_rev=0.5),
     "constraints.frequency_placement.margin_per_rev"),
    (lambda d: d["constraints"]["frequency_placement"].update(enforce="yes"),
     "constraints.frequency_placement.enforce"),
]


@pytest.mark.parametrize("edit, path", BAD, ids=[p for _, p in BAD])
def test_bad_blocks_name_their_path(edit, path):
    doc = _doc()
    edit(doc)
    with pytest.raises(ProblemError) as info:
        load_problem(doc)
    assert info.value.one_line().startswith(f"error: {path}: ")
    assert "\n" not in info.value.one_line()


def test_placement_names_and_defaults():
    """Mode names: '<type> <k>' is the collective system's; duplicates collapse; without the
    block there is no placement and without whirl_flutter no whirl data (not checked)."""
    doc = _doc()
    doc["constraints"]["frequency_placement"] = {"modes": ["lag 1", "cyclic flap 2",
                                                           "collective lag 1"]}
    fp = load_problem(doc).constraints.frequency_placement
    assert fp.modes == (("collective", "lag", 1), ("cyclic", "flap", 2))
    assert fp.conditions == ("hover", "cruise") and fp.margin_per_rev == 0.1
    assert fp.enforce is False
    doc = _doc()
    del doc["constraints"]["frequency_placement"], doc["whirl_flutter"]
    problem = load_problem(doc)
    assert problem.constraints.frequency_placement is None and problem.whirl_flutter is None
    from rotornlp.stability import whirl_flutter_check

    assert whirl_flutter_check(problem, None, None, None)["stable"] is True
