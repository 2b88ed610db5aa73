"""A run's output folder (``--out``): checked before any work, its files written as one set.

:func:`check_output_dir` is called by the command lines before anything is loaded or solved:
an ``--out`` that cannot be a writable folder (an existing file, a path under a file, a place
without write permission) is a one-line ProblemError("--out", ...), exit status 2.

:func:`publish` writes a run's files (result.json, report.md, PNGs) into a temporary folder
beside ``--out`` and puts them in place only once all of them are written, so an error or an
interrupt (Ctrl-C) while writing leaves the folder as it was. The files of an earlier run
that the new set does not contain (a stale report.md or plot) are removed with it, so
result.json, report.md and the plots in one folder always come from one run. A run without a
result (a failed or time-limited solve, an analysis that did not converge) never replaces an
earlier run's result: the earlier files stay and the failed attempt's result.json is written
beside them as ``failed_attempt.json`` (its ``status`` says what it is, and its
``kept_result`` names the file it did not replace).
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable
from pathlib import Path

from rotornlp.errors import ProblemError

#: the files a run writes (and a later run replaces); nothing else in --out is touched
RUN_FILES = ("result.json", "report.md", "failed_attempt.json")
RUN_SUFFIX = ".png"
FAILED_ATTEMPT = "failed_attempt.json"


def check_output_dir(out, flag: str = "--out") -> Path:
    """``out`` as a Path after checking that it is (or can be made) a writable folder; a
    one-line ProblemError(flag, ...) otherwise. Creates nothing: a probe folder is made and
    removed in ``out`` or in its nearest existing ancestor."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ProblemError(flag, f"{out} is a file, not a folder")
    ancestor = out
    while not ancestor.exists():
        if ancestor.parent == ancestor:
            break
        ancestor = ancestor.parent
    if ancestor.exists() and not ancestor.is_dir():
        raise ProblemError(flag, f"cannot create {out}: {ancestor} is a file")
    try:
        # ``out`` itself when it exists, else where its first missing folder will be made
        os.rmdir(tempfile.mkdtemp(prefix=".rotornlp-write-check-", dir=ancestor))
    except OSError as exc:
        raise ProblemError(flag, f"cannot write to {out}: {exc.strerror or exc}") from None
    return out


def is_result(data: dict) -> bool:
    """A run with a result: a converged analysis or an optimum (optimal, unstable, ...)."""
    if data.get("mode") == "analysis":
        return data.get("status") == "converged"
    return bool(data.get("design"))


def _earlier_result(out: Path) -> dict | None:
    try:
        data = json.loads((out / "result.json").read_text())
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) and is_result(data) else None


def _ours(path: Path) -> bool:
    return path.is_file() and (path.name in RUN_FILES or path.suffix == RUN_SUFFIX)


def publish(out, data: dict, write: Callable[[Path], None], warn=None) -> Path:
    """Write a run's files with ``write(folder)`` into a temporary folder beside ``out`` and
    put them in place (see the module docstring). Returns the path of the result.json
    written (``failed_attempt.json`` when an earlier result was kept). ``warn(text)``
    reports a kept earlier result."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.partial-", dir=out.parent))
    try:
        write(staging)
        out.mkdir(parents=True, exist_ok=True)
        if not is_result(data) and _earlier_result(out) is not None:
            attempt = json.loads((staging / "result.json").read_text())
            attempt["kept_result"] = str(out / "result.json")
            attempt["note"] = ("a failed attempt: the earlier result in this folder was kept; "
                               "this is not a result")
            tmp = staging / FAILED_ATTEMPT
            tmp.write_text(json.dumps(attempt, indent=2))
            os.replace(tmp, out / FAILED_ATTEMPT)
            if warn:
                warn(f"warning: the run ended '{data.get('status')}': the earlier result in "
                     f"{out} is kept; this attempt is {out / FAILED_ATTEMPT}")
            return out / FAILED_ATTEMPT
        new = sorted(p.name for p in staging.iterdir() if p.is_file())
        trash = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
        for path in out.iterdir():  # the earlier run's files, moved aside first
            if _ours(path):
                os.replace(path, trash / path.name)
        for name in sorted(new, key=lambda n: n == "result.json"):  # result.json last
            os.replace(staging / name, out / name)
        shutil.rmtree(trash, ignore_errors=True)
        return out / "result.json"
    finally:
        shutil.rmtree(staging, ignore_errors=True)
