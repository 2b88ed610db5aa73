"""The convention every ``results/make_<name>.py`` follows (results/README.md, "Convention").

A results script defines, at module level (importing it runs nothing):

* ``INPUTS``: the JSON files (names in results/) its markdown is rendered from, the first one
  the JSON its own compute step writes (``paper_values.json`` holds the paper's published
  numbers, with the table or figure each comes from);
* ``OUTPUT``: the markdown file it writes (``<name>.md``);
* ``WRITES`` (optional, default ``INPUTS[:1]``): the JSON files its compute step writes
  (make_all.py must run it before every script that reads them);
* ``compute(out, quick=False, argv=())``: the expensive step -- solves, writes
  ``out/<name>.json`` (and figures); ``argv`` are the script's own options;
* ``render(data) -> str``: pure, JSON -> markdown, no solving; ``data`` is the parsed
  ``INPUTS[0]`` when there is one input, else a dict {file name: parsed JSON}. Every number of
  the markdown comes from ``data`` (f-strings on its fields); prose may stay in the template.

``main(module)`` is the command line of every script::

    python results/make_<name>.py            # compute, then render
    python results/make_<name>.py --render   # the markdown again from the stored JSON only
    python results/make_<name>.py --quick --out DIR   # where the script has a quick subset

``tests/test_results_render.py`` re-renders every script that defines ``render`` from the
stored JSON and compares with the stored markdown byte for byte.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent


def input_path(name: str, directory: Path = HERE) -> Path:
    """``directory/name`` when it exists, else the stored ``results/name`` (a quick run into
    another directory renders what it did not recompute from the stored JSON)."""
    path = Path(directory) / name
    return path if path.exists() else HERE / name


def read_inputs(module, directory: Path = HERE):
    """The ``data`` argument of ``module.render``: the parsed JSON of ``module.INPUTS``."""
    data = {name: json.loads(input_path(name, directory).read_text())
            for name in module.INPUTS}
    return data[module.INPUTS[0]] if len(module.INPUTS) == 1 else data


def render_to_file(module, directory: Path = HERE) -> Path:
    """Write ``directory/module.OUTPUT`` = ``module.render(read_inputs(module, directory))``."""
    path = Path(directory) / module.OUTPUT
    path.write_text(module.render(read_inputs(module, directory)))
    return path


def main(module, argv=None) -> int:
    """Command line of a results script: compute (unless ``--render``), then render."""
    doc = (module.__doc__ or module.__name__).strip().splitlines()[0]
    parser = argparse.ArgumentParser(description=doc)
    parser.add_argument("--render", action="store_true",
                        help=f"only rewrite {module.OUTPUT} from the stored JSON (no solving)")
    parser.add_argument("--quick", action="store_true",
                        help="the script's quick subset (few points), if it has one")
    parser.add_argument("--out", default=str(HERE),
                        help="directory of the JSON, figures and markdown (default results/)")
    args, rest = parser.parse_known_args(argv)
    out = Path(args.out)
    if args.quick and not getattr(module, "QUICK", False):
        parser.error("this script has no quick subset (QUICK is not set)")
    if args.render:
        if rest:
            parser.error(f"--render takes no other options: {' '.join(rest)}")
    else:
        out.mkdir(parents=True, exist_ok=True)
        module.compute(out, quick=args.quick, argv=rest)
    print(f"wrote {render_to_file(module, out)}")
    return 0
