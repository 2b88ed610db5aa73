"""Sweeps (rotornlp.sweep): the grid, the command line on a 2-process Dask LocalCluster, failed
points kept with their status, outputs and progress.

The sweep runs analyses of the XV-15 problem with 6 Peters-He states (speed; the engine does
not depend on it). Its converged rows are checked against the same analyses solved in this
process by rotornlp.api, so the distributed path (YAML shipped, problem rebuilt on the worker,
results gathered in grid order) is compared with the serial one.
"""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys

import pytest
from paper_model import PAPER_PROBLEM, PAPER_SET

import rotornlp
from rotornlp.errors import ProblemError
from rotornlp.sweep import grid, parse_values, run_point

#: the paper's section model (thin airfoil, eq. 12/27): this module checks numbers of that model
#: (problems/xv15.yaml defaults to airfoil.model: section_data)
PAPER = list(PAPER_PROBLEM)

PROBLEM = "problems/xv15.yaml"


def test_values_and_grid():
    assert parse_values("-40:20:4") == [-40.0, -20.0, 0.0, 20.0]
    assert parse_values("0.1,0.2,true") == [0.1, 0.2, True]
    assert parse_values("7") == [7]
    for bad in ("1:2", "a:b:3", "0:1:0"):
        with pytest.raises(ProblemError):
            parse_values(bad)
    points = grid({"a": [1, 2], "b": [10, 20, 30]})
    assert len(points) == 6 and points[0] == {"a": 1, "b": 10} and points[-1] == {"a": 2, "b": 30}
    zipped = grid({"a": [0, 0.5, 1], "b": [1, 0.5, 0]}, zip_params=True)
    assert zipped == [{"a": 0, "b": 1}, {"a": 0.5, "b": 0.5}, {"a": 1, "b": 0}]
    with pytest.raises(ProblemError):
        grid({"a": [1, 2], "b": [1]}, zip_params=True)


def test_a_failing_point_is_a_row_not_an_exception():
    text = open(PROBLEM, encoding="utf-8").read()
    payload = {"yaml": text, "overrides": PAPER, "optimize": False, "source": PROBLEM}
    row = run_point(payload, 4, {"inflow.radial_states": 0})
    assert row["index"] == 4 and row["status"] == "error"
    assert row["message"].startswith("inflow.radial_states")
    assert row["inflow.radial_states"] == 0


def test_bad_command_lines_exit_2_before_anything_runs(tmp_path):
    for args in (["--param", "a.b"], ["--param", "conditions.hover.rmp", "--values", "1:2:2"],
                 ["--param", "section.layup.ply_angle_deg", "--values", "1:2"]):
        run = subprocess.run([sys.executable, "-m", "rotornlp.sweep", PROBLEM, *PAPER_SET,
                              *args, "--out",
                              str(tmp_path / "x")], capture_output=True, text=True, timeout=60)
        assert run.returncode == 2, run.stderr
        assert run.stderr.startswith("error: ") and len(run.stderr.strip().splitlines()) == 1
        assert "Traceback" not in run.stderr
    assert not (tmp_path / "x").exists()


def test_sweep_on_a_local_cluster_keeps_failed_points(tmp_path):
    out = tmp_path / "sweep"
    run = subprocess.run(
        [sys.executable, "-m", "rotornlp.sweep", PROBLEM, *PAPER_SET,
         "--set", "inflow.radial_states=6",
         "--param", "section.layup.ply_angle_deg", "--values", "-10,20,100", "--workers", "2",
         "--out", str(out)], capture_output=True, text=True, timeout=600)
    # one point (a 100 deg ply angle) is bad input: exit 3, the point is in the table
    assert run.returncode == 3, run.stderr
    assert "3/3 points, 1 failed" in run.stderr  # the progress bar
    data = json.loads((out / "sweep.json").read_text())
    assert data["settings"]["workers"] == 2 and data["settings"]["mode"] == "analysis"
    rows = data["rows"]
    assert [r["section.layup.ply_angle_deg"] for r in rows] == [-10, 20, 100]
    assert [r["status"] for r in rows] == ["converged", "converged", "error"]
    assert rows[2]["message"].startswith("section.layup.ply_angle_deg")
    with (out / "sweep.csv").open() as handle:
        table = list(csv.DictReader(handle))
    assert [t["status"] for t in table] == ["converged", "converged", "error"]
    assert (out / "sweep.png").stat().st_size > 0
    # the distributed rows equal the serial analyses of the same designs
    rotor = rotornlp.load(PROBLEM, PAPER + ["inflow.radial_states=6"])
    for row in rows[:2]:
        rotor["section.layup.ply_angle_deg"] = row["section.layup.ply_angle_deg"]
        serial = rotor.analyze()
        assert row["objective"] == pytest.approx(serial.objective, rel=1e-12)
        assert row["hover.figure_of_merit"] == pytest.approx(
            serial.conditions["hover"]["figure_of_merit"], rel=1e-12)
        assert row["cruise.tip_elastic_twist_deg"] == pytest.approx(
            serial.conditions["cruise"]["tip_elastic_twist_deg"], rel=1e-9)
    # the ply angle twists the blade: the two converged points differ
    assert rows[0]["cruise.tip_elastic_twist_deg"] != pytest.approx(
        rows[1]["cruise.tip_elastic_twist_deg"], rel=1e-3)


def test_sweep_sends_points_to_a_running_scheduler(tmp_path):
    """--scheduler ADDRESS: the points go to an existing cluster (here one started by the test,
    one worker process), which the sweep leaves running."""
    from distributed import Client

    from rotornlp.sweep import start_cluster

    environment = dict(os.environ)
    cluster = start_cluster(1)
    try:
        # Dask's worker settings (OPENBLAS_NUM_THREADS=1, ...) do not leak into this process
        assert dict(os.environ) == environment
        out = tmp_path / "remote"
        run = subprocess.run(
            [sys.executable, "-m", "rotornlp.sweep", PROBLEM, *PAPER_SET,
             "--set", "inflow.radial_states=6",
             "--param", "section.layup.ply_angle_deg", "--values", "5", "--scheduler",
             cluster.scheduler_address, "--quiet", "--out", str(out)],
            capture_output=True, text=True, timeout=600)
        assert run.returncode == 0, run.stderr
        assert run.stderr == ""  # --quiet: no progress bar
        data = json.loads((out / "sweep.json").read_text())
        assert data["settings"]["scheduler"] == cluster.scheduler_address
        assert data["settings"]["workers"] == 1
        assert [r["status"] for r in data["rows"]] == ["converged"]
        # the worker that solved it belongs to this cluster, which is still up
        with Client(cluster) as client:
            pids = set(client.run(os.getpid).values())
        assert data["rows"][0]["worker_pid"] in pids
    finally:
        cluster.close()
