"""Parameter sweeps on Dask distributed: ``python -m rotornlp.sweep PROBLEM.yaml ...``.

    python -m rotornlp.sweep problems/xv15.yaml --param section.layup.ply_angle_deg \\
        --values -40:20:13 --out sweep_ply
    python -m rotornlp.sweep problems/xv15.yaml --set design.study=ply --optimize \\
        --param objective.weights.hover --values 0:1:11 \\
        --param objective.weights.cruise --values 1:0:11 --zip --out pareto

Each ``--param PATH`` (a dotted path, as ``--set``) takes the following ``--values``:
``A:B:N`` (N values from A to B, ends included), ``A,B,C`` or a single value. The grid is the
Cartesian product of the parameters (``--zip``: their values side by side, equal lengths).
Every point is an analysis (default) or a SAND optimization (``--optimize``) of the problem
with ``--set`` overrides and then the point's values applied.

Engine: Dask distributed. By default a LocalCluster of ``--workers`` worker processes (one
thread each) is started on this machine; ``--scheduler ADDRESS`` sends the points to a
running cluster instead (its workers need rotornlp installed). The YAML text, not a CasADi
object, is sent: each worker builds its own problem and keeps it (rotornlp.api.RotorProblem)
for its next points, so the graphs are built once per worker and structure (a weight or
bound sweep rebuilds nothing; a sweep over a fixed design value rebuilds the NLP, not the
model).

Every point gives one row, in grid order: its parameter values, ``status`` (converged /
failed for an analysis; optimal / failed / infeasible for an optimization; ``error`` for bad
input or an exception in the solve, with ``message``; ``lost`` if the worker died), the
objective, each condition's metric, collective, alpha(0.75R) and tip elastic twist, the ply
angle, the mean beta_14, iterations, the scaled KKT residuals, the seconds, whether the point
rebuilt a graph. No point is ever dropped. Written to ``OUT/sweep.csv``, ``OUT/sweep.json``
(rows and the sweep's settings) and ``OUT/sweep.png``. A progress bar goes to stderr (one line
per point when stderr is not a terminal; none with ``--quiet``).

Exit status: 0 when every point succeeded, 3 when some did not (they are in the table), 2 on
bad input (one line on stderr, nothing run).
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import itertools
import json
import logging
import math
import os
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from rotornlp.errors import EXIT_BAD_INPUT, EXIT_OK, EXIT_SOLVER_FAILURE, ProblemError
from rotornlp.jsonio import jsonable
from rotornlp.problem import apply_overrides, load_problem, read_document, set_path

OK_STATUSES = ("converged", "optimal")


# ---------------------------------------------------------------------------------------------
# the grid
# ---------------------------------------------------------------------------------------------
def parse_values(text: str, path: str = "--values") -> list:
    """``A:B:N`` -> N values from A to B (both included); ``A,B,C`` -> a list (YAML values);
    ``A`` -> [A]."""
    text = str(text).strip()
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise ProblemError(path, f"expected A:B:N, got {text!r}")
        try:
            start, stop, count = float(parts[0]), float(parts[1]), int(parts[2])
        except ValueError:
            raise ProblemError(path, f"expected numbers A:B:N, got {text!r}") from None
        if count < 1:
            raise ProblemError(path, "N must be at least 1")
        if count == 1:
            return [start]
        return [float(v) for v in np.linspace(start, stop, count)]
    values = []
    for item in text.split(","):
        try:
            values.append(yaml.safe_load(item))
        except yaml.YAMLError:
            raise ProblemError(path, f"cannot parse value {item!r}") from None
    return values


def grid(params: Mapping[str, Sequence], zip_params: bool = False) -> list[dict]:
    """The points: Cartesian product of the parameter values (or zipped), in order."""
    names = list(params)
    columns = [list(params[n]) for n in names]
    if not names:
        return [{}]
    if zip_params:
        lengths = {len(c) for c in columns}
        if len(lengths) != 1:
            raise ProblemError("--zip", "zipped parameters need the same number of values")
        rows = zip(*columns, strict=True)
    else:
        rows = itertools.product(*columns)
    return [dict(zip(names, row, strict=True)) for row in rows]


# ---------------------------------------------------------------------------------------------
# one point (runs on a worker)
# ---------------------------------------------------------------------------------------------
_WORKER_PROBLEMS: dict = {}  # (hash of YAML + base overrides) -> RotorProblem, per process


def _point_row(result, optimize: bool) -> dict:
    data = result.data
    row = {"status": data.get("status"), "objective": data.get("objective")}
    for name, cond in (data.get("conditions") or {}).items():
        for key in ("figure_of_merit", "eta", "collective_deg", "alpha_075_deg",
                    "tip_elastic_twist_deg", "CT_sigma", "power_W"):
            if key in cond:
                row[f"{name}.{key}"] = cond[key]
    design = data.get("design")
    if design and (data.get("status") in OK_STATUSES):
        row["ply_angle_deg"] = design["ply_angle_deg"]
    blade = data.get("blade")
    if blade:
        row["beta_14_mean"] = float(np.mean(blade["beta_14"]))
        row["blade_mass_kg"] = blade["mass_kg"]
    if optimize:
        row["iterations"] = data.get("ipopt", {}).get("iterations")
        row["return_status"] = data.get("ipopt", {}).get("return_status")
        kkt = (data.get("kkt") or {}).get("scaled") or {}
        row["kkt_stationarity"] = kkt.get("stationarity")
        row["kkt_infeasibility"] = kkt.get("primal_infeasibility")
        row["kkt_complementarity"] = kkt.get("complementarity")
        row["improvement_percent"] = data.get("improvement_percent")
        row["twist_deg"] = json.dumps(design["twist_deg"]) if design else None
        row["active_constraints"] = " ".join(n for n, c in (data.get("constraints") or {})
                                             .items() if c.get("active"))
    else:
        iters = data.get("newton_iterations") or {}
        row["iterations"] = int(sum(iters.values())) if iters else None
    if data.get("message"):
        row["message"] = data["message"]
    return row


def run_point(payload: dict, index: int, values: dict) -> dict:
    """Solve one grid point; never raises (a failure is a row with its status and message).

    ``payload``: {"yaml": text, "overrides": [...], "optimize": bool, "source": name}."""
    from rotornlp.api import RotorProblem

    t0 = time.perf_counter()
    row = {"index": index, **values}
    try:
        key = hashlib.sha256(json.dumps([payload["yaml"], payload["overrides"]])
                             .encode()).hexdigest()
        base_doc = apply_overrides(yaml.safe_load(payload["yaml"]), payload["overrides"])
        doc = apply_overrides(base_doc, [])
        for path, value in values.items():
            set_path(doc, path, value)
        rotor = _WORKER_PROBLEMS.get(key)
        if rotor is None:
            rotor = RotorProblem(doc, payload.get("source"))
            _WORKER_PROBLEMS.clear()  # one problem per worker is enough (memory)
            _WORKER_PROBLEMS[key] = rotor
        else:
            rotor.set_document(doc)
        before = rotor.build_counts
        result = rotor.optimize() if payload["optimize"] else rotor.analyze()
        after = rotor.build_counts
        row.update(_point_row(result, payload["optimize"]))
        row["rebuilt"] = " ".join(k for k in after if after[k] != before[k])
    except ProblemError as exc:
        row.update(status="error", message=" ".join(
            (f"{exc.path}: {exc.message}" if exc.path else exc.message).split()))
    except Exception as exc:  # noqa: BLE001 -- a point's failure is data, never a crash
        row.update(status="error", message=f"{type(exc).__name__}: {exc}")
    row["seconds"] = time.perf_counter() - t0
    row["worker_pid"] = os.getpid()
    return row


# ---------------------------------------------------------------------------------------------
# the sweep (runs on the client)
# ---------------------------------------------------------------------------------------------
@dataclass
class SweepResult:
    rows: list
    settings: dict
    timing: dict = field(default_factory=dict)

    @property
    def failed(self) -> list:
        return [r for r in self.rows if r.get("status") not in OK_STATUSES]

    def column(self, key: str) -> np.ndarray:
        """One column as floats (NaN where missing, e.g. at a failed point)."""
        out = []
        for r in self.rows:
            v = r.get(key)
            out.append(float(v) if isinstance(v, (int, float)) and v is not None else math.nan)
        return np.array(out)


class _Progress:
    """A text progress bar on a stream (a line per update when the stream is not a tty)."""

    def __init__(self, total: int, stream=None, enabled: bool = True):
        self.total, self.done, self.failed = total, 0, 0
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.start = time.perf_counter()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._draw()

    def advance(self, ok: bool) -> None:
        self.done += 1
        self.failed += 0 if ok else 1
        self._draw()

    def _draw(self) -> None:
        if not self.enabled:
            return
        width = 30
        filled = int(round(width * self.done / max(self.total, 1)))
        text = (f"[{'#' * filled}{'.' * (width - filled)}] {self.done}/{self.total} points, "
                f"{self.failed} failed, {time.perf_counter() - self.start:.1f} s")
        if self.tty:
            end = "\n" if self.done == self.total else ""
            self.stream.write("\r" + text + end)
        else:
            self.stream.write(text + "\n")
        self.stream.flush()


def start_cluster(workers: int):
    """A LocalCluster of ``workers`` processes, one thread each, quiet, its HTTP server on a
    free port (two clusters on one machine do not compete for 8787).

    Dask sets OMP_NUM_THREADS, OPENBLAS_NUM_THREADS, MKL_NUM_THREADS = 1 (and
    MALLOC_TRIM_THRESHOLD_) in this process's environment to spawn its workers with them and
    leaves them there; they are put back afterwards, so that later subprocesses (a solve
    started from the same Python session) keep the BLAS threading they would have had
    (Ipopt's path through an ill-conditioned problem depends on it)."""
    from distributed import LocalCluster

    saved = dict(os.environ)
    try:
        return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                            dashboard_address=":0", silence_logs=logging.ERROR,
                            memory_limit=0)
    finally:
        for key in set(os.environ) - set(saved):
            del os.environ[key]
        for key, value in saved.items():
            if os.environ.get(key) != value:
                os.environ[key] = value


