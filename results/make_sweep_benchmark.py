"""Sweep benchmark (issue 7): Dask speed-up from 1 to 2 worker processes and the multi-start
optima, re-measured and put beside the idle reference.

    python results/make_sweep_benchmark.py        # about a minute on an idle 2-core machine
    python results/make_sweep_benchmark.py --md-only   # the .md again from the stored .json

runs ``python -m rotornlp.bench sweep --json results/sweep_benchmark.json`` (the benchmark is
rotornlp.sweep.bench_sweep: 8 ply-angle analyses of the XV-15 problem on a LocalCluster of 1
and of 2 processes; the ply + twist optimization from 6 ply angles -40..40 deg on 2
processes) and writes results/sweep_benchmark.md: this run's numbers and load averages beside
the reference measurement on the idle machine, results/sweep_benchmark_idle.txt (raw output
of the same benchmark; its header says when and how it was made). A speed-up measured while
other jobs share the two cores is not the machine's: the .md says so when the load average at
the start exceeded 0.5 per CPU.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
JSON = HERE / "sweep_benchmark.json"
MD = HERE / "sweep_benchmark.md"
IDLE = HERE / "sweep_benchmark_idle.txt"

#: rows of the comparison table: benchmark key -> label
ROWS = {
    "1 worker(s): points s": "8 analyses, 1 worker (s)",
    "2 worker(s): points s": "8 analyses, 2 workers (s)",
    "speed-up 1 -> 2 workers": "speed-up 1 -> 2 workers",
    "1 worker(s): mean s per point on its worker": "mean s per point on its worker, 1 worker",
    "2 worker(s): mean s per point on its worker": "mean s per point on its worker, 2 workers",
    "multi-start (ply_twist): starts": "multi-start: starts",
    "multi-start: optimal": "multi-start: optimal",
    "multi-start: distinct optima": "multi-start: distinct optima",
    "  optimum 0: objective / ply deg / starts": "optimum 0: objective / ply deg / starts",
    "  optimum 1: objective / ply deg / starts": "optimum 1: objective / ply deg / starts",
    "multi-start: points s (2 workers)": "multi-start wall time, 2 workers (s)",
}


def parse_printed(text: str) -> dict:
    """The ``key value`` lines printed by ``python -m rotornlp.bench`` (key padded to 45)."""
    out = {}
    for line in text.splitlines():
        if not line.startswith("   ") or line.startswith("   =="):
            continue
        key, value = line[3:48].rstrip(), line[48:].strip()
        if key:
            out[key] = value
    return out


def _text(value) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


def main(argv=None) -> int:
    """``--md-only``: rewrite the .md from the stored sweep_benchmark.json (no new run)."""
    argv = sys.argv[1:] if argv is None else argv
    printed = ""
    if "--md-only" not in argv:
        run = subprocess.run([sys.executable, "-m", "rotornlp.bench", "sweep", "--json",
                              str(JSON)], cwd=ROOT, capture_output=True, text=True)
        if run.returncode != 0:
            print(run.stdout + run.stderr, file=sys.stderr)
            return run.returncode
        printed = run.stdout
    record = json.loads(JSON.read_text())
    now = record["benchmarks"]["sweep"]["results"]
    idle_text = IDLE.read_text()
    idle = parse_printed(idle_text)
    cpus = record["cpus"]
    start_load = record["load_average_start"][0]
    loaded = start_load > 0.5 * cpus
    match = re.search(r"at start\s+\d+ / ([0-9.]+)", idle_text)
    idle_load = match.group(1) if match else "?"
    lines = [
        "# Sweep benchmark: 1 -> 2 Dask worker processes, multi-start optima",
        "",
        "Made by `python results/make_sweep_benchmark.py`, which runs "
        "`python -m rotornlp.bench sweep --json results/sweep_benchmark.json` "
        "(rotornlp.sweep.bench_sweep: 8 ply-angle analyses of the XV-15 problem, -40..30 deg, "
        "on a LocalCluster of 1 and of 2 processes; the ply + twist optimization, K1 = K2 = "
        "0.5, from 6 ply angles -40..40 deg on 2 processes, optima equal to 1e-6 in the "
        "objective and 1e-3 deg in the ply angle counted as one).",
        "",
        f"This run: {record['started_utc']} to {record['finished_utc']}, {cpus} CPUs, "
        f"load average (1/5/15 min) {', '.join(f'{v:.2f}' for v in record['load_average_start'])}"
        f" at the start and "
        f"{', '.join(f'{v:.2f}' for v in record['load_average_end'])} at the end.",
        "",
    ]
    if loaded:
        lines += [
            f"**The machine was loaded** (1-min load {start_load:.2f} on {cpus} CPUs at the "
            "start: other jobs shared the cores), so this run's times and speed-up are not "
            "the machine's. The reference is the idle measurement "
            f"(`sweep_benchmark_idle.txt`, load {idle_load} at the start).",
            "",
        ]
    else:
        lines += ["The machine was idle enough (1-min load below 0.5 per CPU at the start) "
                  "for this run to stand beside the idle reference.", ""]
    lines += ["| quantity | idle reference (sweep_benchmark_idle.txt) | this run |",
              "|---|---|---|"]
    for key, label in ROWS.items():
        lines.append(f"| {label} | {idle.get(key, '—')} | "
                     f"{_text(now[key]) if key in now else '—'} |")
    lines += ["", "Reading. The 8 points are independent analyses, so the ideal speed-up on 2 "
              "cores is 2 (4 points per worker)."]
    for label, values in (("Idle reference", idle), ("This run", now)):
        try:
            one = float(values["1 worker(s): mean s per point on its worker"])
            two = float(values["2 worker(s): mean s per point on its worker"])
            wall = float(values["2 worker(s): points s"])
        except (KeyError, ValueError):
            continue
        lines[-1] += (f" {label}: one point took {one:.3g} s on its worker with 1 worker and "
                      f"{two:.3g} s with 2 ({100 * (two / one - 1):+.1f} %); with 2 workers the "
                      f"points' work (8 x {two:.3g} s over 2 workers = {4 * two:.3g} s) is "
                      f"{100 * 4 * two / wall:.0f} % of the wall time of the points.")
    lines[-1] += (" The multi-start counts do not depend on the load (the same work on every "
                  "run); the times do.")
    lines.append("")
    MD.write_text("\n".join(lines))
    print(printed, end="")
    print(f"written: {MD}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
