"""Sweep benchmark (issue 7): Dask speed-up from 1 to 2 worker processes and the multi-start
optima, re-measured and put beside the idle reference.

    python results/make_sweep_benchmark.py        # about a minute on an idle 2-core machine
    python results/make_sweep_benchmark.py --render    # the .md again from the stored .json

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


def _number(text: str):
    """A printed value as int or float when it is one, else the text."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _text(value) -> str:
    return f"{value:.4g}" if isinstance(value, float) else str(value)


INPUTS = ("sweep_benchmark.json",)
OUTPUT = "sweep_benchmark.md"
LOADED_PER_CPU = 0.5  # 1-min load per CPU above which a run's times are not the machine's


def idle_reference() -> dict:
    """The idle reference sweep_benchmark_idle.txt, parsed (its printed values and the
    1-min load at its start)."""
    text = IDLE.read_text()
    match = re.search(r"at start\s+\d+ / ([0-9.]+)", text)
    return {"source": IDLE.name,
            "values": {k: _number(v) for k, v in parse_printed(text).items()},
            "load_at_start": match.group(1) if match else "?"}


def compute(out: Path = HERE, quick: bool = False, argv=()) -> None:
    """Run ``python -m rotornlp.bench sweep`` into out/sweep_benchmark.json and add the
    parsed idle reference and the load threshold to it."""
    path = Path(out) / "sweep_benchmark.json"
    run = subprocess.run([sys.executable, "-m", "rotornlp.bench", "sweep", "--json",
                          str(path)], cwd=ROOT, capture_output=True, text=True)
    if run.returncode != 0:
        raise RuntimeError(run.stdout + run.stderr)
    print(run.stdout, end="")
    record = json.loads(path.read_text())
    record["idle_reference"] = idle_reference()
    record["loaded_per_cpu"] = LOADED_PER_CPU
    path.write_text(json.dumps(record, indent=1) + "\n")


def render(record: dict) -> str:
    """sweep_benchmark.md from sweep_benchmark.json (this run and the parsed idle one)."""
    now = record["benchmarks"]["sweep"]["results"]
    idle = record["idle_reference"]["values"]
    idle_load = record["idle_reference"]["load_at_start"]
    cpus = record["cpus"]
    start_load = record["load_average_start"][0]
    limit = record["loaded_per_cpu"]
    loaded = start_load > limit * cpus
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
        lines += [f"The machine was idle enough (1-min load below {limit:g} per CPU at the start) "
                  "for this run to stand beside the idle reference.", ""]
    lines += ["| quantity | idle reference (sweep_benchmark_idle.txt) | this run |",
              "|---|---|---|"]
    for key, label in ROWS.items():
        lines.append(f"| {label} | {_text(idle[key]) if key in idle else '—'} | "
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
    return "\n".join(lines)


if __name__ == "__main__":
    import _pipeline

    sys.exit(_pipeline.main(sys.modules[__name__]))