def run_sweep(problem, params: Mapping[str, Sequence], *, optimize: bool = False,
              overrides: Sequence[str] = (), zip_params: bool = False,
              scheduler: str | None = None, workers: int = 2, progress: bool = True,
              client=None, stream=None) -> SweepResult:
    """Run the grid of ``params`` ({dotted path: values}) on Dask and return every row.

    ``problem``: a YAML path (or a RotorProblem / a document mapping; its YAML is sent).
    ``client``: an existing distributed.Client (then ``scheduler``/``workers`` are unused);
    ``scheduler``: the address of a running scheduler; otherwise a LocalCluster of
    ``workers`` processes is started and closed here."""
    from distributed import Client, as_completed

    text, source = _problem_text(problem)
    overrides = list(overrides)
    # validate the base problem and every point's paths before anything is sent
    base = apply_overrides(yaml.safe_load(text), overrides)
    load_problem(base)
    points = grid(params, zip_params)
    for point in points:
        for path, value in point.items():
            set_path(apply_overrides(base, []), path, value)
    payload = {"yaml": text, "overrides": overrides, "optimize": bool(optimize),
               "source": source}
    t0 = time.perf_counter()
    cluster = own_client = None
    if client is None:
        if scheduler:
            client = own_client = Client(scheduler)
        else:
            cluster = start_cluster(workers)
            client = own_client = Client(cluster)
    t_ready = time.perf_counter()
    n_workers = len(client.scheduler_info()["workers"])
    rows: list = [None] * len(points)
    bar = _Progress(len(points), stream, progress)
    try:
        futures = {client.submit(run_point, payload, i, point, pure=False,
                                 key=f"rotornlp-point-{i}-{time.time_ns()}"): i
                   for i, point in enumerate(points)}
        for future in as_completed(futures):
            i = futures[future]
            try:
                row = future.result()
            except Exception as exc:  # noqa: BLE001 -- a lost worker is recorded, not raised
                row = {"index": i, **points[i], "status": "lost",
                       "message": f"{type(exc).__name__}: {exc}"}
            rows[i] = row
            bar.advance(row.get("status") in OK_STATUSES)
    finally:
        if own_client is not None:
            own_client.close()
        if cluster is not None:
            cluster.close()
    t_end = time.perf_counter()
    settings = {"problem": source, "params": {k: list(v) for k, v in params.items()},
                "zip": zip_params, "overrides": overrides,
                "mode": "optimization" if optimize else "analysis",
                "scheduler": scheduler or ("client" if own_client is None else "LocalCluster"),
                "workers": n_workers}
    timing = {"cluster_start_s": t_ready - t0, "points_s": t_end - t_ready,
              "total_s": t_end - t0}
    return SweepResult(rows, settings, timing)


