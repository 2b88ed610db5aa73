"""Issue 14: the sequential stability constraint with the certified-termination test, one
case per call (from the repository root):
    python tools/measure_stability_termination.py STUDY LIMIT DAMPING_RATIO > out.json
(JSON on stdout: status, NLP solves, objective, real parts, KKT, the history with step and
trust-region activity). results/stability_termination_ply_twist.json is ply_twist -0.05 0.01
(a measurement record, not a results page: no markdown is rendered from it)."""
import json
import sys
import time

from rotornlp.blade import ply_angle_deg
from rotornlp.nlp import SandProblem
from rotornlp.problem import load_problem
from rotornlp.stability.constraint import post_check, rows_needed


def main() -> None:
    study, limit, damping = sys.argv[1], float(sys.argv[2]), sys.argv[3]
    over = [f"design.study={study}", f"constraints.stability.max_real_part={limit}",
            f"constraints.stability.structural_damping.damping_ratio={damping}"]
    t0 = time.perf_counter()
    problem = load_problem("problems/xv15.yaml", over)
    sand = SandProblem(problem, linear_design_rows=rows_needed(problem))
    w0, _ = sand.start_from_analysis()
    first = sand.solve(w0)
    final, info = post_check(sand, first, enforce=True, quiet=False)
    block = info["stability_constraint"] or {}
    out = {"study": study, "limit": limit, "damping_ratio": float(damping),
           "seconds": time.perf_counter() - t0,
           "status": block.get("status", "optimal (stable without rows)"),
           "reason": block.get("reason"), "nlp_solves": block.get("nlp_solves", 0),
           "unconstrained_objective": first.objective,
           "objective": final.objective, "ply_deg": ply_angle_deg(final.design.ply_angle),
           "max_real_part": {n: info["stability"][n]["max_real_part"] for n in ("hover", "cruise")},
           "whirl_kt": info["stability"]["whirl_flutter"]["flutter_speed_kt"],
           "kkt_scaled": final.kkt["scaled"],
           "history": [{k: h.get(k) for k in ("iteration", "accepted", "max_real_part", "objective",
                                              "trust_radius", "step", "trust_region_active",
                                              "kkt_within", "note")}
                       for h in block.get("history", [])]}
    print(json.dumps(out, indent=1, default=float))


if __name__ == "__main__":
    main()
