"""``python -m rotornlp.solve ... --check`` as a user runs it (subprocess): the XV-15 report,
overrides, and one-line errors with exit status 2 for every file in tests/bad_problems/."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
XV15 = ROOT / "problems" / "xv15.yaml"
BAD = ROOT / "tests" / "bad_problems"

# file -> dotted path the one-line error must name ("<file>": the file's own path).
# tests/bad_problems/README.md describes each defect.
EXPECTED_PATHS = {
    "bad_01_unknown_top_key.yaml": "rotors",
    "bad_02_unknown_nested_key.yaml": "conditions.hover.rmp",
    "bad_03_missing_radius.yaml": "rotor.radius",
    "bad_04_text_for_number.yaml": "conditions.hover.ct_sigma",
    "bad_05_radius_negative.yaml": "rotor.radius",
    "bad_06_negative_wall_thickness.yaml": "section.box.wall_thickness_horizontal_m",
    "bad_07_ply_angle_out_of_range.yaml": "section.layup.ply_angle_deg",
    "bad_08_box_larger_than_airfoil.yaml": "section.box.height_m.9",
    "bad_09_box_wider_than_chord.yaml": "section.box.width_m.1",
    "bad_10_thin_wall_ratio.yaml": "section.box.wall_thickness_horizontal_m.0",
    "bad_11_walls_fill_box.yaml": "section.box.wall_thickness_vertical_m.0",
    "bad_12_weight_negative.yaml": "objective.weights.hover",
    "bad_13_weights_all_zero.yaml": "objective.weights",
    "bad_14_weight_unknown_condition.yaml": "objective.weights.hoover",
    "bad_15_element_list_wrong_length.yaml": "section.box.width_m",
    "bad_16_table_not_monotone.yaml": "blade.thickness_ratio.r_R.2",
    "bad_17_table_too_short.yaml": "blade.chord",
    "bad_18_twist_not_relative_075.yaml": "blade.twist.deg",
    "bad_19_altitude_outside_atmosphere.yaml": "conditions.cruise.altitude_ft",
    "bad_20_rpm_zero.yaml": "conditions.hover.rpm",
    "bad_21_supersonic_tip.yaml": "conditions.hover.rpm",
    "bad_22_ct_sigma_nonphysical.yaml": "conditions.hover.ct_sigma",
    "bad_23_collective_trim_with_ct_sigma.yaml": "conditions.hover.ct_sigma",
    "bad_24_efficiency_in_hover.yaml": "conditions.hover.metric",
    "bad_25_unknown_study.yaml": "design.study",
    "bad_26_free_with_preset.yaml": "design.free",
    "bad_27_missing_bounds.yaml": "design.bounds.twist_deg",
    "bad_28_baseline_outside_bounds.yaml": "design.bounds.ply_angle_deg",
    "bad_29_bounds_reversed.yaml": "design.bounds.box_width_m",
    "bad_30_explicit_layup_free_ply.yaml": "design.study",
    "bad_31_modulus_zero.yaml": "material.E2",
    "bad_32_poisson_not_positive_definite.yaml": "material.nu12",
    "bad_33_mach_cap_above_one.yaml": "airfoil.mach_cap",
    "bad_34_lumped_mass_beyond_tip.yaml": "section.fixed_mass.lumped.0.r_R",
    "bad_35_aero_span_inboard_of_root.yaml": "rotor.aero_span_r_R",
    "bad_36_elements_boolean.yaml": "blade.elements",
    "bad_37_elements_fractional.yaml": "blade.elements",
    "bad_38_unknown_linear_solver.yaml": "solver.ipopt.linear_solver",
    "bad_39_tsai_wu_element_out_of_range.yaml": "constraints.tsai_wu_elements.0",
    "bad_40_no_conditions.yaml": "conditions",
    "bad_41_section_not_mapping.yaml": "section.box",
    "bad_42_yaml_syntax_error.yaml": "<file>",
    "bad_43_top_level_list.yaml": "<file>",
    "bad_44_empty_file.yaml": "<file>",
    "bad_45_duplicate_key.yaml": "<file>",
    "bad_46_linear_solver_unavailable.yaml": "solver.ipopt.linear_solver",
    "bad_47_rpm_bounds_reversed.yaml": "design.rotor_speed.bounds_rpm.hover",
    "bad_48_duplicate_condition.yaml": "<file>",
    "bad_49_python_tag.yaml": "<file>",
}


def run(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "rotornlp.solve", *map(str, args)],
        capture_output=True, text=True, cwd=cwd or ROOT, timeout=120,
    )


def assert_one_line_error(result, path: str):
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"error: {path}: "), lines[0]
    assert len(lines[0]) > len(f"error: {path}: ") + 5  # a message follows
    assert result.stdout == ""


def test_every_bad_file_has_an_expectation():
    files = sorted(p.name for p in BAD.glob("bad_*.yaml"))
    assert files == sorted(EXPECTED_PATHS)
    assert len(files) >= 20
    assert len(set(EXPECTED_PATHS)) == len(files)


@pytest.fixture(scope="module")
def bad_results(tmp_path_factory):
    """All bad files through the CLI, a few subprocesses at a time (each one costs ~0.5 s of
    interpreter start and imports), each from its own empty working directory."""
    results, pending = {}, list(sorted(EXPECTED_PATHS))
    running = []
    while pending or running:
        while pending and len(running) < 4:
            name = pending.pop(0)
            cwd = tmp_path_factory.mktemp(name.removesuffix(".yaml"))
            proc = subprocess.Popen(
                [sys.executable, "-m", "rotornlp.solve", str(BAD / name), "--check"],
                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=cwd,
            )
            running.append((name, cwd, proc))
        name, cwd, proc = running.pop(0)
        out, err = proc.communicate(timeout=120)
        results[name] = (subprocess.CompletedProcess(proc.args, proc.returncode, out, err), cwd)
    return results


@pytest.mark.parametrize("name", sorted(EXPECTED_PATHS))
def test_bad_problem_exits_2_with_one_line(name, bad_results):
    """Exit 2, one line naming the expected path, no traceback, nothing written (the run's
    working directory stays empty)."""
    result, cwd = bad_results[name]
    expected = EXPECTED_PATHS[name]
    assert_one_line_error(result, str(BAD / name) if expected == "<file>" else expected)
    assert list(cwd.iterdir()) == []


def test_control_problem_is_valid():
    """Every bad file is valid_base.yaml with one defect; the base itself must pass."""
    result = run(BAD / "valid_base.yaml", "--check")
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""


def test_xv15_check_report(tmp_path):
    result = run(XV15, "--check", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert result.stderr == "" and list(tmp_path.iterdir()) == []
    out = result.stdout
    assert "problem xv15: valid" in out
    rows = [line for line in out.splitlines() if re.match(r"^\s*\d+ 0\.\d{4} ", line)]
    assert len(rows) == 12
    # CUS 5 deg: S14 < 0 and beta_14 < 0 in every element (paper Fig. 5 sign convention)
    assert all(float(r.split()[-2]) < 0 and float(r.split()[-1]) < 0 for r in rows)
    assert re.search(r"blade mass 47\.4\d\d kg <= 47\.48 kg: pass", out)
    assert re.search(r"autorotational inertia 109\.\d{3} kg m\^2 >= 109\.89 kg m\^2: pass", out)
    assert "box inside airfoil" in out and "FAIL" not in out
    assert "73 free variables" in out


def test_cli_overrides():
    result = run(XV15, "--check", "--set", "conditions.hover.rpm=600",
                 "--set", "design.study=ply")
    assert result.returncode == 0, result.stderr
    assert "hover: 600 rpm" in result.stdout and "1 free variables" in result.stdout
    assert_one_line_error(run(XV15, "--check", "--set", "conditions.hovr.rpm=600"),
                          "conditions.hovr")
    assert_one_line_error(run(XV15, "--check", "--set", "conditions.hover.rpm=-1"),
                          "conditions.hover.rpm")
    # lighter fixed mass: the mass limit passes, the inertia limit fails (reported, exit 0)
    result = run(XV15, "--check", "--set", "section.fixed_mass.distributed_kg_m=3.0")
    assert result.returncode == 0
    assert re.search(r"autorotational inertia .*: FAIL", result.stdout)


def test_missing_file_and_usage_errors(tmp_path):
    missing = tmp_path / "nope.yaml"
    assert_one_line_error(run(missing, "--check"), str(missing))
    result = run()
    assert result.returncode == 2 and len(result.stderr.splitlines()) == 1
    assert result.stderr.startswith("error: ") and "Traceback" not in result.stderr
