"""Cost of the command-line jobs (issue 15): results/perf_benchmark.{json,md}.

    python results/make_perf_benchmark.py             # runs python -m rotornlp.bench jobs scaling
    python results/make_perf_benchmark.py --render    # the .md again from the stored .json
    python results/make_perf_benchmark.py --ab-base DIR   # main job of an older tree vs this
    python results/make_perf_benchmark.py --merge A.json B.json   # records of separate runs

The JSON is the record of ``python -m rotornlp.bench jobs scaling --json
results/perf_benchmark.json`` (every case: command, wall time, peak RSS, exit status, load
averages at its start and end, the result.json timing split); the Markdown tables are written
from it, never typed. A ``perf_benchmark.json`` without ``benchmarks`` records that the
benchmark has not been run (its ``note`` says why); the page then has the before/after table
of ``perf_ab.json`` only.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
INPUTS = ["perf_benchmark.json", "perf_ab.json"]
WRITES = ["perf_benchmark.json", "perf_ab.json"]
OUTPUT = "perf_benchmark.md"

LABELS = {
    "main": "main job (`python -m rotornlp.solve problems/xv15.yaml`, post-check included)",
    "ply": "`--set design.study=ply`",
    "analysis": "`--analysis`",
    "stability_cli": "`python -m rotornlp.stability problems/xv15.yaml` (fan diagram included)",
    "sand_full_no_stability": "SAND, full problem, `--no-stability`",
    "nested_fd_full": "nested-fd, full problem, `--no-stability`, capped",
}


def _load(values) -> str:
    return f"{values[0]:.1f}"


def jobs_table(details: dict) -> list[str]:
    lines = ["| job | run | wall s | peak RSS MB | exit | status | load at start / end |",
             "|---|---|---|---|---|---|---|"]
    for name, runs in details["cases"].items():
        for k, run in enumerate(runs):
            label = "cold (first)" if k == 0 and len(runs) > 1 else (
                "warm (repeat)" if k else "single")
            status = (run.get("timing") or {}).get("status", "")
            lines.append(f"| {LABELS.get(name, name)} | {label} | {run['wall_s']:.1f} | "
                         f"{run['peak_rss_MB']:.0f} | {run['exit']} | {status} | "
                         f"{_load(run['load_start'])} / {_load(run['load_end'])} |")
    return lines


def split_table(details: dict) -> list[str]:
    lines = ["| run | graph build s | start analysis s | Ipopt set-up s | Ipopt s | "
             "iterations | Ipopt ms / iteration | stability post-check s | wall s |",
             "|---|---|---|---|---|---|---|---|---|"]
    for k, run in enumerate(details["cases"]["main"]):
        t = run.get("timing") or {}
        if "solve_s" not in t:
            continue
        per = 1000 * t["solve_s"] / max(int(t.get("iterations") or 1), 1)
        lines.append(f"| {'cold' if k == 0 else 'warm'} | {t['build_s']:.2f} | "
                     f"{t.get('start_analysis_s', float('nan')):.2f} | {t['setup_s']:.2f} | "
                     f"{t['solve_s']:.2f} | {t.get('iterations')} | {per:.1f} | "
                     f"{t.get('stability_s', float('nan')):.2f} | {run['wall_s']:.1f} |")
    return lines


def scaling_table(details: dict, summary: dict) -> list[str]:
    lines = ["| elements N (1 + 6 N design variables) | wall s | peak RSS MB | status | build s | "
             "Ipopt set-up s | Ipopt s | iterations | post-check s | load at start |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for n, run in details["cases"].items():
        t = run.get("timing") or {}

        def num(key, t=t):
            return f"{t[key]:.2f}" if isinstance(t.get(key), (int, float)) else "-"

        lines.append(f"| {n} | {run['wall_s']:.1f} | "
                     f"{run['peak_rss_MB']:.0f} | {t.get('status', run['exit'])} | "
                     f"{num('build_s')} | {num('setup_s')} | {num('solve_s')} | "
                     f"{t.get('iterations', '-')} | {num('stability_s')} | "
                     f"{_load(run['load_start'])} |")
    lines.append("")
    lines.append(f"Growth exponent of the wall time, d log t / d log N (least squares over "
                 f"the three): **{summary['growth exponent (wall)']:.2f}**.")
    return lines


def run_ab(base_tree: Path, repeats: int = 1) -> list[dict]:
    """The main job of an older tree (``git archive COMMIT | tar -x -C DIR``) and of this
    one, alternating, each in its own process: a before/after ratio in one time window."""
    sys.path.insert(0, str(HERE.parent))
    from rotornlp.perf import run_case

    cases = []
    for k in range(repeats):
        for label, root in (("before", base_tree), ("after", HERE.parent)):
            out = Path(f"/tmp/rotornlp_ab_{label}_{k}")
            env_root = str(Path(root).resolve())
            old = os.environ.get("PYTHONPATH")
            os.environ["PYTHONPATH"] = env_root
            cwd = os.getcwd()
            os.chdir(env_root)
            try:
                case = run_case(["rotornlp.solve", "problems/xv15.yaml", "--quiet",
                                 "--out", str(out)])
            finally:
                os.chdir(cwd)
                if old is None:
                    os.environ.pop("PYTHONPATH")
                else:
                    os.environ["PYTHONPATH"] = old
            data = json.loads((out / "result.json").read_text())
            case.update(label=label, tree=env_root, timing=data["timing"],
                        status=data["status"], objective=data["objective"])
            cases.append(case)
    return cases


def ab_table(cases: list[dict]) -> list[str]:
    keys = ("build_s", "start_analysis_s", "setup_s", "solve_s", "stability_s")
    lines = ["| run | wall s | graph build s | start analysis s | Ipopt set-up s | Ipopt s | "
             "post-check s | peak RSS MB | status | objective | load at start / end |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for case in cases:
        t = case["timing"]
        cells = " | ".join(f"{t[k]:.1f}" for k in keys)
        lines.append(f"| {case['label']} | {case['wall_s']:.1f} | {cells} | "
                     f"{case['peak_rss_MB']:.0f} | {case['status']} | "
                     f"{case['objective']:.15f} | {_load(case['load_start'])} / "
                     f"{_load(case['load_end'])} |")
    before = [c for c in cases if c["label"] == "before"]
    after = [c for c in cases if c["label"] == "after"]
    if before and after:
        lines += ["", "before / after: " + ", ".join(
            f"{name} {before[0]['timing'][k] / after[0]['timing'][k]:.2f}"
            for name, k in (("graph build", "build_s"), ("Ipopt", "solve_s"),
                            ("post-check", "stability_s")))
            + f", wall {before[0]['wall_s'] / after[0]['wall_s']:.2f}. The Ipopt set-up is "
            f"the same work in both runs (ratio "
            f"{before[0]['timing']['setup_s'] / after[0]['timing']['setup_s']:.2f}): that is "
            "the spread of this time window, and only a ratio well beyond it is a result."]
    return lines


def markdown(record: dict) -> str:
    out = ["# Cost of the command-line jobs (issue 15)", "",
           "Written by `results/make_perf_benchmark.py` from `perf_benchmark.json` (the record "
           "of `" + record["command"] + "` with `--json`). Each job runs "
           "in its own Python process as a user types it; wall time from process start to "
           "exit, peak RSS of that process (`os.wait4`). Started "
           f"{record['started_utc']} on {record['cpus']} CPUs, load average "
           f"{_load(record['load_average_start'])} at the start and "
           f"{_load(record.get('load_average_end', [float('nan')]))} at the end: the machine "
           "is shared, compare cases of this run with each other, not with another run.", ""]
    if record.get("note"):
        out += [f"Note: {record['note']}.", ""]
    bench = record["benchmarks"]
    if "jobs" in bench:
        details, summary = bench["jobs"]["details"], bench["jobs"]["results"]
        out += ["## Jobs, cold and warm", ""] + jobs_table(details) + [""]
        out += ["Split of the main job (its result.json `timing`):", ""]
        out += split_table(details) + [""]
        key = next(k for k in summary if k.startswith("nested-fd / SAND"))
        out += [f"SAND against nested-fd on the full problem (nested capped at "
                f"{details['nested_time_limit_s']:g} s, status "
                f"`{summary['nested-fd status at the cap']}`): nested-fd / SAND wall time "
                f"{'>= ' if key.endswith('>=') else ''}**{summary[key]:.3g}**.", ""]
    if "scaling" in bench:
        details, summary = bench["scaling"]["details"], bench["scaling"]["results"]
        out += ["## Main job against the number of elements", ""]
        out += scaling_table(details, summary) + [""]
    return "\n".join(out) + "\n"


def ab_markdown(cases: list[dict], cpus: int) -> str:
    out = ["## Main job before and after (one time window)", "",
           "Written by `results/make_perf_benchmark.py --ab-base DIR` from `perf_ab.json`: the "
           "main job of the tree in DIR (`before`) and of this tree (`after`), alternating, "
           f"each in its own process on the shared {cpus}-core machine; its result.json split. "
           "Under this load every number is many times its quiet value; the ratios are the "
           "result.", ""]
    return "\n".join(out + ab_table(cases)) + "\n"


def render(data: dict) -> str:
    """perf_benchmark.md from perf_benchmark.json and perf_ab.json (nothing run)."""
    record, ab = data["perf_benchmark.json"], data["perf_ab.json"]
    if "benchmarks" in record:
        parts = [markdown(record)]
    else:
        parts = ["# Cost of the command-line jobs (issue 15)\n\n`perf_benchmark.json` records "
                 f"no benchmark run ({record['note']}): `python results/make_perf_benchmark.py` "
                 "runs `python -m rotornlp.bench jobs scaling` (tens of minutes on a quiet "
                 "machine).\n"]
    if ab.get("cases"):
        parts.append(ab_markdown(ab["cases"], ab["cpus"]))
    return "\n".join(parts)


def compute(out, quick=False, argv=()) -> None:
    """Run the benchmark (or merge records, or the before/after main job) -> out/*.json."""
    parser = argparse.ArgumentParser(prog="make_perf_benchmark.py")
    parser.add_argument("--benchmarks", nargs="*", default=["jobs", "scaling"])
    parser.add_argument("--merge", nargs="+", metavar="JSON",
                        help="combine the records of separate bench runs (e.g. jobs and "
                             "scaling run at the same time) into perf_benchmark.json")
    parser.add_argument("--ab-base", metavar="DIR",
                        help="only the before/after main job against the tree in DIR "
                             "(perf_ab.json)")
    args = parser.parse_args(list(argv))
    out = Path(out)
    if args.ab_base:
        (out / "perf_ab.json").write_text(json.dumps(
            {"base_tree": args.ab_base, "cpus": os.cpu_count(),
             "cases": run_ab(Path(args.ab_base))}, indent=2) + "\n")
    elif args.merge:
        records = [json.loads(Path(p).read_text()) for p in args.merge]
        merged = dict(records[0])
        merged["command"] = "; ".join(r["command"] for r in records)
        merged["note"] = (f"{len(records)} bench processes run at the same time "
                          "(their cases disturb each other as much as the other load)")
        merged["load_average_end"] = records[-1].get("load_average_end")
        merged["finished_utc"] = max(r.get("finished_utc", "") for r in records)
        merged["benchmarks"] = {k: v for r in records for k, v in r["benchmarks"].items()}
        (out / "perf_benchmark.json").write_text(json.dumps(merged, indent=2) + "\n")
    else:
        subprocess.run([sys.executable, "-m", "rotornlp.bench", *args.benchmarks,
                        "--json", str((out / "perf_benchmark.json").resolve())],
                       check=True, cwd=HERE.parent)
    for name in WRITES:  # the page renders from both; one not measured here is "not run"
        if not (out / name).exists():
            (out / name).write_text(json.dumps({"status": "not run", "note": "not measured",
                                                "cases": []}) + "\n")


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