def _problem_text(problem) -> tuple[str, str | None]:
    from rotornlp.api import RotorProblem

    if isinstance(problem, RotorProblem):
        return problem.to_yaml(), problem.source
    if isinstance(problem, Mapping):
        return yaml.safe_dump(dict(problem), sort_keys=False), None
    read_document(problem)  # ProblemError for a missing / bad file
    return Path(problem).read_text(encoding="utf-8"), str(problem)


# ---------------------------------------------------------------------------------------------
# outputs
# ---------------------------------------------------------------------------------------------
def _columns(rows: list, params: Sequence[str]) -> list[str]:
    first = ["index", *params, "status"]
    rest: list[str] = []
    for r in rows:
        for k in r:
            if k not in first and k not in rest:
                rest.append(k)
    tail = [k for k in ("message", "seconds", "rebuilt", "worker_pid") if k in rest]
    return first + [k for k in rest if k not in tail] + tail


def write_outputs(result: SweepResult, out_dir) -> list[Path]:
    """OUT/sweep.csv, OUT/sweep.json and OUT/sweep.png."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    params = list(result.settings["params"])
    columns = _columns(result.rows, params)
    csv_path = out / "sweep.csv"
    tmp = csv_path.with_name(csv_path.name + ".tmp")
    with tmp.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns)
        writer.writeheader()
        for r in result.rows:
            writer.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in columns})
    os.replace(tmp, csv_path)
    json_path = out / "sweep.json"
    tmp = json_path.with_name(json_path.name + ".tmp")
    tmp.write_text(json.dumps(jsonable({"settings": result.settings, "timing": result.timing,
                                        "rows": result.rows}), indent=2))
    os.replace(tmp, json_path)
    return [csv_path, json_path, plot_sweep(result, out / "sweep.png")]


def plot_sweep(result: SweepResult, path) -> Path:
    """Metrics and objective against the first parameter (one line per value of the second
    parameter of a product grid); failed points marked with a red x on the axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    params = list(result.settings["params"])
    x_key = params[0] if params else "index"
    metric_keys = [k for k in _columns(result.rows, params)
                   if k.endswith((".figure_of_merit", ".eta"))] + ["objective"]
    fig, axes = plt.subplots(1, len(metric_keys), figsize=(4.5 * len(metric_keys), 3.6),
                             squeeze=False)
    rows = result.rows
    groups = {None: rows}
    if len(params) >= 2 and not result.settings.get("zip"):
        groups = {}
        for r in rows:
            groups.setdefault(r.get(params[1]), []).append(r)
    for ax, key in zip(axes[0], metric_keys, strict=True):
        for label, members in groups.items():
            ok = [r for r in members if r.get("status") in OK_STATUSES and
                  r.get(key) is not None]
            ax.plot([r[x_key] for r in ok], [r[key] for r in ok], "-o", ms=3,
                    label=None if label is None else f"{params[1]} = {label}")
        bad = [r for r in rows if r.get("status") not in OK_STATUSES]
        if bad:
            ax.plot([r.get(x_key, r["index"]) for r in bad], [0] * len(bad), "x", color="red",
                    transform=ax.get_xaxis_transform(), clip_on=False,
                    label=f"failed ({len(bad)})")
        ax.set_xlabel(x_key)
        ax.set_ylabel(key)
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=8)
    fig.suptitle(f"rotornlp sweep ({result.settings['mode']}, {len(rows)} points, "
                 f"{len(result.failed)} failed)")
    fig.tight_layout()
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, path)
    return path


