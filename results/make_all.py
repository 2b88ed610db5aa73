"""Regenerate every result of results/ (results/README.md), in dependency order.

    python results/make_all.py            # everything: compute, then render (hours)
    python results/make_all.py --quick    # the quick subset into out/results_quick (minutes)
    python results/make_all.py --render   # every .md from the stored JSON (seconds)
    python results/make_all.py --only make_results make_stability   # some scripts

Each script follows the convention of results/_pipeline.py (compute -> JSON, render -> md);
every step prints a progress line with the time it took. ``--quick`` runs the compute step of
the scripts that define ``QUICK = True`` with ``quick=True`` (few points, one study) into
another directory, so that the stored results are never overwritten by a subset, and renders
their pages there (an input they did not recompute, such as paper_values.json, is read from
results/).
A script found in results/ but not in ORDER (a new one) runs after the ordered ones, before
the pages assembled from several studies.
"""

from __future__ import annotations

import argparse
import importlib.util
import subprocess
import sys
import time
from pathlib import Path

import _pipeline

HERE = Path(__file__).resolve().parent
QUICK_OUT = HERE.parent / "out" / "results_quick"

# dependency order: a script reads only the JSON of scripts before it
ORDER = (
    "make_results",                # baseline.json, ply_sweep.json, sand_studies.json
    "make_stability",              # reads sand_studies.json
    "make_stability_constrained",
    "make_stability_fan",          # reads stability_constrained.json
    "make_stability_all",          # reads stability_constrained.json
    "make_couplings",
    "make_rotor_speed",
    "make_hover_sweep",
    "make_fe_section",
    "make_fe_optimization",
    "make_pareto",
    "make_nested",
    "make_sweep_benchmark",
    "make_airfoil_sections",
    "make_tip_loss_bem",
    "make_baseline_box",           # no --write here: problems/xv15.yaml is not rewritten
    "make_alpha_span",
    "make_multistart",
    "make_guard_sensitivity",
    "make_whirl_elastic",          # its designs: couplings, sand_studies, stability_* JSON
    "make_whirl_constraint",       # reads whirl_elastic.json, sand_studies, couplings
    "make_perf_benchmark",         # the timing benchmark last (python -m rotornlp.bench)
)
LAST = ("make_paper_comparison",)  # assembled from the JSON of the studies above


def load(name: str):
    """Import results/<name>.py without running it (its ``__main__`` block is guarded)."""
    spec = importlib.util.spec_from_file_location(name, HERE / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def scripts() -> list[str]:
    """ORDER, then any other results/make_*.py, then LAST."""
    found = sorted(p.stem for p in HERE.glob("make_*.py") if p.stem != "make_all")
    extra = [n for n in found if n not in ORDER and n not in LAST]
    return [n for n in ORDER if n in found] + extra + [n for n in LAST if n in found]


def step(label: str, function) -> float:
    print(f"[make_all] {label} ...", flush=True)
    t0 = time.perf_counter()
    function()
    seconds = time.perf_counter() - t0
    print(f"[make_all] {label}: {seconds:.1f} s", flush=True)
    return seconds


def run(names, render_only: bool, quick: bool, out: Path) -> dict:
    times = {}
    for name in names:
        module = load(name)
        if not hasattr(module, "render"):  # not on the convention yet: its own command line
            if render_only or quick:
                print(f"[make_all] {name}: no render step, skipped", flush=True)
                continue
            times[name] = step(f"{name} (own command line)", lambda name=name: subprocess.run(
                [sys.executable, str(HERE / f"{name}.py")], check=True))
            continue
        if quick and not getattr(module, "QUICK", False):
            continue  # not recomputed: its stored page stands
        if not render_only:
            times[f"{name} compute"] = step(
                f"{name} compute{' (quick)' if quick else ''}",
                lambda m=module: m.compute(out, quick=quick))
        times[f"{name} render"] = step(f"{name} render -> {module.OUTPUT}",
                                       lambda m=module: _pipeline.render_to_file(m, out))
    return times


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    mode = parser.add_mutually_exclusive_group()
    mode.add_argument("--render", action="store_true", help="only the markdown, from the JSON")
    mode.add_argument("--quick", action="store_true", help="the quick subset (minutes)")
    parser.add_argument("--out", help=f"output directory (default results/; --quick: "
                        f"{QUICK_OUT.relative_to(HERE.parent)})")
    parser.add_argument("--only", nargs="+", help="these scripts (names without .py)")
    args = parser.parse_args(argv)
    out = Path(args.out) if args.out else (QUICK_OUT if args.quick else HERE)
    out.mkdir(parents=True, exist_ok=True)
    names = scripts()
    if args.only:
        unknown = sorted(set(args.only) - set(names))
        if unknown:
            parser.error(f"no such results script: {', '.join(unknown)}")
        names = [n for n in names if n in args.only]
    t0 = time.perf_counter()
    run(names, args.render, args.quick, out)
    print(f"[make_all] done in {time.perf_counter() - t0:.1f} s; output in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
