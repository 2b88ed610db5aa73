"""Benchmarks: ``python -m rotornlp.bench [NAME ...] [--json PATH]``.

Each benchmark compares two ways of doing the same work in one run and prints both times and
their ratio (timing claims come from here, never from test assertions). With no name, every
registered benchmark runs. Register a new one with the ``@benchmark("name")`` decorator; the
function takes no arguments and returns a dict of printable results.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable

BENCHMARKS: dict[str, Callable[[], dict]] = {}


def benchmark(name: str):
    """Decorator registering a benchmark function under ``name``."""

    def register(function):
        BENCHMARKS[name] = function
        return function

    return register


def _best_time(function, repeats: int) -> float:
    """Best wall time of ``repeats`` calls (s): the least disturbed by other load."""
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


@benchmark("section")
def bench_section(repeats: int = 20) -> dict:
    """12 blade-element sections: mapped SX Function vs Python loops.

    Stiffness and mass of 12 elements by one call of the blade section Function mapped over 12
    elements, against a Python loop of 12 numeric evaluations through the library
    (box_stiffness + section_mass on floats) and against 12 calls of the scalar Function."""
    import numpy as np

    from rotornlp.section import (
        BLADE_SECTION_INPUTS,
        FixedMass,
        Material,
        blade_box,
        blade_section_function,
        box_stiffness,
        section_mass,
    )

    material = Material(E1=1.42e11, E2=9.8e9, G12=6.0e9, nu12=0.42, density=1603.0)
    n = 12
    span = np.linspace(0.0, 1.0, n)
    values = {
        "width": 0.12 - 0.03 * span, "height": 0.045 - 0.02 * span,
        "t_horizontal": 0.003 - 0.001 * span, "t_vertical": 0.003 - 0.001 * span,
        "ply_angle": np.full(n, np.radians(5.0)), "nonstructural_mass": np.full(n, 0.5),
        "fixed_mass_per_length": np.full(n, 2.0), "fixed_x2": np.full(n, -0.05),
        "fixed_x3": np.zeros(n), "fixed_i22": np.full(n, 1e-4), "fixed_i33": np.full(n, 5e-3),
        "box_x2c": np.full(n, 0.02),
    }
    function = blade_section_function(material, "cus")
    mapped = function.map(n)
    rows = [values[key].reshape(1, n) for key in BLADE_SECTION_INPUTS]

    def run_mapped():
        return mapped(*rows)

    def run_python_loop():
        out = []
        for k in range(n):
            box = blade_box(values["width"][k], values["height"][k], values["t_horizontal"][k],
                            values["t_vertical"][k], values["ply_angle"][k],
                            values["box_x2c"][k])
            fixed = FixedMass(values["fixed_mass_per_length"][k], values["fixed_x2"][k],
                              values["fixed_x3"][k], values["fixed_i22"][k],
                              values["fixed_i33"][k])
            out.append((box_stiffness(material, box),
                        section_mass(material, box, values["nonstructural_mass"][k], fixed)))
        return out

    def run_function_loop():
        return [function(*[values[key][k] for key in BLADE_SECTION_INPUTS]) for k in range(n)]

    # the three must agree before they are timed
    mapped_stiffness = np.array(run_mapped()[0])
    loop = run_python_loop()
    worst = max(float(np.max(np.abs(mapped_stiffness[:, 4 * k:4 * k + 4] - loop[k][0])
                          / np.max(np.abs(loop[k][0])))) for k in range(n))
    time_mapped = _best_time(run_mapped, repeats)
    time_python = _best_time(run_python_loop, max(3, repeats // 4))
    time_function = _best_time(run_function_loop, repeats)
    return {
        "elements": n,
        "mapped_function_s": time_mapped,
        "python_loop_s": time_python,
        "function_loop_s": time_function,
        "python_loop / mapped": time_python / time_mapped,
        "function_loop / mapped": time_function / time_mapped,
        "max relative difference (mapped vs python)": worst,
    }


@benchmark("analysis")
def bench_analysis(repeats: int = 3) -> dict:
    """XV-15 analysis: one condition (hover) vs both conditions, graph build and Newton."""
    from rotornlp.analysis import solve_analysis, solve_condition
    from rotornlp.blade import baseline_design
    from rotornlp.model import RotorModel
    from rotornlp.problem import load_problem

    problem = load_problem("problems/xv15.yaml")
    design = baseline_design(problem)
    model = RotorModel(problem)
    props = model.blade.properties(design)
    one = _best_time(lambda: solve_condition(model, "hover", design, props), repeats)
    both = _best_time(lambda: solve_analysis(problem, design, model), repeats)
    build = _best_time(lambda: RotorModel(problem), repeats)
    return {"hover only (Newton, graph reused) s": one, "both conditions s": both,
            "model build s": build, "both / one": both / one}


@benchmark("sand")
def bench_sand() -> dict:
    """SAND (one Ipopt solve, exact derivatives): ply-only vs the full 73-variable problem."""
    from rotornlp.nlp import SandProblem
    from rotornlp.problem import load_problem

    out = {}
    for study in ("ply", "all"):
        problem = load_problem("problems/xv15.yaml", overrides=[f"design.study={study}"])
        start = time.perf_counter()
        sand = SandProblem(problem)
        w0, _ = sand.start_from_analysis()
        result = sand.solve(w0)
        out[f"{study}: status"] = result.status
        out[f"{study}: total s"] = time.perf_counter() - start
        out[f"{study}: Ipopt s"] = result.timing["solve_s"]
        out[f"{study}: iterations"] = result.iterations
        out[f"{study}: objective"] = result.objective
    out["all / ply (total time)"] = out["all: total s"] / out["ply: total s"]
    return out


@benchmark("beam")
def bench_beam(element_counts=(12, 24, 48, 96)) -> dict:
    """Rotating blade beam: steady state vs eigen-analysis (dense all-modes vs sparse ARPACK)
    for 12-96 elements, with the growth exponent of each (log-log slope of time vs N).

    Blade: EA 1e6, GJ 1e2, EI 1 (flap and lag), m 1, i22 = i33 = 1e-6, L = 1, Omega = 8
    (lambda = 8). steady = graph + Newton (solve_steady); dense = linearize + eigenvalues
    (every finite mode); sparse = CasADi sparse Jacobians + SuperLU + ARPACK shift-invert
    for the 12 lowest eigenvalues. The two eigen-analyses must agree on the six lowest
    frequencies (1e-8 relative) before they are timed."""
    import casadi as ca
    import numpy as np
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    from rotornlp.beam import Beam, solve_steady, straight_beam_properties
    from rotornlp.beam.analysis import (
        default_scales,
        eigenvalues,
        linearize,
        residual_function,
    )

    compliance = np.diag([1e-6, 0.0, 0.0, 1e-2, 1.0, 1.0])
    mass = np.diag([1.0, 1.0, 1.0, 2e-6, 1e-6, 1e-6])
    omega_a = (0.0, 0.0, 8.0)

    def to_csc(matrix):
        rows, cols = matrix.sparsity().get_triplet()
        return sp.csc_matrix((np.array(matrix.nonzeros()), (rows, cols)), shape=matrix.shape)

    out: dict = {}
    times = {"steady": [], "eigen_dense": [], "eigen_sparse": []}
    for n in element_counts:
        beam = Beam(n)
        props = straight_beam_properties(n, 1.0, compliance, mass)
        state = solve_steady(beam, props, omega_a=omega_a)
        if not state.newton.converged:
            raise RuntimeError(f"beam benchmark: steady state with {n} elements failed")
        x_scale, r_scale = default_scales(beam, props, omega_a)

        def dense(beam=beam, props=props, state=state, x_scale=x_scale, r_scale=r_scale):
            a_mat, b_mat = linearize(beam, props, state.x, omega_a=omega_a)
            lam, _ = eigenvalues(a_mat * x_scale[None, :] / r_scale[:, None],
                                 b_mat * x_scale[None, :] / r_scale[:, None])
            return np.sort(lam.imag[lam.imag > 0])[:6]

        def sparse(beam=beam, props=props, state=state):
            fun = residual_function(beam, props, omega_a, (0.0, 0.0, 0.0), None)
            x = ca.SX.sym("x", beam.n_states)
            xdot = ca.SX.sym("xdot", beam.n_states)
            r = fun(x, xdot, 1.0)
            jac = ca.Function("j", [x, xdot], [ca.jacobian(r, xdot), ca.jacobian(r, x)])
            a_dm, b_dm = jac(state.x, np.zeros(beam.n_states))
            a_mat, b_mat = to_csc(a_dm), to_csc(b_dm)
            lu = spla.splu(b_mat)
            operator = spla.LinearOperator(a_mat.shape, matvec=lambda v: lu.solve(a_mat @ v),
                                           dtype=float)
            mu = spla.eigs(operator, k=12, which="LM", return_eigenvectors=False)
            lam = -1.0 / mu
            return np.sort(lam.imag[lam.imag > 0])[:6]

        low_dense, low_sparse = dense(), sparse()
        agreement = float(np.max(np.abs(low_dense / low_sparse - 1)))
        if agreement > 1e-8:
            raise RuntimeError(f"beam benchmark: dense and sparse modes differ ({agreement:.3g})")
        repeats = 3 if n <= 24 else 1
        t_steady = _best_time(lambda beam=beam, props=props:
                              solve_steady(beam, props, omega_a=omega_a), repeats)
        t_dense = _best_time(dense, repeats)
        t_sparse = _best_time(sparse, repeats)
        times["steady"].append(t_steady)
        times["eigen_dense"].append(t_dense)
        times["eigen_sparse"].append(t_sparse)
        out[f"N={n:3d} states"] = beam.n_states
        out[f"N={n:3d} steady_s"] = t_steady
        out[f"N={n:3d} eigen_dense_s"] = t_dense
        out[f"N={n:3d} eigen_sparse_s (12 lowest)"] = t_sparse
        out[f"N={n:3d} dense vs sparse, max rel. diff"] = agreement
    log_n = np.log(np.asarray(element_counts, dtype=float))
    for name, values in times.items():
        out[f"growth exponent {name}"] = float(np.polyfit(log_n, np.log(values), 1)[0])
    last = len(element_counts) - 1
    out[f"eigen_dense / steady at N={element_counts[last]}"] = (
        times["eigen_dense"][last] / times["steady"][last])
    out[f"eigen_dense / eigen_sparse at N={element_counts[last]}"] = (
        times["eigen_dense"][last] / times["eigen_sparse"][last])
    return out


@benchmark("api")
def bench_api() -> dict:
    """API: graph build vs re-solves after bound/weight changes (cold and warm starts).

    See rotornlp.api.bench_api."""
    from rotornlp.api import bench_api as run

    return run()


def _callback_overhead(repeats: int = 3) -> dict:
    """The intermediate callback's cost: the XV-15 ply_twist SAND solve (inflow 6 states)
    from the baseline without the callback, with it silent, and with its progress lines
    (written to a discarded stream); best of ``repeats`` solves each, one run."""
    import io
    import time
    from pathlib import Path

    from rotornlp.api import load

    rotor = load(Path(__file__).resolve().parents[1] / "problems" / "xv15.yaml",
                 ["design.study=ply_twist", "inflow.radial_states=6"])
    sand = rotor.sand()
    w0, _ = sand.start_from_analysis()
    sink = io.StringIO()
    times, iterations = {}, {}
    for label, attach, say in (("without callback", False, None),
                               ("callback, silent", True, None),
                               ("callback, progress lines", True, sink.write)):
        sand.attach_monitor = attach
        best = float("inf")
        for _ in range(repeats):
            t0 = time.perf_counter()
            result = sand.solve(w0, progress=say)
            best = min(best, time.perf_counter() - t0)
        times[label], iterations[label] = best, result.iterations
    sand.attach_monitor = True
    base = times["without callback"]
    out = {f"{k} solve (s)": v for k, v in times.items()}
    out["Ipopt iterations (each way)"] = " / ".join(str(v) for v in iterations.values())
    out["overhead silent (%)"] = 100.0 * (times["callback, silent"] / base - 1.0)
    out["overhead with lines (%)"] = 100.0 * (times["callback, progress lines"] / base - 1.0)
    return out


@benchmark("ipopt_callback")
def bench_ipopt_callback() -> dict:
    """SAND solve without / with Ipopt's intermediate callback (progress lines, Ctrl-C)."""
    return _callback_overhead()