# ---------------------------------------------------------------------------------------------
# command line
# ---------------------------------------------------------------------------------------------
class _Parser(argparse.ArgumentParser):
    def error(self, message):  # noqa: D401 -- argparse API
        print(" ".join(f"error: {message}".split()), file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="python -m rotornlp.sweep",
                     description="A grid of rotornlp analyses or optimizations on Dask.")
    parser.add_argument("problem", help="problem file (YAML)")
    parser.add_argument("--param", action="append", default=[], metavar="PATH",
                        help="a dotted path to vary (repeatable; each takes the next --values)")
    parser.add_argument("--values", action="append", default=[], metavar="A:B:N",
                        help="A:B:N (N values, ends included), A,B,C, or one value")
    parser.add_argument("--zip", action="store_true",
                        help="pair the parameters' values instead of their product")
    parser.add_argument("--set", dest="overrides", action="append", default=[],
                        metavar="PATH=VALUE", help="override a value of the problem file")
    parser.add_argument("--optimize", action="store_true",
                        help="a SAND optimization at every point (default: an analysis)")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="a running Dask scheduler (default: a LocalCluster)")
    parser.add_argument("--workers", type=int, default=2,
                        help="LocalCluster worker processes (default 2)")
    parser.add_argument("--out", required=True, help="output directory")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")
    return parser


def _join_values(argv: list[str]) -> list[str]:
    """``--values -40:20:13`` -> ``--values=-40:20:13`` (argparse takes -40... for an option)."""
    out, i = [], 0
    while i < len(argv):
        if argv[i] == "--values" and i + 1 < len(argv):
            out.append(f"--values={argv[i + 1]}")
            i += 2
        else:
            out.append(argv[i])
            i += 1
    return out


