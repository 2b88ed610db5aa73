"""The elastic whirl rows of the stability constraint (rotornlp.stability.whirl_constraint).

* The re-trimmed eigenvalue gradient of the coupled elastic-blade / wing modes at two of the
  rows' airspeeds against central finite differences of the whole chain (blade properties,
  whirl trim, sparse eigen-solve) in the ply angle.
* The honesty rule: a constrained optimum whose rows are met at V_req but whose full airspeed
  sweep finds an instability is "unstable", not "optimal".
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from rotornlp.analysis import solve_analysis
from rotornlp.blade import baseline_design, design_with_free, free_vector
from rotornlp.model import RotorModel
from rotornlp.problem import load_problem
from rotornlp.stability import whirl_constraint
from rotornlp.stability.constraint import StabilityConstraint
from rotornlp.stability.whirl_constraint import ElasticWhirlRows

PLY_DEG = 8.5  # the hover-only ply optimum's neighbourhood: the wing chord mode is critical


@pytest.fixture(scope="module")
def ply_problem():
    problem = load_problem("problems/xv15.yaml", ["design.study=ply",
                                                  "whirl_flutter.elastic_constraint=true"])
    model = RotorModel(problem)
    return problem, model, baseline_design(problem)


def _at(problem, model, base, rows, ply_deg):
    design = design_with_free(problem, base, np.array([np.radians(ply_deg)]))
    analysis = solve_analysis(problem, design, model)
    assert analysis.converged
    return design, rows.evaluate(design, analysis)


def test_rows_airspeeds_are_the_sweep_grid_up_to_the_requirement(ply_problem):
    """100, 120, ..., 340 kt (the whirl block's sweep grid below 360 kt) and 360 kt."""
    problem = ply_problem[0]
    speeds = whirl_constraint.airspeeds_kt(problem.whirl_flutter)
    assert speeds == [100.0 + 20.0 * k for k in range(13)] + [360.0]


def test_whirl_eigenvalue_gradient_matches_finite_differences(ply_problem):
    """d lambda / d ply of the least-damped coupled modes at 360 kt (wing chord, wing beam)
    and at 300 kt (one shared gradient build, the airspeed and thrust its extra parameters)
    against central differences with h = 0.0125 deg, each perturbed design re-analysed,
    re-trimmed and its mode found by eigenvector correlation. The central difference's error
    is O(h^2): at 360 kt it falls 12-16x for every 4x smaller h (0.2, 0.05, 0.0125 deg:
    1.8e-3, 1.5e-4, 1.0e-5 relative for the chord mode, 1.0e-2, 1.2e-3, 8.0e-5 for the beam
    mode), so 1e-3 relative is a bound on it with a margin of 10; the trim's residual (1e-10)
    adds ~1e-7. The bilinear form must match the assembled pencil to round-off (consistency
    < 1e-8)."""
    problem, model, base = ply_problem
    speeds = (300.0, 360.0)
    rows = ElasticWhirlRows(problem, model, base, airspeeds=list(speeds))
    design, (entries, check) = _at(problem, model, base, rows, PLY_DEG)
    assert check["requirement_kt"] == problem.whirl_flutter.requirement_kt
    assert sorted(e["airspeed_kt"] for e in check["by_airspeed"]) == list(speeds)
    h_deg = 0.0125
    plus = _at(problem, model, base, rows, PLY_DEG + h_deg)[1][0]
    minus = _at(problem, model, base, rows, PLY_DEG - h_deg)[1][0]
    for speed, count in zip(speeds, (1, 2), strict=True):
        system, modes, z = entries[whirl_constraint.key(speed)]
        worst = sorted(modes, key=lambda m: -m["real"])[:count]
        if speed == 360.0:
            assert {m["type"] for m in worst} == {"wing chord", "wing beam"}
        values = rows.gradient(whirl_constraint.key(speed)).evaluate(
            system, [complex(m["real"], m["imag"]) for m in worst], z,
            free_vector(problem, design))
        for mode, (lam, gradient, consistency) in zip(worst, values, strict=True):
            assert abs(lam - complex(mode["real"], mode["imag"])) < 1e-8 * abs(lam)
            assert consistency < 1e-8
            found = [max(side[whirl_constraint.key(speed)][1],
                         key=lambda m: abs(np.vdot(m["shape"], mode["shape"])))
                     for side in (plus, minus)]
            assert all(abs(np.vdot(f["shape"], mode["shape"])) > 0.99 for f in found)
            fd = (complex(found[0]["real"], found[0]["imag"]) -
                  complex(found[1]["real"], found[1]["imag"])) / (2 * np.radians(h_deg))
            assert abs(fd - gradient[0]) < 1e-3 * abs(gradient[0]), (speed, mode["type"], fd,
                                                                     gradient)


def test_a_failed_sweep_makes_a_constrained_optimum_unstable(ply_problem):
    """_finish("optimal") runs the elastic sweep (verdict): a sweep that finds a mode
    unstable below the requirement turns the status into "unstable" with that reason, and
    the iterate's check is no longer stable; a sweep that passes keeps "optimal"."""
    problem, model, base = ply_problem
    assert whirl_constraint.wanted(problem)
    sand = SimpleNamespace(problem=problem, model=model, base=base)
    method = StabilityConstraint(sand)
    assert method.whirl_rows is not None
    for stable, status in ((False, "unstable"), (True, "optimal")):
        sweep = {"stable": stable, "requirement_kt": 360.0, "critical_mode": "wing chord",
                 "flutter_speed_kt": 340.0, "trim_limit_kt": None}
        method.whirl_rows = SimpleNamespace(verdict=lambda design, analysis, s=sweep: s)
        iterate = SimpleNamespace(result=SimpleNamespace(design=None), analysis=None,
                                  check={"stable": True})
        out = method._finish("optimal", "rows met", iterate, [])
        assert out["status"] == status
        assert iterate.check["stable"] is stable
        assert iterate.check["whirl_flutter_elastic"] is sweep
        if not stable:
            assert "340" in out["reason"] and "wing chord" in out["reason"]
