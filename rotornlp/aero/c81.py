"""C81 airfoil tables (the rotorcraft industry's c_l, c_d, c_m table format): reader, writer
and a smooth (C2) interpolant for ``airfoil.model: c81``.

Format (Bell's C-81 program, read by the comprehensive rotor codes; fixed-width fields):

    line 1      A30, 6I2: name, then NML NAL NMD NAD NMM NAM, the numbers of Mach numbers
                and angles of the lift, drag and moment tables
    per table   (c_l, then c_d, then c_m):
                the Mach numbers: 7 blank columns, then up to 9 fields of 7 (7X, 9F7.0),
                continued on further lines with 7X when more than 9;
                one row per angle of attack (deg): the angle in the first 7 columns, then the
                coefficient at each Mach number, 9 per line (10F7.0 / (7X, 9F7.0)).

The interpolant of each coefficient is CasADi's cubic B-spline through the table
(``ca.interpolant(..., 'bspline', ...)``): C2 in angle and Mach, so Ipopt keeps exact second
derivatives; it reproduces the table at its nodes. The Mach number it is evaluated at is the
smoothly capped M_eff of eq. 27 (rotornlp.aero.airfoil), so a table that reaches mach_cap
covers every evaluation in Mach; angles are those of atan2 (-180..180 deg), so a table
should cover -180..180 deg (the reader requires it). A table with kinks (corners in c_l at
stall) should be smoothed before it is written: a cubic spline through a corner overshoots
by a fraction of the jump in slope times the grid spacing.

Spanwise, the coefficients of the tables are interpolated linearly in thickness ratio
between the two tables that bracket the station (``C81Set``), like the section-data model.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from rotornlp.aero.airfoil import DEFAULT_MACH_SMOOTHING
from rotornlp.aero.sections import capped_mach

FIELD = 7
PER_LINE = 9


class C81Error(ValueError):
    """A malformed C81 file: the message names the file and the line."""


@dataclass(frozen=True)
class C81Block:
    """One coefficient table: mach (n_M,), alpha_deg (n_a,), values (n_a, n_M)."""

    mach: np.ndarray
    alpha_deg: np.ndarray
    values: np.ndarray


@dataclass(frozen=True)
class C81Table:
    """A C81 file: name and the c_l, c_d, c_m blocks."""

    name: str
    cl: C81Block
    cd: C81Block
    cm: C81Block

    def interpolants(self) -> tuple:
        """Cubic B-spline interpolants (alpha rad, M) -> c_l, c_d, c_m (module docstring)."""
        out = []
        for label, block in (("cl", self.cl), ("cd", self.cd), ("cm", self.cm)):
            out.append(ca.interpolant(
                f"c81_{label}", "bspline", [np.radians(block.alpha_deg), block.mach],
                np.asarray(block.values, dtype=float).ravel(order="F")))
        return tuple(out)


def _fields(line: str, start: int, count: int, where: str) -> list[float]:
    values = []
    for k in range(count):
        text = line[start + k * FIELD: start + (k + 1) * FIELD]
        try:
            values.append(float(text))
        except ValueError:
            raise C81Error(f"{where}: expected a number in columns {start + k * FIELD + 1}-"
                           f"{start + (k + 1) * FIELD}, got {text.strip()!r}") from None
    return values


def _read_block(lines: list[str], pos: int, n_mach: int, n_alpha: int, name: str, file: str):
    def line_at(p):
        if p >= len(lines):
            raise C81Error(f"{file}:{p + 1}: file ends inside the {name} table")
        return lines[p]

    mach = []
    while len(mach) < n_mach:
        count = min(PER_LINE, n_mach - len(mach))
        mach += _fields(line_at(pos), FIELD, count, f"{file}:{pos + 1}")
        pos += 1
    alpha, rows = [], []
    for _ in range(n_alpha):
        line = line_at(pos)
        alpha += _fields(line, 0, 1, f"{file}:{pos + 1}")
        row = []
        while len(row) < n_mach:
            count = min(PER_LINE, n_mach - len(row))
            row += _fields(line_at(pos), FIELD, count, f"{file}:{pos + 1}")
            pos += 1
        rows.append(row)
    mach, alpha = np.array(mach), np.array(alpha)
    if np.any(np.diff(mach) <= 0) or np.any(np.diff(alpha) <= 0):
        raise C81Error(f"{file}: the {name} table's Mach numbers and angles must increase")
    if alpha[0] > -180.0 or alpha[-1] < 180.0:
        raise C81Error(f"{file}: the {name} table must cover -180..180 deg "
                       f"(got {alpha[0]:g}..{alpha[-1]:g})")
    return C81Block(mach, alpha, np.array(rows)), pos


def read_c81(path) -> C81Table:
    """Read a C81 file (module docstring). Raises C81Error naming the file and line."""
    file = str(path)
    lines = Path(path).read_text(encoding="utf-8").splitlines()
    if not lines:
        raise C81Error(f"{file}:1: empty file")
    header = lines[0]
    counts = []
    for k in range(6):
        text = header[30 + 2 * k: 32 + 2 * k]
        if not text.strip().isdigit() or int(text) < 2:
            raise C81Error(f"{file}:1: header columns {31 + 2 * k}-{32 + 2 * k} must hold "
                           f"the count NML NAL NMD NAD NMM NAM (integers >= 2), got {text!r}")
        counts.append(int(text))
    pos = 1
    blocks = []
    for name, (n_mach, n_alpha) in zip(("CL", "CD", "CM"), (counts[0:2], counts[2:4],
                                                             counts[4:6]), strict=True):
        block, pos = _read_block(lines, pos, n_mach, n_alpha, name, file)
        blocks.append(block)
    return C81Table(header[:30].strip(), *blocks)


def _format_row(first: str, values) -> list[str]:
    out, chunk = [], [f"{v:7.4f}" if abs(v) < 10 else f"{v:7.3f}" for v in values]
    for k in range(0, len(chunk), PER_LINE):
        out.append((first if k == 0 else " " * FIELD) + "".join(chunk[k:k + PER_LINE]))
    return out


def write_c81(path, table: C81Table) -> None:
    """Write ``table`` in the C81 format (module docstring), 4 decimals per coefficient."""
    blocks = (table.cl, table.cd, table.cm)
    header = f"{table.name[:30]:<30}" + "".join(
        f"{len(b.mach):2d}{len(b.alpha_deg):2d}" for b in blocks)
    lines = [header]
    for b in blocks:
        machs = [f"{m:7.3f}" for m in b.mach]
        for k in range(0, len(machs), PER_LINE):
            lines.append(" " * FIELD + "".join(machs[k:k + PER_LINE]))
        for a, row in zip(b.alpha_deg, b.values, strict=True):
            lines += _format_row(f"{a:7.2f}", row)
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


@dataclass(frozen=True)
class C81Set:
    """C81 tables of a blade, blended linearly in thickness ratio.

    tables: ((t_c, C81Table), ...) sorted by t_c; thickness table (r_R, t_c) of the blade."""

    tables: tuple
    thickness_r_R: tuple
    thickness_t_c: tuple

    def _interpolants(self):
        cache = self.__dict__.get("_cache")
        if cache is None:
            cache = [(t_c, table.interpolants()) for t_c, table in self.tables]
            object.__setattr__(self, "_cache", cache)
        return cache

    def coefficients_at(self, r_R: float, lift_slope: float, mach_cap: float):
        """A function (alpha_e, M) -> (c_l, c_d, c_m, a) at station r_R: the tables blended
        by the station's t/c; a = lift_slope / sqrt(1 - M_eff^2) for eq. 12's
        non-circulatory terms."""
        t_c = float(np.interp(r_R, self.thickness_r_R, self.thickness_t_c))
        items = self._interpolants()
        t_cs = [t for t, _ in items]
        if t_c <= t_cs[0] or len(items) == 1:
            weights = [(1.0, items[0][1])]
        elif t_c >= t_cs[-1]:
            weights = [(1.0, items[-1][1])]
        else:
            k = int(np.searchsorted(t_cs, t_c)) - 1
            s = (t_c - t_cs[k]) / (t_cs[k + 1] - t_cs[k])
            weights = [(1.0 - s, items[k][1]), (s, items[k + 1][1])]

        def coefficients(alpha, mach):
            mach_eff = capped_mach(mach, mach_cap, DEFAULT_MACH_SMOOTHING)
            point = ca.vertcat(alpha, mach_eff)
            cl = cd = cm = 0.0
            for w, (f_cl, f_cd, f_cm) in weights:
                cl = cl + w * f_cl(point)
                cd = cd + w * f_cd(point)
                cm = cm + w * f_cm(point)
            return cl, cd, cm, lift_slope / ca.sqrt(1.0 - mach_eff**2)

        return coefficients
