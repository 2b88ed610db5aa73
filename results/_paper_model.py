"""The paper's model as posed, one switch away from the new default (issue 13).

``--paper-model`` on a results script adds ``PAPER_MODEL_OVERRIDES`` to every problem it
loads and writes into ``results/paper_model/``: the thin airfoil, no tip loss, the box built
with the NACA 4-digit envelope and its fixed-mass calibration (rotornlp.paper_model, the
problem file before issue 13), the Tsai-Wu criterion at the root only (the paper checks the
root), no design guards and no structural damping (the paper has neither). The JSON in
results/paper_model/ are the stored runs of the paper's model; results/<name>.json the new
default.
"""

from __future__ import annotations

from pathlib import Path

from rotornlp.paper_model import PROBLEM_OVERRIDES
from rotornlp.problem import load_problem as _load_problem

HERE = Path(__file__).resolve().parent
PAPER_MODEL_DIR = HERE / "paper_model"
# the paper's model and constraints as posed (rotornlp.paper_model; --paper-model of
# python -m rotornlp.solve)
PAPER_MODEL_OVERRIDES = list(PROBLEM_OVERRIDES)

# Overrides of the studies with the box fixed (ply angle, ply + twist, the layup families,
# rotor speed). None now: problems/xv15.yaml's torsion guard is 2.5/rev, which the baseline box
# meets (2.69/rev hover). The stored fixed-box studies were made when the guard was 3.0/rev and
# kept it in cruise only ("constraints.torsion_frequency_min_per_rev={cruise: 3.0}", in their
# JSON's overrides); the hover estimate of the baseline box was below 3/rev.
FIXED_BOX_OVERRIDES: list[str] = []


def split_paper_model(argv) -> tuple[bool, list[str]]:
    """(--paper-model given, the other options)."""
    argv = list(argv)
    return "--paper-model" in argv, [a for a in argv if a != "--paper-model"]


def model_record(paper_model: bool, overrides=None) -> dict:
    """The ``model`` block a study JSON carries: which model made it (a stored JSON without
    one was made with the paper's model, before issue 13) and the overrides of all its runs
    (default: PAPER_MODEL_OVERRIDES for the paper's model, none for the new default)."""
    if overrides is None:
        overrides = PAPER_MODEL_OVERRIDES if paper_model else []
    return {"name": "paper_model" if paper_model else "new_default",
            "overrides": list(overrides)}


def model_name(record) -> str:
    """``new_default`` or ``paper_model`` of a JSON dict (its ``model`` block, else the
    paper's model: the JSON stored before issue 13)."""
    block = record.get("model") if isinstance(record, dict) else None
    return block["name"] if isinstance(block, dict) and "name" in block else "paper_model"


class StudyModel:
    """The model every run of a study script uses: ``overrides`` (the script's compute sets
    them in place: PAPER_MODEL_OVERRIDES for ``--paper-model``, else none) before each run's
    own overrides in ``load_problem``. A script keeps one at module level: ``MODEL = StudyModel()``,
    ``MODEL_OVERRIDES = MODEL.overrides`` (the same list), ``load_problem =
    MODEL.load_problem``."""

    def __init__(self):
        self.overrides: list[str] = []

    def load_problem(self, source, overrides=()):
        """rotornlp.problem.load_problem with the study's model overrides first."""
        return _load_problem(source, [*self.overrides, *overrides])
