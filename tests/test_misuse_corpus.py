"""The bad-input and misuse corpus (issue 17): every case as a new user meets it, each one a
clean error, a warning or a correct run -- never a traceback, never a silent wrong answer.

Each case runs the command line in this process (``rotornlp.solve.main`` and the sweep and
bench mains: the same code as ``python -m``, without a Python start per case) and is
classified:

* ``error``   -- exit status 2 and exactly one stderr line ``error: <path>: ...`` naming the
  expected path (the table's second field, a substring);
* ``warning`` -- a run that completes (exit 0 or 3) with a ``warning:`` line naming it;
* ``ok``      -- exit 0, no error line;
* anything else, an exception escaping main included, fails the test.

The corpus: every file of tests/bad_problems/ (--check), YAML edits of problems/xv15.yaml by
``--set`` over every block of the schema, raw YAML files (duplicate keys, tags that would run
code, syntax, encoding), and command-line misuse (flags that do nothing in a mode, --out that
cannot be written, stored designs that do not fit). ``test_corpus_counts`` prints the tally.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import json
import warnings
from pathlib import Path

import pytest
from paper_model import PAPER_SET

from rotornlp import solve

sweep = importlib.import_module("rotornlp.sweep")  # the module (rotornlp.sweep is also the API
# function of that name in the package namespace)

ROOT = Path(__file__).resolve().parents[1]
XV15 = str(ROOT / "problems" / "xv15.yaml")
BAD = ROOT / "tests" / "bad_problems"

# (--set override, expected path in the one-line error); each on --check
SET_ERRORS = [
    ("rotor.radius=-1", "rotor.radius"),
    ("rotor.radius=abc", "rotor.radius"),
    ("rotor.blades=0", "rotor.blades"),
    ("rotor.blades=2.5", "rotor.blades"),
    ("rotor.blades=true", "rotor.blades"),
    ("rotor.precone_deg=100", "rotor.precone_deg"),
    ("rotor.root_offset_r_R=1.5", "rotor.root_offset_r_R"),
    ("rotor.reference_chord=0", "rotor.reference_chord"),
    ("rotor.aero_span_r_R=[0.5, 0.2]", "rotor.aero_span_r_R"),
    ("rotor.aero_span_r_R=0.5", "rotor.aero_span_r_R"),
    ("blade.elements=0", "blade.elements"),
    ("blade.elements=-3", "blade.elements"),
    ("blade.elements=1.5", "blade.elements"),
    ("blade.chord.m=[0.4, 0.3]", "blade.chord"),
    ("blade.chord.m.0=-0.1", "blade.chord"),
    ("blade.thickness_ratio.t_c.0=1.5", "blade.thickness_ratio"),
    ("blade.twist.deg=[1, 2]", "blade.twist"),
    ("airfoil.lift_slope=0", "airfoil.lift_slope"),
    ("airfoil.cd0=-0.01", "airfoil.cd0"),
    ("airfoil.mach_cap=1.5", "airfoil.mach_cap"),
    ("airfoil.compressibility=maybe", "airfoil.compressibility"),
    ("material.E1=-1", "material.E1"),
    ("material.density=0", "material.density"),
    ("material.strength.Xt=-5", "material.strength.Xt"),
    ("section.model=fem", "section.model"),
    ("section.layup.family=cuss", "section.layup.family"),
    ("section.layup.ply_angle_deg=120", "section.layup.ply_angle_deg"),
    ("section.layup.plies_per_wall=0", "section.layup.plies_per_wall"),
    ("section.box.width_m.3=-0.1", "section.box.width_m"),
    ("section.box.height_m.3=0.5", "section.box.height_m.3"),
    ("section.box.height_m=[0.1]", "section.box.height_m"),
    ("section.box.height_m.30=0.05", "section.box.height_m.30"),
    ("section.box.center_x2_m=0.5", "section.box"),
    ("section.nonstructural_mass_kg_m=-1", "section.nonstructural_mass_kg_m"),
    ("section.fixed_mass.distributed_kg_m.0=-4", "section.fixed_mass.distributed_kg_m"),
    ("section.fixed_mass.lumped.0.mass_kg=-1", "section.fixed_mass.lumped.0.mass_kg"),
    ("section.fixed_mass.lumped.0.r_R=2", "section.fixed_mass.lumped.0.r_R"),
    ("section.fixed_mass.lumped.5.mass_kg=1", "section.fixed_mass.lumped.5"),
    ("conditions.hover.rpm=0", "conditions.hover.rpm"),
    ("conditions.hover.rpm=-565", "conditions.hover.rpm"),
    ("conditions.hover.airspeed_kt=-10", "conditions.hover.airspeed_kt"),
    ("conditions.hover.altitude_ft=1000000", "conditions.hover.altitude_ft"),
    ("conditions.hover.trim=autorotate", "conditions.hover.trim"),
    ("conditions.hover.metric=speed", "conditions.hover.metric"),
    ("conditions.cruise.ct_sigma=-0.05", "conditions.cruise.ct_sigma"),
    ("conditions.hover.ct_sigma=null", "conditions.hover"),
    ("conditions={}", "conditions"),
    ("conditions.hovr.rpm=500", "conditions.hovr"),
    ("inflow.radial_states=0", "inflow.radial_states"),
    ("inflow.radial_states=1.5", "inflow.radial_states"),
    ("objective.weights.hover=-1", "objective.weights.hover"),
    ("objective.weights={hover: 0, cruise: 0}", "objective.weights"),
    ("objective.weights.climb=1", "objective.weights.climb"),
    ("constraints.blade_mass_max_kg=-1", "constraints.blade_mass_max_kg"),
    ("constraints.thin_wall_ratio_max=2", "constraints.thin_wall_ratio_max"),
    ("constraints.box_inside_airfoil.clearance_m=-0.01", "constraints.box_inside_airfoil"),
    ("constraints.alpha_075_max_deg.hover=-5", "constraints.alpha_075_max_deg.hover"),
    ("constraints.alpha_075_max_deg.climb=5", "constraints.alpha_075_max_deg.climb"),
    ("constraints.tsai_wu_max=0", "constraints.tsai_wu_max"),
    ("constraints.tsai_wu_elements=tip", "constraints.tsai_wu_elements"),
    ("constraints.frequency_placement.modes=[flap 9x]", "constraints.frequency_placement"),
    ("constraints.frequency_placement.margin_per_rev=0.7",
     "constraints.frequency_placement.margin_per_rev"),
    ("constraints.shaft_torque_max_N_m=-1", "constraints.shaft_torque_max_N_m"),
    ("constraints.tip_mach_max.hover=1.5", "constraints.tip_mach_max.hover"),
    ("constraints.stability.enforce=sometimes", "constraints.stability.enforce"),
    ("design.study=everything", "design.study"),
    ("design.bounds.ply_angle_deg=[45, -45]", "design.bounds.ply_angle_deg"),
    ("design.bounds.twist_deg=[0]", "design.bounds.twist_deg"),
    ("design.bounds.box_width_m=[0.2, 0.3]", "design.bounds.box_width_m"),
    ("design.rotor_speed.free=[climb]", "design.rotor_speed.free"),
    ("design.rotor_speed.bounds_rpm.hover=[600, 500]", "design.rotor_speed.bounds_rpm.hover"),
    ("whirl_flutter.requirement_kt=-1", "whirl_flutter.requirement_kt"),
    ("whirl_flutter.airspeed_sweep_kt.step=0", "whirl_flutter.airspeed_sweep_kt.step"),
    ("whirl_flutter.rotor.rpm=0", "whirl_flutter.rotor.rpm"),
    ("whirl_flutter.wing.modes.beam.frequency_hz=-3", "whirl_flutter.wing.modes.beam"),
    ("solver.ipopt.linear_solver=ma27", "solver.ipopt.linear_solver"),
    ("solver.ipopt.linear_solver=superlu", "solver.ipopt.linear_solver"),
    ("solver.ipopt.tol=0", "solver.ipopt.tol"),
    ("solver.ipopt.max_iter=-1", "solver.ipopt.max_iter"),
    ("solver.ipopt.print_level=banana", "solver.ipopt.print_level"),
    ("solver.analysis.max_iter=0", "solver.analysis.max_iter"),
    ("name=[1, 2]", "name"),
    ("rotor.radius", "--set"),
    ("rotor.radius=[1,", "rotor.radius"),
    ("unknown.top=1", "unknown"),
    ("rotor.radius.0=1", "rotor.radius.0"),
    ("section.box.height_m.3.x=1", "section.box.height_m.3.x"),
]

# valid edits that must run (--check): the forms the error messages print, list indexes
SET_OK = ["section.box.height_m.3=0.05", "section.fixed_mass.lumped.0.mass_kg=20",
          "design.study=ply", "conditions.hover.ct_sigma=0.10",
          "solver.ipopt.linear_solver=mumps"]

DUPLICATE_TOP = "rotor:\n  blades: 3\n  blades: 4\n"
RAW_FILES = {
    # name: (text or bytes, expected path/message fragment)
    "dup_blades.yaml": (None, "duplicate key 'blades' (lines 33 and 34)"),
    "dup_condition.yaml": (None, "duplicate key 'hover'"),
    "tag_apply.yaml": ("name: !!python/object/apply:os.system ['touch {marker}']\n", ".yaml"),
    "tag_name.yaml": ("name: !!python/name:os.system\n", ".yaml"),
    "tag_new.yaml": ("name: !!python/object/new:os.system ['touch {marker}']\n", ".yaml"),
    "syntax.yaml": ("rotor:\n  radius: [1, 2\n", "YAML syntax error"),
    "tab.yaml": ("rotor:\n\tradius: 3\n", "YAML syntax error"),
    "empty.yaml": ("", "empty problem file"),
    "list.yaml": ("- 1\n- 2\n", "top level must be a mapping"),
    "scalar.yaml": ("3.81\n", "top level must be a mapping"),
    "binary.yaml": (b"\xff\xfe\x00\x81garbage", "not UTF-8"),
}


def _run(main, argv):
    """(exit status, stdout, stderr) of a CLI main in this process; an exception escapes."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), \
            warnings.catch_warnings():
        warnings.simplefilter("ignore")  # Python warnings of libraries are not the CLI's
        try:
            status = main(argv)
        except SystemExit as exc:  # argparse
            status = exc.code
    return status, out.getvalue(), err.getvalue()