def main(argv=None) -> int:
    args = build_parser().parse_args(_join_values(list(sys.argv[1:] if argv is None
                                                        else argv)))
    logging.getLogger("distributed").setLevel(logging.WARNING)  # no INFO lines on close
    try:
        if len(args.param) != len(args.values):
            raise ProblemError("--param", f"{len(args.param)} --param but {len(args.values)} "
                               "--values: give one --values after each --param")
        if args.workers < 1:
            raise ProblemError("--workers", "must be at least 1")
        params = {}
        for path, text in zip(args.param, args.values, strict=True):
            if path in params:
                raise ProblemError(path, "given twice")
            params[path] = parse_values(text, f"--values ({path})")
        result = run_sweep(args.problem, params, optimize=args.optimize,
                           overrides=args.overrides, zip_params=args.zip,
                           scheduler=args.scheduler, workers=args.workers,
                           progress=not args.quiet)
    except ProblemError as exc:
        print(exc.one_line(), file=sys.stderr)
        return EXIT_BAD_INPUT
    paths = write_outputs(result, args.out)
    print(f"sweep: {len(result.rows)} points, {len(result.failed)} failed, "
          f"{result.settings['workers']} workers, {result.timing['points_s']:.1f} s "
          f"(+{result.timing['cluster_start_s']:.1f} s cluster start)")
    for r in result.failed:
        print(f"  point {r['index']}: {r['status']}: {r.get('message', '')}")
    print("  written: " + ", ".join(str(p) for p in paths))
    return EXIT_OK if not result.failed else EXIT_SOLVER_FAILURE


# ---------------------------------------------------------------------------------------------
# benchmark (registered in rotornlp.bench as "sweep")
# ---------------------------------------------------------------------------------------------
def bench_sweep() -> dict:
    """Sweep on Dask: speed-up from 1 to 2 worker processes, and multi-start optima.

    Speed-up: a ply-angle analysis sweep (8 points, -40..30 deg) of the XV-15 problem on a
    LocalCluster of 1 and of 2 processes; the time of the points (cluster start reported
    apart). Multi-start: the ply + twist optimization (K1 = K2 = 0.5) started from 6 ply
    angles (-40..+40 deg, baseline twist and box) on 2 processes; starts whose optima agree
    to 1e-6 in the objective and 1e-3 deg in the ply angle are the same optimum."""
    problem = "problems/xv15.yaml"
    out: dict = {}
    params = {"section.layup.ply_angle_deg": parse_values("-40:30:8")}
    times = {}
    out["machine: CPUs / load average (1 min) at start"] = (
        f"{os.cpu_count()} / {os.getloadavg()[0]:.2f}")
    for n in (1, 2):
        res = run_sweep(problem, params, workers=n, progress=False)
        if res.failed:
            raise RuntimeError(f"sweep benchmark: {len(res.failed)} failed points")
        times[n] = res.timing["points_s"]
        out[f"{n} worker(s): points s"] = res.timing["points_s"]
        out[f"{n} worker(s): cluster start s"] = res.timing["cluster_start_s"]
        # the work of one point, as timed on its worker: it grows when the cores are shared
        out[f"{n} worker(s): mean s per point on its worker"] = float(
            np.mean(res.column("seconds")))
    out["speed-up 1 -> 2 workers"] = times[1] / times[2]
    out["load average (1 min) at the end"] = os.getloadavg()[0]
    starts = parse_values("-40:40:6")
    res = run_sweep(problem, {"section.layup.ply_angle_deg": starts}, optimize=True,
                    overrides=["design.study=ply_twist"], workers=2, progress=False)
    optima: list = []
    for r in res.rows:
        if r.get("status") != "optimal":
            continue
        for group in optima:
            if (abs(r["objective"] - group["objective"]) <= 1e-6 * abs(group["objective"])
                    and abs(r["ply_angle_deg"] - group["ply_angle_deg"]) <= 1e-3):
                group["starts"].append(r["section.layup.ply_angle_deg"])
                break
        else:
            optima.append({"objective": r["objective"], "ply_angle_deg": r["ply_angle_deg"],
                           "starts": [r["section.layup.ply_angle_deg"]]})
    out["multi-start (ply_twist): starts"] = len(starts)
    out["multi-start: optimal"] = sum(r.get("status") == "optimal" for r in res.rows)
    out["multi-start: distinct optima"] = len(optima)
    for k, group in enumerate(sorted(optima, key=lambda g: -g["objective"])):
        out[f"  optimum {k}: objective / ply deg / starts"] = (
            f"{group['objective']:.6f} / {group['ply_angle_deg']:.3f} / {group['starts']}")
    out["multi-start: points s (2 workers)"] = res.timing["points_s"]
    return out


if __name__ == "__main__":
    sys.exit(main())
