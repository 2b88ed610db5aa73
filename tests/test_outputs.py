"""Output handling of issue 17 without a solve: the run's files as one set
(rotornlp.outdir), --out checks, the limit warnings (rotornlp.limits), report.md's design and
constraint tables (rotornlp.report_design), the sweep's CSV numbers and axis labels."""

from __future__ import annotations

import importlib
import json
import math

import pytest

from rotornlp.errors import ProblemError
from rotornlp.limits import result_warnings
from rotornlp.outdir import FAILED_ATTEMPT, check_output_dir, publish
from rotornlp.problem import load_problem
from rotornlp.report_design import constraint_lines, design_lines

sweep = importlib.import_module("rotornlp.sweep")

GOOD = {"mode": "optimization", "status": "optimal", "design": {"twist_deg": [0.0]}}
FAILED = {"mode": "optimization", "status": "failed", "conditions": {}}


def _writer(data, files=("report.md", "inflow.png")):
    def write(folder):
        (folder / "result.json").write_text(json.dumps(data))
        for name in files:
            (folder / name).write_text(f"{data['status']} {name}")
    return write


def test_publish_replaces_the_whole_set_and_leaves_other_files(tmp_path):
    out = tmp_path / "opt"
    publish(out, GOOD, _writer(GOOD, ("report.md", "inflow.png", "old_plot.png")))
    (out / "notes.txt").write_text("mine")
    publish(out, GOOD, _writer(GOOD, ("report.md",)))
    # the earlier run's plot that the new set does not contain is gone, the user's file stays
    assert sorted(p.name for p in out.iterdir()) == ["notes.txt", "report.md", "result.json"]
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".opt.")]


def test_failed_run_keeps_an_earlier_result(tmp_path):
    out = tmp_path / "opt"
    publish(out, GOOD, _writer(GOOD))
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    messages = []
    path = publish(out, FAILED, _writer(FAILED, ()), warn=messages.append)
    assert path.name == FAILED_ATTEMPT
    now = {p.name: p.read_bytes() for p in out.iterdir()}
    attempt = json.loads(now.pop(FAILED_ATTEMPT))
    assert now == before and attempt["status"] == "failed" and "not a result" in attempt["note"]
    assert messages and "kept" in messages[0]
    # the next good run removes the failed attempt with the rest of the old set
    publish(out, GOOD, _writer(GOOD, ()))
    assert sorted(p.name for p in out.iterdir()) == ["result.json"]


def test_failed_run_without_earlier_result_replaces_stale_files(tmp_path):
    out = tmp_path / "opt"
    out.mkdir()
    (out / "report.md").write_text("stale")
    (out / "inflow.png").write_text("stale")
    publish(out, FAILED, _writer(FAILED, ()))
    assert sorted(p.name for p in out.iterdir()) == ["result.json"]


def test_error_while_writing_leaves_the_folder_as_it_was(tmp_path):
    out = tmp_path / "opt"
    publish(out, GOOD, _writer(GOOD))
    before = {p.name: p.read_bytes() for p in out.iterdir()}

    def broken(folder):
        (folder / "result.json").write_text("{}")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        publish(out, GOOD, broken)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".opt.partial")]


def test_check_output_dir(tmp_path):
    a_file = tmp_path / "f"
    a_file.write_text("x")
    for bad, text in ((a_file, "is a file"), (a_file / "sub", "is a file"),
                      ("/proc/rotornlp_out", "cannot write")):
        with pytest.raises(ProblemError, match=text) as info:
            check_output_dir(bad)
        assert info.value.path == "--out"
    assert check_output_dir(tmp_path / "new" / "deep") == tmp_path / "new" / "deep"


@pytest.fixture(scope="module")
def problem():
    return load_problem("problems/xv15.yaml")