def _classify(status, stderr) -> str:
    lines = [line for line in stderr.splitlines() if line.strip()]
    errors = [line for line in lines if line.startswith("error: ")]
    if status == 2 and len(lines) == 1 and len(errors) == 1:
        return "error"
    if status in (0, 3) and not errors and any(line.startswith("warning: ") for line in lines):
        return "warning"
    if status == 0 and not errors:
        return "ok"
    return f"unclean (status {status}): {stderr!r}"


def assert_error(status, stderr, fragment):
    assert _classify(status, stderr) == "error", (status, stderr)
    assert "Traceback" not in stderr
    assert fragment in stderr, stderr


OUTCOMES: dict = {}


def _record(case, kind):
    OUTCOMES[case] = kind


@pytest.mark.parametrize("name", sorted(p.name for p in BAD.glob("bad_*.yaml")))
def test_bad_problem_files(name):
    status, _, err = _run(solve.main, [str(BAD / name), "--check"])
    _record(f"file {name}", _classify(status, err))
    assert _classify(status, err) == "error", err


@pytest.mark.parametrize(("override", "path"), SET_ERRORS, ids=[s for s, _ in SET_ERRORS])
def test_set_errors(override, path):
    status, _, err = _run(solve.main, [XV15, "--check", "--set", override])
    _record(f"--set {override}", _classify(status, err))
    assert_error(status, err, f"error: {path}")