@benchmark("sweep")
def bench_sweep() -> dict:
    """Dask sweep: ply-angle analyses on 1 vs 2 worker processes, and multi-start optima.

    See rotornlp.sweep.bench_sweep."""
    from rotornlp.sweep import bench_sweep as run

    return run()


@benchmark("nested")
def bench_nested() -> dict:
    """SAND vs nested (exact / finite-difference gradients): ply, ply+twist, all 73 variables.

    Per problem: wall time, peak RSS (each case in its own process), evaluations, objective
    and the nested / SAND ratios. See rotornlp.nested.benchmark_nested."""
    from rotornlp.nested import benchmark_nested as run

    return run()


@benchmark("fe_section")
def bench_fe_section() -> dict:
    """FE cross-section: one section on the paper's crude / refined meshes (VABS: 3.3 s / 85 s).

    Against the thin-walled closed form, plus the implicit blade Function's value, gradient
    and exact Hessian for 12 sections. See rotornlp.section.fe.benchmark_fe_section."""
    from rotornlp.section.fe import benchmark_fe_section as run

    return run()


@benchmark("stability_gradient")
def bench_stability_gradient() -> dict:
    """Eigenvalue design gradient (hover cyclic, XV-15 ply-only): explicit symbolic pencils
    vs the bilinear form of the stability constraint. See
    rotornlp.stability.multiblade.benchmark_gradient."""
    from rotornlp.stability.multiblade import benchmark_gradient as run

    return run()


