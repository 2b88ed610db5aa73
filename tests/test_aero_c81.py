"""C81 tables (rotornlp.aero.c81): format round trip, interpolant at the nodes, derivatives,
malformed files, and the c81 path of the rotor against the section-data model it was written
from."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from rotornlp.aero.c81 import C81Error, read_c81, write_c81
from rotornlp.aero.sections import coefficient_function
from rotornlp.errors import ProblemError
from rotornlp.problem import load_problem

ROOT = Path(__file__).resolve().parents[1]
PROBLEM = ROOT / "problems" / "xv15.yaml"
SHIPPED = ROOT / "problems" / "airfoils" / "xv15_64-1.512.c81"


def test_shipped_file_is_the_section_data_at_its_nodes():
    # the shipped table, written by tools/write_c81.py, holds the section model to its 4
    # printed decimals (5e-5) at every node (the model evaluated with the Mach cap 0.99:
    # it differs from the cap-free model by < 2e-4 at M 0.95, by < 1e-10 below M 0.9)
    table = read_c81(SHIPPED)
    assert table.cl.values.shape == (73, 14) and table.cl.mach[-1] == 0.95
    problem = load_problem(PROBLEM, ["airfoil.model=section_data"])
    s = next(s for s in problem.airfoil.sections if s.name == "64-(1.5)12")
    f = coefficient_function(s, mach_cap=0.99)
    for k in (0, 20, 36, 40, 55, 72):
        for j in (0, 4, 9, 12):
            alpha = np.radians(table.cl.alpha_deg[k])
            cl, cd, cm = (float(v) for v in f(alpha, table.cl.mach[j]))
            assert table.cl.values[k, j] == pytest.approx(cl, abs=5.1e-5)
            assert table.cd.values[k, j] == pytest.approx(cd, abs=5.1e-5)
            assert table.cm.values[k, j] == pytest.approx(cm, abs=5.1e-5)


def test_round_trip(tmp_path):
    table = read_c81(SHIPPED)
    path = tmp_path / "copy.c81"
    write_c81(path, table)
    again = read_c81(path)
    assert again.name == table.name
    for a, b in ((table.cl, again.cl), (table.cd, again.cd), (table.cm, again.cm)):
        assert np.array_equal(a.mach, b.mach) and np.array_equal(a.alpha_deg, b.alpha_deg)
        assert np.array_equal(a.values, b.values)  # 4 decimals written, read back exactly
    assert path.read_text() == SHIPPED.read_text()


def test_interpolant_reproduces_the_table_and_its_derivatives_match_fd():
    table = read_c81(SHIPPED)
    f_cl, f_cd, f_cm = table.interpolants()
    for f, block in ((f_cl, table.cl), (f_cd, table.cd), (f_cm, table.cm)):
        for k in range(0, 73, 6):
            for j in range(14):
                x = [np.radians(block.alpha_deg[k]), block.mach[j]]
                # an interpolating spline: exact at the nodes to round-off
                assert float(f(x)) == pytest.approx(block.values[k, j], abs=1e-10)
    x = ca.MX.sym("x", 2)
    grad = ca.Function("g", [x], [ca.gradient(f_cd(x), x), ca.hessian(f_cd(x), x)[0]])
    for point in ([0.05, 0.62], [0.25, 0.81], [-2.0, 0.3]):
        g, h = (np.asarray(v) for v in grad(point))
        for i in range(2):
            step = np.zeros(2)
            step[i] = 1e-6
            fd = (float(f_cd(np.add(point, step))) - float(f_cd(np.subtract(point, step)))) / 2e-6
            # cubic spline: truncation step^2 |f'''| ~ 1e-12 * 1e2; round-off 1e-16/1e-6
            assert g[i, 0] == pytest.approx(fd, abs=1e-7)
            fd_h = (np.asarray(grad(np.add(point, step))[0]) -
                    np.asarray(grad(np.subtract(point, step))[0])).ravel() / 2e-6
            assert np.allclose(h[:, i], fd_h, atol=1e-5 * (1 + np.max(np.abs(h))))


@pytest.mark.parametrize("line, edit, message", [
    (0, lambda s: s[:30] + "1x" + s[32:], r"bad\.c81:1: header columns 31-32"),
    (5, lambda s: s[:10] + "abc" + s[13:], r"bad\.c81:6: expected a number in columns 8-14"),
    (None, None, r"bad\.c81:\d+: file ends inside the CM table"),
])
def test_malformed_file_one_line_error_with_file_and_line(tmp_path, line, edit, message):
    lines = SHIPPED.read_text().splitlines()
    if line is None:
        lines = lines[:-3]
    else:
        lines[line] = edit(lines[line])
    path = tmp_path / "bad.c81"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(C81Error, match=message) as info:
        read_c81(path)
    assert "\n" not in str(info.value)


def test_bad_c81_input_in_the_problem_is_one_line_exit_2(tmp_path):
    with pytest.raises(ProblemError, match=r"airfoil\.c81\.tables\.0\.file: no such file"):
        load_problem(PROBLEM, ["airfoil.model=c81",
                               "airfoil.c81.tables=[{t_c: 0.1, file: nowhere.c81}]"])
    bad = tmp_path / "p.yaml"
    (tmp_path / "t.c81").write_text("too short\n")
    bad.write_text(PROBLEM.read_text())
    run = subprocess.run([sys.executable, "-m", "rotornlp.solve", str(bad), "--check",
                          "--set", "airfoil.model=c81",
                          "--set", "airfoil.c81.tables=[{t_c: 0.1, file: t.c81}]"],
                         capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert run.returncode == 2
    assert "Traceback" not in run.stderr
    assert len(run.stderr.strip().splitlines()) == 1 and "t.c81:1" in run.stderr