@pytest.mark.parametrize("override", SET_OK)
def test_set_valid(override):
    status, out, err = _run(solve.main, [XV15, "--check", "--set", override])
    _record(f"--set {override}", _classify(status, err))
    assert status == 0 and "valid" in out, err


def test_set_list_index_takes_effect():
    status, out, _ = _run(solve.main, [XV15, "--check", "--set", "section.box.height_m.3=0.05"])
    row = [line for line in out.splitlines() if line.startswith(" 3 0.")][0]
    assert row.split()[6] == "50.0"  # H column (mm) of element 3


@pytest.mark.parametrize("name", sorted(RAW_FILES))
def test_raw_yaml_files(name, tmp_path):
    marker = tmp_path / "executed"
    text, fragment = RAW_FILES[name]
    path = tmp_path / name
    if name == "dup_blades.yaml":
        text = Path(XV15).read_text().replace("  blades: 3\n", "  blades: 3\n  blades: 4\n")
    elif name == "dup_condition.yaml":
        source = Path(XV15).read_text()
        line = next(x for x in source.splitlines() if x.startswith("  hover:"))
        text = source.replace(line + "\n", line + "\n" + line + "\n")
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text.replace("{marker}", str(marker)))
    status, _, err = _run(solve.main, [str(path), "--check"])
    _record(f"file {name}", _classify(status, err))
    assert_error(status, err, fragment)
    assert not marker.exists()  # a tag that would run code never ran