@benchmark("airfoil")
def bench_airfoil(points: int = 2000, repeats: int = 5) -> dict:
    """Section loads per point: thin airfoil (eq. 12) vs section data (smooth c_l, c_d, c_m),
    value and Hessian, mapped over many points; and the XV-15 analysis with each model."""
    import casadi as ca
    import numpy as np

    from rotornlp.analysis import solve_analysis
    from rotornlp.model import RotorModel, rotor_airfoil
    from rotornlp.problem import load_problem

    problem = load_problem("problems/xv15.yaml", ["airfoil.model=section_data"])
    x = ca.SX.sym("x", 5)  # W2, W3, Omega1, Vdot3, Omegadot1
    rng = np.random.default_rng(0)
    inputs = np.vstack([rng.uniform(50, 250, points), rng.uniform(-40, 5, points),
                        rng.normal(0, 0.3, points), rng.normal(0, 2, points),
                        rng.normal(0, 2, points)])
    out, times = {}, {}
    for model in ("thin_airfoil", "section_data"):
        af = rotor_airfoil(problem)
        af.model = model
        loads = ca.vertcat(*af.loads(0.75, x[0], x[1], x[2], x[3], x[4], 1.225, 0.3556, 340.3))
        scalar = ca.sum1(loads)
        value = ca.Function("v", [x], [loads])
        hessian = ca.Function("h", [x], [ca.hessian(scalar, x)[0]])
        mapped_v, mapped_h = value.map(points), hessian.map(points)
        t_v = _best_time(lambda f=mapped_v: f(inputs), repeats) / points
        t_h = _best_time(lambda f=mapped_h: f(inputs), repeats) / points
        times[model] = (t_v, t_h)
        out[f"{model}: SX operations (value)"] = value.n_instructions()
        out[f"{model}: value us/point"] = 1e6 * t_v
        out[f"{model}: Hessian us/point"] = 1e6 * t_h
        p = load_problem("problems/xv15.yaml", [f"airfoil.model={model}"])
        rotor = RotorModel(p)
        out[f"{model}: analysis s (both conditions)"] = _best_time(
            lambda p=p, rotor=rotor: solve_analysis(p, None, rotor), 1)
    out["section / thin (value)"] = times["section_data"][0] / times["thin_airfoil"][0]
    out["section / thin (Hessian)"] = times["section_data"][1] / times["thin_airfoil"][1]
    out["section / thin (analysis)"] = (out["section_data: analysis s (both conditions)"]
                                        / out["thin_airfoil: analysis s (both conditions)"])
    return out


