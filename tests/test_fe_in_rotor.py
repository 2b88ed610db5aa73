"""The finite-element section model inside the rotor analysis and the SAND problem."""

from __future__ import annotations

import numpy as np
import pytest
from paper_model import PAPER_PROBLEM

from rotornlp.analysis import solve_analysis
from rotornlp.errors import ProblemError
from rotornlp.problem import load_problem

#: the paper's section model (thin airfoil, eq. 12/27): this module checks numbers of that model
#: (problems/xv15.yaml defaults to airfoil.model: section_data)
PAPER = list(PAPER_PROBLEM)

PROBLEM = "problems/xv15.yaml"


def test_pretwist_needs_the_fe_section_model():
    with pytest.raises(ProblemError) as err:
        load_problem(PROBLEM, overrides=PAPER + ["section.pretwist_in_section=true"])
    assert err.value.path == "section.pretwist_in_section"


def test_fe_sections_change_the_blade_by_the_thin_wall_error_only():
    thin = solve_analysis(load_problem(PROBLEM, PAPER))
    fe = solve_analysis(load_problem(PROBLEM, overrides=PAPER + ["section.model=fe",
                                                        "section.fe_mesh=crude"]))
    assert thin.converged and fe.converged
    # the crude FE mesh (the paper's 2x1 elements per wall) is itself up to 4.7% off the
    # converged FE stiffness and the thin-wall closed form is 1-3% off it in GJ
    # (tests/test_section_fe_*), so beta_14 agrees within 6% ...
    beta_thin = np.asarray(thin.blade["beta_14"])
    beta_fe = np.asarray(fe.blade["beta_14"])
    assert np.allclose(beta_fe, beta_thin, rtol=0.06)
    assert not np.allclose(beta_fe, beta_thin, rtol=1e-6)
    # ... and the performance moves by less than the elastic-twist sensitivity allows:
    # d F_M / d(tip twist) ~ 0.003/deg near the baseline (results/ply_sweep.json), tip twist
    # changes < 0.3 deg, so |dF_M| < 1e-3
    for name in ("hover", "cruise"):
        assert abs(fe.conditions[name].outputs["metric"] -
                   thin.conditions[name].outputs["metric"]) < 1e-3
