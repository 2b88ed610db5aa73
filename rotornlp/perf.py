"""End-to-end cost of the command-line jobs, each in its own process (``python -m rotornlp.bench
jobs`` and ``scaling``; results/make_perf_benchmark.py writes results/perf_benchmark.md).

Every case runs the command a user types, in a fresh Python process, and reads from the
operating system the wall time from process start to exit (imports, problem validation,
graph build, Ipopt set-up, the solve, the stability post-check and the files written) and
the peak resident memory of that process (``os.wait4`` rusage ``ru_maxrss``, which counts
CasADi's C++ allocations; tracemalloc would see only Python's). The split of the main job
(build, start analysis, Ipopt set-up, Ipopt iterations, post-check) is its result.json
``timing`` block. The load averages before and after each case are recorded beside it: the
machine is shared, and a ratio is only meaningful between cases of one run.

"Cold" is the first run in a process tree after the operating system's page cache of the
Python packages may have been dropped, "warm" the same command repeated at once. rotornlp
keeps no on-disk cache of graphs or compiled code (the README says why: the main job's
exact Hessian is 6.0 million SX instructions, 217 MB of generated C with the other
derivative Functions), so cold and warm differ only by the page cache of the imports; both
are measured to show it.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

PROBLEM = "problems/xv15.yaml"


def run_case(args: list[str], timeout: float | None = None) -> dict:
    """Run ``python -m <args>`` in a fresh process: wall time (s), peak RSS (MB), exit code,
    load averages at start and end, and the last lines of its stderr."""
    load_start = os.getloadavg()
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        start = time.perf_counter()
        proc = subprocess.Popen([sys.executable, "-m", *args], stdout=out, stderr=err)
        deadline = None if timeout is None else start + timeout
        while True:
            pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
            if pid:
                break
            if deadline is not None and time.perf_counter() > deadline:
                proc.kill()
                pid, status, usage = os.wait4(proc.pid, 0)
                break
            time.sleep(0.02)
        wall = time.perf_counter() - start
        proc.returncode = os.waitstatus_to_exitcode(status)
        err.seek(0)
        tail = err.read().decode(errors="replace").strip().splitlines()[-3:]
    return {"command": "python -m " + " ".join(args), "wall_s": wall,
            "peak_rss_MB": usage.ru_maxrss / 1024.0, "exit": proc.returncode,
            "load_start": list(load_start), "load_end": list(os.getloadavg()),
            "stderr_tail": tail}


def _timing(out_dir: Path) -> dict:
    path = out_dir / "result.json"
    if not path.exists():
        return {}
    data = json.loads(path.read_text())
    timing = dict(data.get("timing") or {})
    timing.pop("rebuilt", None)
    timing["status"] = data.get("status")
    timing["iterations"] = (data.get("ipopt") or {}).get("iterations")
    timing["objective"] = data.get("objective")
    return timing


def jobs(repeats: int = 2, nested_time_limit: float = 600.0) -> dict:
    """The command-line jobs of the README, each in its own process, ``repeats`` times in a
    row (the first is the cold run): the main job with its stability post-check, the ply
    study, ``--analysis``, ``python -m rotornlp.stability``, and SAND against nested-fd on
    the full problem with the nested run capped at ``nested_time_limit`` seconds."""
    out: dict = {"cases": {}}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cases = {
            "main": ["rotornlp.solve", PROBLEM, "--quiet"],
            "ply": ["rotornlp.solve", PROBLEM, "--set", "design.study=ply", "--quiet"],
            "analysis": ["rotornlp.solve", PROBLEM, "--analysis", "--quiet"],
            "stability_cli": ["rotornlp.stability", PROBLEM],
        }
        for name, args in cases.items():
            runs = []
            for k in range(repeats):
                target = tmp / f"{name}_{k}"
                case = run_case([*args, "--out", str(target)])
                case["timing"] = _timing(target)
                runs.append(case)
            out["cases"][name] = runs
        nested_dir = tmp / "nested"
        nested = run_case(["rotornlp.solve", PROBLEM, "--strategy", "nested-fd",
                           "--time-limit", str(nested_time_limit), "--no-stability",
                           "--quiet", "--out", str(nested_dir)],
                          timeout=nested_time_limit + 600.0)
        nested["timing"] = _timing(nested_dir)
        sand_dir = tmp / "sand_nostab"
        sand = run_case(["rotornlp.solve", PROBLEM, "--no-stability", "--quiet",
                         "--out", str(sand_dir)])
        sand["timing"] = _timing(sand_dir)
        out["cases"]["nested_fd_full"] = [nested]
        out["cases"]["sand_full_no_stability"] = [sand]
    out["nested_time_limit_s"] = nested_time_limit
    summary = {}
    for name, runs in out["cases"].items():
        summary[f"{name}: cold s"] = runs[0]["wall_s"]
        summary[f"{name}: peak RSS MB"] = runs[0]["peak_rss_MB"]
        summary[f"{name}: exit"] = runs[0]["exit"]
        if len(runs) > 1:
            summary[f"{name}: warm s"] = min(r["wall_s"] for r in runs[1:])
            summary[f"{name}: cold / warm"] = runs[0]["wall_s"] / summary[f"{name}: warm s"]
    main_timing = out["cases"]["main"][-1]["timing"]
    for key in ("build_s", "start_analysis_s", "setup_s", "solve_s", "stability_s",
                "iterations"):
        if key in main_timing:
            summary[f"main (last run): {key}"] = main_timing[key]
    nested_status = nested["timing"].get("status")
    summary["nested-fd status at the cap"] = nested_status
    ratio = nested["wall_s"] / sand["wall_s"]
    # a nested run stopped by its time limit gives a lower bound of the ratio
    summary["nested-fd / SAND (wall)" + (" >=" if nested_status != "optimal" else "")] = ratio
    out["summary"] = summary
    return out


def refined_document(document: dict, elements: int) -> dict:
    """A copy of the problem document with ``blade.elements = elements``: every per-element
    list (a list of blade.elements numbers outside the r_R tables) interpolated linearly at the
    new element midpoints (uniform elements from the root cut-out to the tip)."""
    import copy

    doc = copy.deepcopy(document)
    old = int(doc["blade"]["elements"])
    start = float(doc["rotor"]["root_offset_r_R"])
    mid_old = start + (1 - start) * (np.arange(old) + 0.5) / old
    mid_new = start + (1 - start) * (np.arange(elements) + 0.5) / elements

    def walk(node):
        if isinstance(node, dict):
            if "r_R" in node:
                return node
            return {k: walk(v) for k, v in node.items()}
        if isinstance(node, list) and len(node) == old and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in node):
            return np.interp(mid_new, mid_old, np.asarray(node, dtype=float)).tolist()
        return node

    doc = walk(doc)
    doc["blade"]["elements"] = elements
    return doc


def scaling(element_counts=(12, 24, 48), timeout: float = 900.0) -> dict:
    """The main job (with its stability post-check) at 12, 24 and 48 elements, each in its
    own process (killed after ``timeout`` s): wall time, peak RSS, the result.json split,
    and the growth exponent d log(time) / d log(N) of a least-squares line."""
    import yaml

    from rotornlp.problem import read_document

    document = read_document(PROBLEM)
    out: dict = {"cases": {}}
    walls = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for n in element_counts:
            path = tmp / f"xv15_{n}.yaml"
            path.write_text(yaml.safe_dump(refined_document(document, n)))
            target = tmp / f"out_{n}"
            case = run_case(["rotornlp.solve", str(path), "--quiet", "--out", str(target)],
                            timeout=timeout)
            case["timing"] = _timing(target)
            out["cases"][str(n)] = case
            walls.append(case["wall_s"])
    log_n = np.log(np.asarray(element_counts, dtype=float))
    summary = {}
    for n, wall in zip(element_counts, walls, strict=True):
        case = out["cases"][str(n)]
        summary[f"N={n}: wall s"] = wall
        summary[f"N={n}: peak RSS MB"] = case["peak_rss_MB"]
        summary[f"N={n}: status"] = case["timing"].get("status")
        for key in ("build_s", "setup_s", "solve_s", "stability_s", "iterations"):
            if key in case["timing"]:
                summary[f"N={n}: {key}"] = case["timing"][key]
    summary["growth exponent (wall)"] = float(np.polyfit(log_n, np.log(walls), 1)[0])
    out["summary"] = summary
    return out