#: Benchmarks left out of a bare ``python -m rotornlp.bench`` (each runs the command-line jobs
#: in fresh processes for many minutes; name them to run them).
SLOW = {"jobs", "scaling"}


@benchmark("jobs")
def bench_jobs() -> dict:
    """Command-line jobs end to end, each in its own process: cold (first) vs warm (repeat).

    The main job with its stability post-check, ``--set design.study=ply``, ``--analysis``,
    ``python -m rotornlp.stability`` (fan diagram included), and SAND against nested-fd on
    the full problem (the nested run capped at 300 s, so the ratio is a lower bound). Peak
    RSS per process.
    See rotornlp.perf.jobs."""
    from rotornlp.perf import jobs

    out = jobs(repeats=2, nested_time_limit=300.0)
    return {**out["summary"], "_details": out}


@benchmark("scaling")
def bench_scaling() -> dict:
    """The main job at 12, 24 and 48 elements: wall time, peak RSS and the growth exponent.

    Each in its own process, per-element problem data interpolated at the new element
    midpoints. See rotornlp.perf.scaling."""
    from rotornlp.perf import scaling

    out = scaling()
    return {**out["summary"], "_details": out}


@benchmark("stability_graphs")
def bench_stability_graphs() -> dict:
    """The stability stage of the XV-15 problem with the Functions built once per mesh
    (rotornlp.graphs: state, design, damping and operating point as inputs) vs graphs built
    with the numbers inside at every call (rotornlp.graphs.built_per_call), in one run:

    * the fan diagram of the baseline (both conditions, the default rotor-speed sweep: a
      steady solve and a collective pencil per speed), what ``python -m rotornlp.stability``
      draws;
    * the post-check (stability_check without whirl flutter: both conditions' collective and
      cyclic pencils, damped and undamped) of two designs, the baseline and ply angle +5 deg,
      as the sequential stability constraint and the finite-difference tests evaluate it.

    Each way starts in a fresh RotorModel (nothing cached); the largest difference of the
    post-check eigenvalues between the two ways is printed."""
    import dataclasses
    from pathlib import Path

    import numpy as np

    from rotornlp.analysis import solve_analysis
    from rotornlp.blade import baseline_design
    from rotornlp.graphs import built_per_call
    from rotornlp.model import RotorModel
    from rotornlp.problem import load_problem
    from rotornlp.stability import stability_check
    from rotornlp.stability.fan import fan_diagram

    problem = load_problem(Path(__file__).resolve().parents[1] / "problems" / "xv15.yaml")
    base = baseline_design(problem)
    designs = [base, dataclasses.replace(base, ply_angle=np.asarray(base.ply_angle)
                                         + np.radians(5.0))]

    def run():
        model = RotorModel(problem)
        analyses = [solve_analysis(problem, d, model) for d in designs]
        t0 = time.perf_counter()
        fan_diagram(problem, base, model, analyses[0])
        t1 = time.perf_counter()
        checks = [stability_check(problem, d, model, a, whirl=False)
                  for d, a in zip(designs, analyses, strict=True)]
        t2 = time.perf_counter()
        values = [complex(m["real"], m["imag"]) for c in checks
                  for name in model.conditions for kind in ("collective", "cyclic")
                  for m in c[name][kind]]
        return t1 - t0, t2 - t1, values

    fan_cached, check_cached, values_cached = run()
    with built_per_call():
        fan_apart, check_apart, values_apart = run()
    difference = max(abs(a - b) for a, b in zip(values_cached, values_apart, strict=True))
    return {"fan diagram, Functions per mesh (s)": fan_cached,
            "fan diagram, graphs per call (s)": fan_apart,
            "fan diagram speed-up": fan_apart / fan_cached,
            "post-check of 2 designs, Functions per mesh (s)": check_cached,
            "post-check of 2 designs, graphs per call (s)": check_apart,
            "post-check speed-up": check_apart / check_cached,
            "largest eigenvalue difference (1/s)": float(difference)}