def _cli_cases(tmp: Path) -> list:
    """(argv, expected path fragment) of command-line misuse."""
    a_file = tmp / "a_file"
    a_file.write_text("x")
    not_json = tmp / "not.json"
    not_json.write_text("{oops")
    no_design = tmp / "no_design.json"
    no_design.write_text(json.dumps({"mode": "analysis", "status": "converged"}))
    return [
        ([XV15, "--check", "--design-from", "x.json"], "--design-from"),
        ([XV15, "--check", "--out", str(tmp / "o")], "--out"),
        ([XV15, "--check", "--strategy", "sand"], "--strategy"),
        ([XV15, "--check", "--no-stability"], "--no-stability"),
        ([XV15, "--check", "--enforce-stability"], "--enforce-stability"),
        ([XV15, "--check", "--quiet"], "--quiet"),
        ([XV15, "--check", "--analysis"], "--analysis"),
        ([XV15, "--check", "--time-limit", "5"], "--time-limit"),
        ([XV15, "--analysis", "--strategy", "nested-fd"], "--strategy"),
        ([XV15, "--strategy", "nested-fd", "--time-limit", "-5"], "--time-limit"),
        ([XV15, "--time-limit", "10"], "--time-limit"),
        ([XV15, "--enforce-stability", "--no-stability"], "--enforce-stability"),
        ([XV15, "--analysis", "--no-stability"], "--no-stability"),
        ([XV15, "--analysis", "--enforce-stability"], "--enforce-stability"),
        ([XV15, "--design-from", "x.json"], "--design-from"),
        ([XV15, "--strategy", "magic"], "--strategy"),
        ([], "error: "),
        ([XV15, "--fast"], "unrecognized"),
        ([XV15, "--time-limit", "abc"], "--time-limit"),
        ([XV15, "--out", str(a_file)], "--out"),
        ([XV15, "--out", str(a_file / "sub")], "--out"),
        ([XV15, "--out", "/proc/rotornlp_out"], "--out"),
        ([XV15, "--analysis", "--design-from", str(tmp / "missing.json"),
          "--out", str(tmp / "o1")], "--design-from"),
        ([XV15, "--analysis", "--design-from", str(not_json), "--out", str(tmp / "o2")],
         "--design-from"),
        ([XV15, "--analysis", "--design-from", str(no_design), "--out", str(tmp / "o3")],
         "--design-from"),
        ([str(tmp / "missing.yaml"), "--check"], "missing.yaml"),
        ([str(tmp), "--check"], str(tmp)),
    ]


CLI_IDS = [f"cli{i:02d}" for i in range(27)]


@pytest.mark.parametrize("index", range(27), ids=CLI_IDS)
def test_cli_misuse(index, tmp_path):
    argv, fragment = _cli_cases(tmp_path)[index]
    status, _, err = _run(solve.main, argv)
    _record("solve " + " ".join(a.replace(str(tmp_path), "TMP") for a in argv),
            _classify(status, err))
    assert_error(status, err, fragment)
    assert not (tmp_path / "o").exists()


SWEEP_CASES = [
    (["--param", "conditions.hover.ct_sigma"], "--param"),
    (["--param", "conditions.hover.ct_sigma", "--values", "0.1:0.2:x"], "--values"),
    (["--param", "conditions.hovr.ct_sigma", "--values", "0.1,0.2"], "conditions.hovr"),
    (["--param", "conditions.hover.ct_sigma", "--values", "0.1:0.2:0"], "--values"),
    (["--param", "conditions.hover.ct_sigma", "--values", "0.1", "--workers", "0"],
     "--workers"),
    (["--param", "conditions.hover.ct_sigma", "--values", "0.1", "--out", "/proc/x/y"],
     "--out"),
]


