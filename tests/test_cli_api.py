"""The command line is built on the public API (issue 7): ``python -m rotornlp.solve`` loads
a RotorProblem and solves it by ``RotorProblem.analyze`` / ``optimize``; the nested
strategies get the same stability post-check as SAND.

References: the CLI's own contract (exit 0 / 2 / 3, one-line errors, result.json fields, the
messages of ``--design-from``), and for the nested post-check the eigenvalues of the
perturbation equations at the stored steady state of the reported design, computed here
from the stored states (rotornlp.stability.collective_system / cyclic_system) without the
post-check's re-analysis.
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from paper_model import PAPER_PROBLEM, PAPER_SET

import rotornlp
from rotornlp import solve
from rotornlp.api import Result, RotorProblem
from rotornlp.errors import ProblemError
from rotornlp.problem import load_problem

#: the paper's section model (thin airfoil, eq. 12/27): this module checks numbers of that model
#: (problems/xv15.yaml defaults to airfoil.model: section_data)
PAPER = list(PAPER_PROBLEM)

PROBLEM = "problems/xv15.yaml"


# ---------------------------------------------------------------------------------------------
# the CLI calls the API (the API's solves replaced by recorders: nothing is solved here)
# ---------------------------------------------------------------------------------------------
@pytest.fixture
def recorded(monkeypatch):
    """RotorProblem.optimize / analyze replaced by recorders returning a result of the
    status in ``status[0]``."""
    calls: list = []
    status = ["optimal"]

    def optimize(self, *args, **kwargs):
        calls.append(("optimize", self, args, kwargs))
        return Result({"status": status[0], "mode": "optimization", "conditions": {}})

    def analyze(self, *args, **kwargs):
        calls.append(("analyze", self, args, kwargs))
        # a failed analysis: result.json and report.md, no plots (no conditions to plot)
        return Result({"status": "failed", "mode": "analysis", "conditions": {},
                       "message": "recorded"})

    monkeypatch.setattr(RotorProblem, "optimize", optimize)
    monkeypatch.setattr(RotorProblem, "analyze", analyze)
    return calls, status


@pytest.mark.parametrize("args, expected", [
    ([], {"strategy": "sand", "stability": True, "enforce_stability": None,
          "time_limit": None}),
    (["--no-stability"], {"stability": False, "enforce_stability": None}),
    (["--enforce-stability"], {"stability": True, "enforce_stability": True}),
    (["--strategy", "nested-exact", "--time-limit", "7.5"],
     {"strategy": "nested-exact", "time_limit": 7.5, "stability": True}),
])
def test_cli_optimization_goes_through_rotorproblem_optimize(recorded, tmp_path, args,
                                                             expected, capsys):
    calls, status = recorded
    out = tmp_path / "out"
    code = solve.main([PROBLEM, *PAPER_SET,
                       "--quiet", "--set", "design.study=ply", "--out", str(out),
                       *args])
    assert code == 0
    (name, rotor, _, kwargs), = calls
    assert name == "optimize"
    assert rotor.study == "ply"  # the --set override reached the RotorProblem
    assert kwargs["progress"] is None  # --quiet
    for key, value in expected.items():
        assert kwargs[key] == value, key
    # the Result wrote result.json (a result without a design: nothing else)
    assert json.loads((out / "result.json").read_text())["status"] == "optimal"
    assert sorted(p.name for p in out.iterdir()) == ["result.json"]
    assert "optimization: optimal" in capsys.readouterr().out


@pytest.mark.parametrize("result_status, code", [("optimal", 0), ("unstable", 3),
                                                 ("failed", 3), ("time_limit", 3),
                                                 ("infeasible", 3), ("not_converged", 4)])
def test_cli_exit_status_follows_the_result_status(recorded, tmp_path, result_status, code):
    calls, status = recorded
    status[0] = result_status
    assert solve.main([PROBLEM, *PAPER_SET, "--quiet", "--out", str(tmp_path / "o")]) == code


def test_cli_progress_goes_to_stderr(recorded, tmp_path):
    calls, _ = recorded
    solve.main([PROBLEM, *PAPER_SET, "--out", str(tmp_path / "o")])
    kwargs = calls[0][3]
    assert kwargs["progress"] is sys.stderr
    # Ipopt's iteration lines come through its intermediate callback (rotornlp.ipopt_monitor)
    # with progress set, not from an Ipopt print level
    assert not kwargs.get("options")


def test_cli_design_from_analyzes_the_stored_design_from_its_states(recorded, tmp_path):
    calls, _ = recorded
    rotor = rotornlp.load(PROBLEM, PAPER)
    design = rotor.design_of(None).as_dict()
    design["ply_angle_deg"] = 12.5
    states = {"hover": [1.0, 2.0]}
    path = tmp_path / "stored.json"
    path.write_text(json.dumps({"mode": "optimization", "design": design, "states": states}))
    assert solve.main([PROBLEM, *PAPER_SET,
                       "--quiet", "--analysis", "--design-from", str(path),
                       "--out", str(tmp_path / "re")]) == 3  # the recorded failed analysis
    (name, _, args, kwargs), = calls
    assert name == "analyze"
    assert float(np.degrees(args[0].ply_angle)) == pytest.approx(12.5, rel=1e-14)
    assert kwargs["warm_start"].states["hover"].tolist() == [1.0, 2.0]


@pytest.mark.parametrize("content, message", [
    (None, "cannot read {path}: No such file or directory"),
    ("{not json", "{path} is not JSON (Expecting property name enclosed in double quotes)"),
    ('{"mode": "analysis"}', "{path} has no 'design' block"),
    ('[1, 2]', "{path} has no 'design' block"),
    ('{"design": {"ply_angle_deg": "x"}}', "design block is invalid"),
])
def test_cli_design_from_bad_files_are_bad_input(tmp_path, capsys, content, message):
    """The messages of the command line before the API existed: one line, exit 2, nothing
    written."""
    path = tmp_path / "stored.json"
    if content is not None:
        path.write_text(content)
    out = tmp_path / "re"
    code = solve.main([PROBLEM, *PAPER_SET,
                       "--quiet", "--analysis", "--design-from", str(path),
                       "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert len(err) == 1 and err[0].startswith(
        "error: --design-from: " + message.format(path=path)), err
    assert not out.exists()


def test_check_report_is_the_cli_check(capsys):
    assert solve.main([PROBLEM, *PAPER_SET,
                       "--check", "--set", "design.study=ply_twist"]) == 0
    printed = capsys.readouterr().out
    rotor = rotornlp.load(PROBLEM, PAPER + ["design.study=ply_twist"])
    assert printed == rotor.check_report() + "\n"
    assert "design: study ply_twist" in printed
    wrapped = RotorProblem.from_problem(load_problem(PROBLEM, PAPER + ["design.study=ply_twist"]))
    assert wrapped.check_report() == rotor.check_report()


@pytest.mark.parametrize("kwargs, path", [
    ({"strategy": "nested"}, "strategy"),
    ({"time_limit": 10.0}, "time_limit"),
    ({"strategy": "nested-fd", "time_limit": 0.0}, "time_limit"),
    ({"strategy": "nested-fd", "stability": True, "enforce_stability": True},
     "enforce_stability"),
    ({"enforce_stability": True}, "enforce_stability"),  # without stability=True
    ({"strategy": "nested-exact", "options": {"ipopt.tol": 1e-8}}, "strategy"),
])
def test_optimize_refuses_meaningless_options_before_any_build(kwargs, path):
    rotor = rotornlp.load(PROBLEM, PAPER + ["design.study=ply"])
    with pytest.raises(ProblemError) as info:
        rotor.optimize(**kwargs)
    assert info.value.path == path
    assert rotor.build_counts == {"model": 0, "nlp": 0, "solver": 0}


# ---------------------------------------------------------------------------------------------
# nested strategies: the stability post-check (a real solve)
# ---------------------------------------------------------------------------------------------
def test_nested_cli_gets_the_stability_post_check(tmp_path):
    """Ply-only nested-exact through the CLI: result.json has the SAND post-check's
    "stability" block, and its verdict decides status and exit code (unstable: exit 3,
    status "unstable", the KKT point and design still reported, report and plots written).

    The block must belong to the reported design: the largest real part of the hover and
    cruise collective and cyclic modes, computed here at the stored states of the design
    (no re-analysis), equals the block's. Tolerance: the post-check re-analyzes from those
    states (Newton to the analysis tolerance, ~1e-10 scaled residual), which moves the
    eigenvalues by O(1e-10) relative to the ~1e1 1/s magnitudes; 1e-6 1/s absolute is far
    below the 1e-2 1/s real parts of the critical lag modes and the 1e-3 differences between
    designs a wrong block would show."""
    from rotornlp.model import RotorModel
    from rotornlp.stability import collective_system, cyclic_system, modes

    out = tmp_path / "nested"
    run = subprocess.run([sys.executable, "-m", "rotornlp.solve", PROBLEM, *PAPER_SET,
                          "--out", str(out),
                          "--quiet", "--set", "design.study=ply", "--strategy",
                          "nested-exact"], capture_output=True, text=True, timeout=600)
    assert "Traceback" not in run.stderr, run.stderr
    result = json.loads((out / "result.json").read_text())
    assert result["strategy"] == "nested-exact"
    stability = result["stability"]
    assert isinstance(stability, dict), stability
    assert {"hover", "cruise", "whirl_flutter", "stable", "max_real_part_limit"} <= set(stability)
    limit = stability["max_real_part_limit"]
    worst = max(stability[n]["max_real_part"] for n in ("hover", "cruise"))
    if stability["stable"]:
        assert run.returncode == 0 and result["status"] == "optimal"
        assert worst <= limit and stability["whirl_flutter"]["stable"]
    else:
        assert run.returncode == 3, run.stderr
        assert result["status"] == "unstable"
        assert worst > limit or not stability["whirl_flutter"]["stable"]
        assert "unstable" in result["message"]
    assert result["slsqp"]["success"]
    assert result["kkt"]["scaled"]["stationarity"] <= 1e-6
    assert result["timing"]["stability_s"] > 0
    report = (out / "report.md").read_text()
    assert "## Aeroelastic stability" in report
    # the problem file names modes for frequency placement: report.md lists every one with
    # the distance to the nearest integer per-rev that result.json holds
    placement = stability["frequency_placement"]
    assert placement["modes"]
    assert "Frequency placement (reported, not enforced" in report
    for m in placement["modes"]:
        assert f"| {m['condition']} | {m['name']} | {m['frequency_per_rev']:.3f} |" in report
        assert abs(m["distance_per_rev"] - abs(m["frequency_per_rev"]
                                               - m["nearest_integer_per_rev"])) < 1e-12
    assert (out / "elastic_twist.png").stat().st_size > 0

    problem = load_problem(PROBLEM, PAPER + ["design.study=ply"])
    rotor = RotorProblem.from_problem(problem)
    design = rotor.design_of(result["design"])
    model = RotorModel(problem)
    props = model.blade.properties(design)
    for name in ("hover", "cruise"):
        z = np.asarray(result["states"][name], dtype=float)
        cm = model.conditions[name]
        # the verdict covers every eigenvalue (numerically neutral ones as Re = 0):
        # LinearSystem.info["max_real_part_all"], filled by modes()
        real = -np.inf
        for system in (collective_system, cyclic_system):
            linear = system(cm, z, props.structure, float(props.blade_mass))
            tracked = modes(linear)
            real = max(real, linear.info["max_real_part_all"],
                       max(m["real"] for m in tracked))
        assert real == pytest.approx(stability[name]["max_real_part"], abs=1e-6), name