@benchmark("whirl_elastic")
def bench_whirl_elastic(v_min_kt=300.0, v_max_kt=460.0, step_kt=20.0, tol_kt=0.5) -> dict:
    """Whirl flutter of the XV-15 baseline: one flutter-speed evaluation, rigid-blade vs
    elastic-blade model (same sweep and bisection), wall times (s) in one run: the rigid-blade
    model (rotornlp.stability.whirl) and the elastic one (its graph and Jacobian Functions,
    built once per rotor, wing and section model, then per airspeed a Newton trim and a sparse
    eigen-solve), the same sweep [v_min, v_max] in step_kt and bisection to tol_kt."""
    import numpy as np

    from rotornlp.analysis import solve_analysis
    from rotornlp.blade import baseline_design
    from rotornlp.model import RotorModel
    from rotornlp.problem import load_problem
    from rotornlp.stability.whirl import flutter_speed as rigid_flutter_speed
    from rotornlp.stability.whirl import xv15_whirl_model
    from rotornlp.stability.whirl_elastic import (
        elastic_whirl_model,
        flutter_speed,
        thrust_of_airspeed,
    )

    problem = load_problem("problems/xv15.yaml")
    model = RotorModel(problem)
    design = baseline_design(problem)
    analysis = solve_analysis(problem, design, model)
    props = model.blade.properties(design)
    t0 = time.perf_counter()
    rigid = xv15_whirl_model(problem, props, design)
    schedule = thrust_of_airspeed(problem, analysis, rigid.density)
    v_rigid, _ = rigid_flutter_speed(rigid, schedule, v_min_kt, v_max_kt, step_kt, tol_kt)
    t_rigid = time.perf_counter() - t0
    t0 = time.perf_counter()
    elastic = elastic_whirl_model(problem, props)
    elastic._build()
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    result = flutter_speed(elastic, schedule, v_min_kt, v_max_kt, step_kt, tol_kt,
                           criteria=("any",))["any"]
    t_search = time.perf_counter() - t0
    evaluations = len(result.sweep) + int(np.ceil(np.log2(step_kt / tol_kt)))
    return {"rigid flutter speed (kt)": v_rigid, "rigid evaluation (s)": t_rigid,
            "elastic flutter speed (kt)": result.flutter_speed_kt,
            "elastic graph + Jacobian build (s)": t_build,
            "elastic search (s)": t_search,
            "elastic per airspeed, trim + eigen (s)": t_search / max(evaluations, 1),
            "elastic / rigid (build + search)": (t_build + t_search) / t_rigid}