@pytest.mark.parametrize("index", range(len(SWEEP_CASES)))
def test_sweep_misuse(index, tmp_path):
    argv, fragment = SWEEP_CASES[index]
    if "--out" not in argv:
        argv = [*argv, "--out", str(tmp_path / "s")]
    status, _, err = _run(sweep.main, [XV15, *argv])
    _record("sweep " + " ".join(argv).replace(str(tmp_path), "TMP"), _classify(status, err))
    assert_error(status, err, fragment)


def test_bench_help_and_unknown():
    from rotornlp import bench

    status, out, err = _run(bench.main, ["--help"])
    _record("bench --help", _classify(status, err))
    assert status == 0 and "usage" in out and "section" in out
    status, _, err = _run(bench.main, ["no_such_benchmark"])
    _record("bench no_such_benchmark", _classify(status, err))
    assert_error(status, err, "unknown benchmark")


@pytest.fixture(scope="module")
def baseline_analysis(tmp_path_factory):
    out = tmp_path_factory.mktemp("analysis") / "base"
    status, _, err = _run(solve.main, [XV15, "--analysis", "--quiet", "--out", str(out)])
    assert status == 0, err
    return out


def test_analysis_beyond_stall_is_warned(tmp_path):
    """C_T/sigma 0.29: the analysis converges (a steady state exists in the model) but the
    angle of attack is far beyond the file's 10 deg stall limit: warned on stderr and in
    report.md."""
    out = tmp_path / "a"
    # the thin airfoil (the paper's model) cannot stall, so a steady state exists at any
    # thrust; the section-data model stalls and finds none at 0.29 (an analysis failure)
    status, _, err = _run(solve.main, [XV15, "--analysis", "--quiet", *PAPER_SET, "--set",
                                       "conditions.hover.ct_sigma=0.29", "--out", str(out)])
    _record("--analysis ct_sigma 0.29", _classify(status, err))
    assert _classify(status, err) == "warning", err
    assert "hover: angle of attack" in err and "stall limit 10 deg" in err
    assert "## Warnings" in (out / "report.md").read_text()
    data = json.loads((out / "result.json").read_text())
    # the warning is about the stored answer: its spanwise maximum is above 10 deg
    assert max(data["conditions"]["hover"]["angle_of_attack"]["deg"]) > 10.0


def test_design_without_states_is_warned(baseline_analysis, tmp_path):
    data = json.loads((baseline_analysis / "result.json").read_text())
    data.pop("states")
    stored = tmp_path / "no_states.json"
    stored.write_text(json.dumps(data))
    status, _, err = _run(solve.main, [XV15, "--analysis", "--quiet", "--design-from",
                                       str(stored), "--out", str(tmp_path / "a")])
    _record("--design-from without states", _classify(status, err))
    assert status == 0 and "no condition states" in err, err


def test_design_from_round_trip_is_clean(baseline_analysis, tmp_path):
    """A stored design with its states re-analysed: the same equilibrium, no states
    warning, no 'differs' warning (the metric is reproduced to 1e-6)."""
    status, _, err = _run(solve.main, [XV15, "--analysis", "--quiet", "--design-from",
                                       str(baseline_analysis / "result.json"),
                                       "--out", str(tmp_path / "a")])
    _record("--design-from round trip", _classify(status, err))
    assert status == 0 and "no condition states" not in err and "differs" not in err, err


def test_corpus_counts():
    """The tally of the corpus (run last in this module): at least 104 cases, none unclean."""
    if len(OUTCOMES) < 104:
        pytest.skip("run the whole module for the tally")
    kinds = {}
    for kind in OUTCOMES.values():
        key = kind if kind in ("error", "warning", "ok") else "unclean"
        kinds[key] = kinds.get(key, 0) + 1
    print(f"\nmisuse corpus: {len(OUTCOMES)} cases: {kinds}")
    assert kinds.get("unclean", 0) == 0
