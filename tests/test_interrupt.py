"""Ctrl-C and failed runs as a user meets them (issue 17): a real optimization in a child
process, SIGINT sent while Ipopt iterates; a failed solve into a folder holding a result.

Asserted: exit status 130, exactly one stderr line after the progress lines ("interrupted"),
no traceback, and the earlier result folder byte for byte as it was (every file's bytes and
the set of names)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = str(ROOT / "problems" / "xv15.yaml")
FAST = ["--set", "inflow.radial_states=6", "--set", "design.study=ply"]
pytestmark = pytest.mark.slow  # real optimizations in child processes (minutes)


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _snapshot(folder: Path) -> dict:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


@pytest.fixture(scope="module")
def earlier(tmp_path_factory) -> Path:
    """A folder with a complete earlier run (the ply study, no stability post-check)."""
    out = tmp_path_factory.mktemp("earlier") / "opt"
    done = subprocess.run([sys.executable, "-m", "rotornlp.solve", PROBLEM, *FAST,
                           "--no-stability", "--quiet", "--out", str(out)], cwd=ROOT,
                          env=_env(), capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert {"result.json", "report.md", "inflow.png", "elastic_twist.png"} <= set(
        p.name for p in out.iterdir())
    return out


def _interrupt_when(out: Path, marker: str, extra=()) -> subprocess.CompletedProcess:
    """Start the 73-variable main job into ``out``, SIGINT once ``marker`` is on stderr."""
    proc = subprocess.Popen([sys.executable, "-m", "rotornlp.solve", PROBLEM,
                             "--set", "inflow.radial_states=6", *extra, "--out", str(out)],
                            cwd=ROOT, env=_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    lines = []
    deadline = time.monotonic() + 600
    for line in proc.stderr:
        lines.append(line)
        if marker in line:
            proc.send_signal(signal.SIGINT)
            break
        assert time.monotonic() < deadline, "the run never reached " + marker
    rest_out, rest_err = proc.communicate(timeout=120)
    return subprocess.CompletedProcess(proc.args, proc.returncode, rest_out,
                                       "".join(lines) + rest_err)


def _assert_interrupted(done, marker):
    err = done.stderr
    assert done.returncode == 130, err
    assert "Traceback" not in err and "Error" not in err, err
    after = err.split(marker, 1)[1].splitlines()[1:]
    # what follows the marker line: at most the lines of the iteration in flight, then one
    # "interrupted" as the last line
    assert err.strip().splitlines()[-1] == "interrupted", err
    assert sum(1 for line in after if line.strip() == "interrupted") == 1


def test_sigint_inside_ipopt_keeps_earlier_result(earlier):
    before = _snapshot(earlier)
    done = _interrupt_when(earlier, "Ipopt    3 ")
    _assert_interrupted(done, "Ipopt    3 ")
    assert _snapshot(earlier) == before  # byte for byte, same file names
    assert not [p for p in earlier.parent.iterdir() if p.name.startswith(".opt.")]


def test_sigint_in_setup_is_clean(tmp_path):
    """Ctrl-C before Ipopt starts (graph build / baseline analysis)."""
    out = tmp_path / "opt"
    done = _interrupt_when(out, "set-up: CasADi graphs")
    assert done.returncode == 130, done.stderr
    assert "Traceback" not in done.stderr
    assert done.stderr.strip().splitlines()[-1] == "interrupted"
    assert not out.exists() or not any(out.iterdir())


def test_failed_solve_keeps_earlier_result(earlier, tmp_path):
    """max_iter 2: Ipopt stops at its iteration limit (status failed): the earlier result
    and its report and plots stay, the attempt is failed_attempt.json, marked as such."""
    before = _snapshot(earlier)
    done = subprocess.run([sys.executable, "-m", "rotornlp.solve", PROBLEM, *FAST,
                           "--set", "solver.ipopt.max_iter=2", "--quiet", "--no-stability",
                           "--out", str(earlier)], cwd=ROOT, env=_env(),
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 3, done.stderr
    assert "Traceback" not in done.stderr
    now = _snapshot(earlier)
    attempt = now.pop("failed_attempt.json")
    assert now == before
    data = json.loads(attempt)
    assert data["status"] == "failed" and "not a result" in data["note"]
    assert "failed_attempt.json" in done.stdout and "kept" in done.stderr
    # a failed solve into an empty folder: result.json only, no report or plots
    fresh = tmp_path / "fresh"
    subprocess.run([sys.executable, "-m", "rotornlp.solve", PROBLEM, *FAST,
                    "--set", "solver.ipopt.max_iter=2", "--quiet", "--no-stability",
                    "--out", str(fresh)], cwd=ROOT, env=_env(), capture_output=True,
                   timeout=600, check=False)
    assert sorted(p.name for p in fresh.iterdir()) == ["result.json"]


def test_sigint_in_stability_post_check(tmp_path):
    """Ctrl-C during the stability post-check (after a converged Ipopt solve)."""
    out = tmp_path / "opt"
    marker = "stability: hover"
    done = _interrupt_when(out, marker, ["--set", "design.study=ply"])
    _assert_interrupted(done, marker)
    assert not out.exists() or not any(out.iterdir())


def test_report_of_a_real_optimum_matches_its_result(earlier):
    """report.md of a real optimum (the ply study): the design table, the spanwise Tsai-Wu
    and the warnings are those of result.json; the largest Tsai-Wu index of the spanwise
    table equals the NLP's constrained block (every element by default; same point, two
    evaluations: the NLP's g vector and SandProblem.tsai_wu_spanwise; agreement to rounding,
    1e-9 relative)."""
    data = json.loads((earlier / "result.json").read_text())
    report = (earlier / "report.md").read_text()
    design = data["design"]
    for i in range(len(design["twist_deg"])):
        assert (f"| {i} | {data['geometry']['r_R'][i]:.4f} | {design['twist_deg'][i]:.3f} | "
                f"{1e3 * design['box_width_m'][i]:.2f} |") in report
    for name in ("hover", "cruise"):
        spanwise = data["conditions"][name]["tsai_wu_max"]
        row = data["constraints"][f"tsai_wu_{name}"]["value"]
        assert max(spanwise) == pytest.approx(row, rel=1e-9)
        assert len(spanwise) == len(design["twist_deg"])
    for text in data["warnings"]:
        assert f"- {text}" in report
    assert (earlier / "design.png").stat().st_size > 10_000


def test_deferred_interrupt_raises_at_the_next_boundary_only():
    """Ctrl-C inside deferred_interrupt (the SAND optimization's guard): no exception where
    it arrives (inside CasADi it could be lost), KeyboardInterrupt at check_interrupt; one
    arriving after the last check is raised when the block ends; outside, nothing pending."""
    from rotornlp.ipopt_monitor import check_interrupt, deferred_interrupt

    before = signal.getsignal(signal.SIGINT)  # SIG_IGN in a background job of a script
    reached = []
    with pytest.raises(KeyboardInterrupt), deferred_interrupt():
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)  # the handler runs at the next bytecode boundary
        reached.append("after the signal")  # deferred: not raised here
        check_interrupt()
        reached.append("after the check")  # not reached
    assert reached == ["after the signal"]
    with pytest.raises(KeyboardInterrupt), deferred_interrupt():
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)
        reached.append("end of block")
    assert reached[-1] == "end of block"
    check_interrupt()  # nothing pending outside the block
    assert signal.getsignal(signal.SIGINT) is before  # the handler restored
