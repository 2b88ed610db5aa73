"""Write the C81 tables of the XV-15 sections (problems/airfoils/xv15_<section>.c81) from the
section-data model of problems/xv15.yaml (airfoil.section_data), the shipped example of the
C81 path (airfoil.model: c81) and its test data.

    python tools/write_c81.py

Grid: 73 angles (-180..180 deg: 10 deg steps beyond +-30, 5 deg to +-20, 1 deg through the
stall range -18..18) by 14 Mach numbers (0 to 0.95). The model is evaluated with its Mach cap
lifted to 0.99 so that each column is the model at that Mach number (to 2e-4 at M 0.95); the
C81 path applies the problem's own smooth cap (0.95) when it reads the table.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from rotornlp.aero.c81 import C81Block, C81Table, write_c81  # noqa: E402
from rotornlp.aero.sections import coefficient_function  # noqa: E402
from rotornlp.problem import load_problem  # noqa: E402

ALPHA_DEG = np.concatenate([np.arange(-180, -29, 10), [-25, -20], np.arange(-18, 19, 1),
                            [20, 25], np.arange(30, 181, 10)]).astype(float)
MACH = np.array([0.0, 0.2, 0.3, 0.4, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9, 0.95])


def file_name(section: str) -> str:
    return "xv15_" + section.replace("(", "").replace(")", "") + ".c81"


def table_of(coeffs) -> C81Table:
    f = coefficient_function(coeffs, mach_cap=0.99).map(ALPHA_DEG.size * MACH.size)
    a, m = np.meshgrid(np.radians(ALPHA_DEG), MACH, indexing="ij")
    cl, cd, cm = (np.asarray(v).reshape(a.shape, order="F") for v in f(a.ravel(order="F"),
                                                                        m.ravel(order="F")))
    blocks = [C81Block(MACH.copy(), ALPHA_DEG.copy(), np.round(v, 4)) for v in (cl, cd, cm)]
    return C81Table(f"NACA {coeffs.name} rotornlp", *blocks)


def main():
    problem = load_problem(ROOT / "problems" / "xv15.yaml", ["airfoil.model=section_data"])
    out = ROOT / "problems" / "airfoils"
    out.mkdir(exist_ok=True)
    for s in problem.airfoil.sections:
        path = out / file_name(s.name)
        write_c81(path, table_of(s))
        print(f"written: {path.relative_to(ROOT)} (t/c {s.t_c:g})")


if __name__ == "__main__":
    main()