@benchmark("whirl_gradient")
def bench_whirl_gradient() -> dict:
    """One elastic whirl row at 360 kt (ply-only XV-15): exact re-trimmed eigenvalue gradient
    vs central differences. See rotornlp.stability.whirl_constraint.benchmark_gradient."""
    from rotornlp.stability.whirl_constraint import benchmark_gradient as run

    return run()


def _json_value(value):
    """A benchmark value for JSON: numbers and text as they are, anything else as text."""
    if isinstance(value, (bool, int, str)) or value is None:
        return value
    try:
        number = float(value)
    except (TypeError, ValueError):
        return str(value)
    return number if number == number and abs(number) != float("inf") else str(value)


def _parser():
    import argparse

    lines = [f"  {name:20s} {BENCHMARKS[name].__doc__.strip().splitlines()[0]}"
             for name in BENCHMARKS]
    parser = argparse.ArgumentParser(
        prog="python -m rotornlp.bench",
        description="Benchmarks comparing two ways of doing the same work in one run; each "
                    "prints both times and their ratio. With no NAME, every benchmark but "
                    f"{' and '.join(sorted(SLOW))} runs.",
        epilog="benchmarks:\n" + "\n".join(lines),
        formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("names", nargs="*", metavar="NAME", help="benchmarks to run")
    parser.add_argument("--json", metavar="PATH", help="also write the results to PATH")
    return parser


def main(argv=None) -> int:
    """``python -m rotornlp.bench [NAME ...] [--json PATH]``: with ``--json`` the printed
    results are also written to PATH with the command, the UTC start/end times, the CPU
    count and the load averages (1, 5, 15 min) at start and end."""
    import datetime
    import json
    import os
    from pathlib import Path

    args = _parser().parse_args(sys.argv[1:] if argv is None else argv)
    names = list(args.names)
    json_path = Path(args.json) if args.json else None
    if not names:
        names = [name for name in BENCHMARKS if name not in SLOW]
    unknown = [name for name in names if name not in BENCHMARKS]
    if unknown:
        print(f"error: unknown benchmark {unknown[0]!r} (known: {', '.join(BENCHMARKS)})",
              file=sys.stderr)
        return 2
    record = {"command": "python -m rotornlp.bench " + " ".join(names),
              "started_utc": datetime.datetime.now(datetime.UTC).isoformat(
                  timespec="seconds"),
              "cpus": os.cpu_count(), "load_average_start": list(os.getloadavg()),
              "benchmarks": {}}
    for count, name in enumerate(names, 1):
        title = BENCHMARKS[name].__doc__.strip().splitlines()[0]
        print(f"== [{count}/{len(names)}] {name}: {title}", flush=True)
        t0 = time.perf_counter()
        values = BENCHMARKS[name]()
        details = values.pop("_details", None)
        for key, value in values.items():
            text = f"{value:.4g}" if isinstance(value, float) else str(value)
            print(f"   {key:45s} {text}", flush=True)
        record["benchmarks"][name] = {
            "title": title, "wall_s": time.perf_counter() - t0,
            "results": {key: _json_value(value) for key, value in values.items()}}
        if details is not None:
            record["benchmarks"][name]["details"] = details
    if json_path is not None:
        record["finished_utc"] = datetime.datetime.now(datetime.UTC).isoformat(
            timespec="seconds")
        record["load_average_end"] = list(os.getloadavg())
        json_path.parent.mkdir(parents=True, exist_ok=True)
        json_path.write_text(json.dumps(record, indent=2) + "\n")
        print(f"written: {json_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
