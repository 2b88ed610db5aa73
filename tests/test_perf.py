"""The job benchmark's helpers (rotornlp.perf) and the benchmark dispatcher's --help; no
timing is asserted (speed claims come from ``python -m rotornlp.bench``)."""

from __future__ import annotations

import numpy as np
import pytest

from rotornlp import bench
from rotornlp.perf import refined_document, run_case
from rotornlp.problem import load_problem, read_document

PROBLEM = "problems/xv15.yaml"


def test_bench_help_lists_the_benchmarks(capsys):
    with pytest.raises(SystemExit) as exit_info:
        bench.main(["--help"])
    assert exit_info.value.code == 0
    text = capsys.readouterr().out
    assert all(name in text for name in bench.BENCHMARKS)


def test_refined_document_interpolates_per_element_data():
    """At the same element count the document is unchanged; at 24 elements every per-element
    list has 24 entries, linear data stays linear (the box width of the baseline is constant
    outboard of element 3, so its interpolation is that constant there), and the problem
    validates with 1 + 6 * 24 design variables in the full study."""
    document = read_document(PROBLEM)
    assert refined_document(document, 12) == document
    fine = refined_document(document, 24)
    width = np.asarray(fine["section"]["box"]["width_m"])
    assert width.shape == (24,)
    assert np.allclose(width[6:], 0.1067, rtol=0, atol=1e-12)
    assert fine["blade"]["twist"] == document["blade"]["twist"]  # an r_R table, untouched
    problem = load_problem(fine, ["design.study=all"])
    assert problem.n_elements == 24 and problem.design.n_design == 1 + 6 * 24


def test_run_case_reports_exit_status_and_memory():
    case = run_case(["rotornlp.solve", "--help"])
    assert case["exit"] == 0 and case["peak_rss_MB"] > 1.0 and case["wall_s"] > 0.0
    bad = run_case(["rotornlp.solve", "no_such_problem.yaml", "--check"])
    assert bad["exit"] == 2  # bad input: one line, exit 2
