"""Independent KKT certificate of a returned NLP point (not Ipopt's own error measures).

With CasADi's sign convention a KKT point of  min f(w)  s.t.  lbg <= g(w) <= ubg,
lbw <= w <= ubw  satisfies

    stationarity        grad f + J_g^T lam_g + lam_x = 0
    primal feasibility  lbg <= g <= ubg,  lbw <= w <= ubw
    dual feasibility    lam > 0 only where the upper bound is active, lam < 0 only at the
                        lower bound (checked as the sign-wrong part of each multiplier)
    complementarity     lam_i * (distance of row i to the bound its sign selects) = 0

Everything is recomputed here from (w, lam_g, lam_x) with fresh CasADi evaluations of
grad f and J_g^T lam_g. "scaled" is the NLP as Ipopt saw it (unknowns and rows O(1));
"unscaled" expresses the same residuals in SI: the stationarity of variable i divided by its
scale, a row's infeasibility multiplied by its row scale.
"""

from __future__ import annotations

import numpy as np


def _complementarity(values, lower, upper, lam):
    """max |lam_i| * gap_i, the gap to the bound selected by the sign of lam_i."""
    values, lower, upper, lam = (np.asarray(v, dtype=float) for v in (values, lower, upper, lam))
    gap_upper = np.where(np.isfinite(upper), upper - values, np.inf)
    gap_lower = np.where(np.isfinite(lower), values - lower, np.inf)
    gap = np.where(lam > 0, gap_upper, np.where(lam < 0, gap_lower, 0.0))
    gap = np.where(np.isfinite(gap), np.abs(gap), np.inf)
    prod = np.abs(lam) * gap
    prod = np.where(lam == 0, 0.0, prod)
    return float(np.max(prod)) if prod.size else 0.0, prod


def _infeasibility(values, lower, upper):
    values = np.asarray(values, dtype=float)
    viol = np.maximum(np.maximum(lower - values, values - upper), 0.0)
    return viol


def certificate(nlp, w, lam_g, lam_x, lbw, ubw) -> dict:
    """KKT residuals of the SandProblem ``nlp`` at (w, lam_g, lam_x); see module docstring."""
    w = np.asarray(w, dtype=float)
    grad_f, jt_lam, g = (np.array(v).ravel() for v in nlp.kkt_functions(w, lam_g))
    stationarity_vec = grad_f + jt_lam + np.asarray(lam_x, dtype=float)
    g_viol = _infeasibility(g, nlp.lbg, nlp.ubg)
    w_viol = _infeasibility(w, lbw, ubw)
    comp_g, _ = _complementarity(g, nlp.lbg, nlp.ubg, lam_g)
    comp_w, _ = _complementarity(w, lbw, ubw, lam_x)
    # dual feasibility: a positive multiplier on a row without an upper bound (or negative
    # without a lower bound) is sign-wrong
    def sign_wrong(lam, lower, upper):
        lam = np.asarray(lam, dtype=float)
        bad_pos = np.where(~np.isfinite(upper) & (lam > 0), lam, 0.0)
        bad_neg = np.where(~np.isfinite(lower) & (lam < 0), -lam, 0.0)
        both = np.concatenate([bad_pos, bad_neg])
        return float(np.max(both)) if both.size else 0.0

    dual = max(sign_wrong(lam_g, nlp.lbg, nlp.ubg), sign_wrong(lam_x, lbw, ubw))
    x_scale = getattr(nlp, "w_scale", None)
    if x_scale is None:
        x_scale = np.concatenate([nlp.d_scale] + [nlp.z_scales[n] for n in nlp.condition_names])
    scaled = {
        "stationarity": float(np.max(np.abs(stationarity_vec))) if w.size else 0.0,
        "primal_infeasibility": float(max(np.max(g_viol, initial=0.0),
                                          np.max(w_viol, initial=0.0))),
        "constraint_infeasibility": float(np.max(g_viol, initial=0.0)),
        "bound_infeasibility": float(np.max(w_viol, initial=0.0)),
        "complementarity": float(max(comp_g, comp_w)),
        "dual_infeasibility": dual,
    }
    unscaled_g = g_viol * nlp.g_scale
    return {
        "stationarity": float(np.max(np.abs(stationarity_vec / x_scale))),
        "primal_infeasibility": float(max(np.max(unscaled_g, initial=0.0),
                                          np.max(w_viol * x_scale, initial=0.0))),
        "complementarity": scaled["complementarity"],
        "dual_infeasibility": dual,
        "objective_gradient_norm": float(np.max(np.abs(grad_f))) if w.size else 0.0,
        "scaled": scaled,
        "note": "unscaled: stationarity per SI unit of each variable, infeasibility in SI "
                "units of each row; complementarity is invariant to the scaling",
    }


def within(kkt: dict, stationarity=1e-6, feasibility=1e-8, complementarity=1e-8) -> bool:
    """The CI gate: scaled stationarity, feasibility and complementarity within tolerance."""
    s = kkt["scaled"]
    return (s["stationarity"] <= stationarity and s["primal_infeasibility"] <= feasibility
            and s["complementarity"] <= complementarity and s["dual_infeasibility"] <= 1e-12)