def _condition(alpha=(5.0, 8.0), twist=(0.0, 1.0, 2.0), tip=2.0, mach=0.66, tsai=None):
    return {"angle_of_attack": {"r_R": [0.5, 0.75], "deg": list(alpha)},
            "elastic_twist": {"r_R": [0.1, 0.5, 1.0], "deg": list(twist)},
            "tip_elastic_twist_deg": tip, "helical_tip_mach": mach,
            **({"tsai_wu_max": tsai} if tsai else {})}


def test_limit_warnings(problem):
    # hover limits of xv15.yaml: alpha 10 deg, tip Mach 0.75
    assert result_warnings(problem, {"conditions": {"hover": _condition()}}) == []
    cases = [
        (_condition(alpha=(5.0, 16.7)), "angle of attack 16.7 deg at r/R 0.750"),
        (_condition(mach=0.80), "helical tip Mach 0.800 is above the limit 0.75"),
        (_condition(twist=(0.0, 1.0, -136.0), tip=-136.0), "jumps 137.0 deg"),
        (_condition(tip=-31.0), "tip elastic twist -31.0 deg"),
        (_condition(tsai=[0.2, 1.3]), "Tsai-Wu index 1.300 > 1 at element 1"),
    ]
    for cond, text in cases:
        found = result_warnings(problem, {"conditions": {"hover": cond}})
        assert any(text in w for w in found), (text, found)
    zigzag = {"conditions": {}, "design": {"twist_deg": [10.0, 45.0, -25.0]}}
    assert "70.0 deg between elements 1 and 2" in result_warnings(problem, zigzag)[0]


def test_report_tables_in_engineering_units():
    result = {
        "mode": "optimization",
        "design": {"ply_angle_deg": 5.0, "twist_deg": [1.5], "box_width_m": [0.1067],
                   "box_height_m": [0.0314], "wall_thickness_horizontal_m": [0.00251],
                   "wall_thickness_vertical_m": [0.0025], "nonstructural_mass_kg_m": [1.0]},
        "geometry": {"r_R": [0.7339]},
        "blade": {"mass_kg": 47.0, "autorotational_inertia_kg_m2": 110.0},
        "constraints": {
            "alpha_075_hover": {"value": 0.13, "limit": math.radians(10.0), "active": False},
            "blade_mass": {"value": -0.48, "limit": 47.48, "active": True},
            "autorotational_inertia": {"value": -0.1, "limit": 109.89, "active": False},
            "box_inside_airfoil": {"value": 0.0012, "limit": 0.0, "active": False}}}
    text = "\n".join(design_lines(result) + constraint_lines(result))
    assert "| 0 | 0.7339 | 1.500 | 106.70 | 31.40 | 2.510 | 2.500 | 1.000 |" in text
    # alpha: rad -> deg (0.13 rad = 7.448 deg), margin to 10 deg
    assert f"| {math.degrees(0.13):.3f} | 10.000 | {10 - math.degrees(0.13):+.3f} | deg |" \
        in text
    # the blade mass as the quantity itself (not the NLP's m - m_ref row), margin m_ref - m
    assert "| blade mass <= m_ref | 47.000 | 47.480 | +0.480 | kg | yes |" in text
    assert "| 110.000 | 109.890 | +0.110 | kg m^2 |" in text
    assert "| 1.200 | 0 | +1.200 | mm |" in text


def test_sweep_csv_numbers_and_labels():
    assert sweep._csv_value(0.12999999999999998) == "0.13"
    assert sweep._csv_value(0.1 + 0.2) == "0.3"
    assert sweep._csv_value(1.2345678901234e-07) == "1.23456789012e-07"  # 12 significant
    assert sweep._csv_value(None) == "" and sweep._csv_value(3) == 3
    assert sweep.parse_values("0.1:0.15:6") == [0.1, 0.11, 0.12, 0.13, 0.14, 0.15]
    assert sweep.axis_label("conditions.hover.ct_sigma") == "hover: C_T/sigma (-)"
    assert sweep.axis_label("section.layup.ply_angle_deg") == "layup: ply angle (deg)"
    assert sweep.axis_label("hover.figure_of_merit") == "hover: figure of merit F_M (-)"
