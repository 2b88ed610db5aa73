"""Airfoil envelope and box-beam geometry checks: "box inside the airfoil", thin-wall ratios.

Airfoil envelope
----------------
The XV-15 blade uses NACA 64-series sections (64-935 ... 64-208). Two symmetric thickness
forms are available (``thickness_form``), both the half thickness y_t about the chord line at
x = (distance from the leading edge) / c in [0, 1], scaled to the local thickness ratio:

* ``naca64``: the NACA 64-series basic thickness forms of Abbott & von Doenhoff, Theory of
  Wing Sections (1959), App. I (64-006, -008, -009, -010, -012, -015, -018, -021). The
  ordinates below are the PDAS recomputation of those tables (R. Carmichael, Public Domain
  Aeronautical Software, "Appendix I - Tables of Profiles", program naca456; public copy in
  the repository kurtsansom/pdas, docs/source/profiles.rst), in per cent of chord. Each table
  is fitted once by least squares with

      y_t / (t c) = a0 sqrt(x) + a1 x + a2 x^2 + ... + a7 x^7

  (C-infinity for x > 0; largest deviation from the 26 tabulated points 0.0024 t, i.e.
  < 0.1 mm on this blade, tests/test_section_geometry_naca64.py), and the coefficients are
  interpolated linearly in t/c between the bracketing tables (the normalized shape changes
  slowly with t/c: interpolating 64-010 from 64-009 and 64-012 misses its table by < 5e-4 t).
  Outside 0.06 <= t/c <= 0.21 the end table's normalized shape is used (the XV-15 root
  sections, t/c up to 0.35, keep the 64-021 shape, maximum thickness near x = 0.35). t/c must
  be numeric (it is data).
* ``naca4``: the symmetric NACA 4-digit form (Abbott & von Doenhoff eq. 6.2), the envelope of
  earlier versions:

      y_t(x) = 5 (t/c) c [0.2969 sqrt(x) - 0.1260 x - 0.3516 x^2 + 0.2843 x^3 - 0.1015 x^4]

  maximum thickness at x = 0.30; it is thicker than the 64-series ahead of x ~ 0.3 (by 21 %
  of the local thickness at x = 0.10, where the box's front face sits) and thinner behind.

Camber is ignored (the box is centred on the chord line): the 64-series sections of the blade
are lightly cambered (design c_l 0.1-0.9), and the half-thickness about the mean line is what
bounds the box.

Both envelopes are concave over the spar region (naca4 on all of (0, 1]; the 64-series up to
x ~ 0.7, where the tables have an inflection, checked in the tests on 0.02 <= x <= 0.65), so a
straight box edge whose two end corners lie under the envelope lies under it everywhere:
four corner checks (two by symmetry about the chord) decide containment for a box inside
that region.

Coordinates follow the package convention: x2 is chordwise from the beam reference line
(the quarter chord by default), positive toward the leading edge. A box whose centre is at
x2 = center_x2 spans, in fractions of chord from the leading edge,

    x_front = x_ref - (center_x2 + width / 2) / c,   x_rear = x_ref - (center_x2 - width / 2) / c

with x_ref = reference_x_c (0.25).

All functions accept floats / numpy arrays (one value per element) and CasADi SX/MX symbols
through the same CasADi code path; numeric inputs give numpy output.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

# NACA 4-digit thickness polynomial (open trailing edge), Abbott & von Doenhoff (1959), eq. 6.2
NACA4_COEFFICIENTS = (0.2969, -0.1260, -0.3516, 0.2843, -0.1015)

THICKNESS_FORMS = ("naca64", "naca4")

# NACA 64-series basic thickness forms, Abbott & von Doenhoff App. I as recomputed by PDAS
# (module docstring; kurtsansom/pdas docs/source/profiles.rst): stations x and half
# thicknesses y in per cent of chord, keyed by t/c.
NACA64_STATIONS = (0.0, 0.5, 0.75, 1.25, 2.5, 5.0, 7.5, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0,
                   40.0, 45.0, 50.0, 55.0, 60.0, 65.0, 70.0, 75.0, 80.0, 85.0, 90.0, 95.0,
                   100.0)
NACA64_ORDINATES = {
    0.06: (0.0, 0.4918, 0.5954, 0.7517, 1.0216, 1.4022, 1.6897, 1.9237, 2.2931, 2.5675,
           2.7675, 2.9020, 2.9761, 2.9855, 2.9133, 2.7685, 2.5688, 2.3244, 2.0441, 1.7359,
           1.4078, 1.0697, 0.7351, 0.4226, 0.1568, 0.0),
    0.08: (0.0, 0.6550, 0.7928, 1.0008, 1.3615, 1.8719, 2.2570, 2.5706, 3.0654, 3.4325,
           3.6995, 3.8781, 3.9754, 3.9831, 3.8794, 3.6797, 3.4077, 3.0773, 2.7001, 2.2875,
           1.8501, 1.4015, 0.9601, 0.5499, 0.2032, 0.0),
    0.09: (0.0, 0.7360, 0.8907, 1.1245, 1.5306, 2.1064, 2.5408, 2.8946, 3.4525, 3.8661,
           4.1668, 4.3673, 4.4758, 4.4817, 4.3608, 4.1326, 3.8234, 3.4492, 3.0232, 2.5581,
           2.0661, 1.5628, 1.0689, 0.6112, 0.2254, 0.0),
    0.10: (0.0, 0.8165, 0.9880, 1.2474, 1.6991, 2.3406, 2.8246, 3.2186, 3.8400, 4.3004,
           4.6346, 4.8570, 4.9766, 4.9800, 4.8409, 4.5834, 4.2365, 3.8181, 3.3429, 2.8252,
           2.2788, 1.7211, 1.1754, 0.6710, 0.2470, 0.0),
    0.12: (0.0, 0.9755, 1.1802, 1.4904, 2.0331, 2.8075, 3.3914, 3.8668, 4.6159, 5.1704,
           5.5721, 5.8381, 5.9789, 5.9752, 5.7972, 5.4788, 5.0545, 4.5462, 3.9721, 3.3488,
           2.6938, 2.0289, 1.3815, 0.7862, 0.2883, 0.0),
    0.15: (0.0, 1.2077, 1.4608, 1.8458, 2.5250, 3.5019, 4.2382, 4.8374, 5.7808, 6.4780,
           6.9814, 7.3125, 7.4832, 7.4629, 7.2202, 6.8050, 6.2609, 5.6145, 4.8898, 4.1079,
           3.2917, 2.4688, 1.6740, 0.9484, 0.3459, 0.0),
    0.18: (0.0, 1.4300, 1.7297, 2.1872, 3.0026, 4.1862, 5.0784, 5.8041, 6.9453, 7.7873,
           8.3933, 8.7891, 8.9873, 8.9432, 8.6277, 8.1107, 7.4420, 6.6541, 5.7770, 4.8364,
           3.8609, 2.8841, 1.9477, 1.0988, 0.3988, 0.0),
    0.21: (0.0, 1.6399, 1.9839, 2.5113, 3.4617, 4.8572, 5.9094, 6.7645, 8.1078, 9.0971,
           9.8068, 10.2669, 10.4903, 10.4155, 10.0198, 9.3950, 8.5971, 7.6648, 6.6334, 5.5351,
           4.4025, 3.2762, 2.2043, 1.2386, 0.4474, 0.0),
}
NACA64_FIT_DEGREE = 7  # y_t/(t c) = a0 sqrt(x) + sum_{k=1}^{7} a_k x^k

# the chordwise coordinate is clipped to [_X_MIN, 1] inside the envelope so that the square
# root stays finite when a trial box pokes out of the chord (the chord margins are then < 0)
_X_MIN = 1.0e-8

BOX_MARGIN_NAMES = ("front_corner", "rear_corner", "leading_edge", "trailing_edge")
THIN_WALL_RATIO_NAMES = ("horizontal", "vertical")


def _is_symbolic(*values) -> bool:
    return any(isinstance(v, (ca.SX, ca.MX)) for v in values)


def _prepare(value):
    """Symbols pass through; numbers become a CasADi column (DM)."""
    if isinstance(value, (ca.SX, ca.MX, ca.DM)):
        return value
    return ca.DM(np.atleast_1d(np.asarray(value, dtype=float)).reshape(-1, 1))


def _numeric(result, squeeze: bool):
    """DM -> numpy: columns of one become 1-D; scalar inputs drop the element axis."""
    array = np.array(ca.DM(result), dtype=float)
    if array.shape[1] == 1:
        array = array[:, 0]
    if squeeze and array.shape[0] == 1:
        array = array[0]
    return float(array) if np.ndim(array) == 0 else array


def _all_scalar(*values) -> bool:
    return all(np.ndim(v) == 0 for v in values if not isinstance(v, (ca.SX, ca.MX, ca.DM)))


def _naca64_table_fit(thickness_ratio: float) -> np.ndarray:
    """Least-squares coefficients (a0..a7) of one tabulated 64-series form (module docstring)."""
    x = np.asarray(NACA64_STATIONS) / 100.0
    y = np.asarray(NACA64_ORDINATES[thickness_ratio]) / 100.0 / thickness_ratio
    basis = np.column_stack([np.sqrt(x)] + [x**k for k in range(1, NACA64_FIT_DEGREE + 1)])
    return np.linalg.lstsq(basis, y, rcond=None)[0]


_NACA64_FITS: dict[float, np.ndarray] = {}


def naca64_coefficients(thickness_ratio) -> np.ndarray:
    """(n, 8) coefficients of y_t/(t c) for numeric t/c values (one row per value): the table
    fits interpolated linearly in t/c, the end tables' shape outside 0.06..0.21."""
    if not _NACA64_FITS:
        _NACA64_FITS.update({t: _naca64_table_fit(t) for t in NACA64_ORDINATES})
    keys = np.array(sorted(_NACA64_FITS))
    table = np.array([_NACA64_FITS[t] for t in keys])
    ratios = np.atleast_1d(np.asarray(thickness_ratio, dtype=float)).ravel()
    clipped = np.clip(ratios, keys[0], keys[-1])
    rows = [[np.interp(t, keys, table[:, j]) for j in range(table.shape[1])] for t in clipped]
    return np.array(rows)


def airfoil_half_thickness(x_c, chord, thickness_ratio, thickness_form: str = "naca4"):
    """Half thickness y_t (m) of the symmetric envelope at chord fraction ``x_c`` from the LE.

    thickness_form 'naca4': y_t = 5 (t/c) c [0.2969 sqrt(x) - 0.1260 x - 0.3516 x^2
    + 0.2843 x^3 - 0.1015 x^4]; 'naca64': y_t = (t/c) c [a0 sqrt(x) + sum a_k x^k] fitted to
    the tabulated NACA 64-series forms (module docstring; t/c numeric). ``x_c`` is clipped to
    [1e-8, 1]. chord in m, thickness_ratio dimensionless.
    """
    if thickness_form not in THICKNESS_FORMS:
        raise ValueError(f"thickness_form must be one of {THICKNESS_FORMS}, got {thickness_form!r}")
    symbolic = _is_symbolic(x_c, chord, thickness_ratio)
    scalar = _all_scalar(x_c, chord, thickness_ratio)
    x = ca.fmin(ca.fmax(_prepare(x_c), _X_MIN), 1.0)
    if thickness_form == "naca4":
        a0, a1, a2, a3, a4 = NACA4_COEFFICIENTS
        shape = 5.0 * (a0 * ca.sqrt(x) + x * (a1 + x * (a2 + x * (a3 + x * a4))))
    else:
        if _is_symbolic(thickness_ratio):
            raise ValueError("the naca64 thickness form needs a numeric thickness ratio")
        coefficients = naca64_coefficients(thickness_ratio)
        n = max(x.shape[0], coefficients.shape[0])
        x = _broadcast(x, n)
        if coefficients.shape[0] != n:
            coefficients = np.repeat(coefficients, n, axis=0)
        column = [ca.DM(coefficients[:, j]) for j in range(coefficients.shape[1])]
        polynomial = column[-1]
        for a_k in reversed(column[1:-1]):
            polynomial = a_k + x * polynomial
        shape = column[0] * ca.sqrt(x) + x * polynomial
    result = _prepare(thickness_ratio) * _prepare(chord) * shape
    return result if symbolic else _numeric(result, squeeze=scalar)


def box_chord_fractions(width, center_x2, chord, reference_x_c=0.25):
    """(x_front, x_rear): chord fractions from the LE of the box's front and rear faces.

    x_front = x_ref - (center_x2 + width/2)/c, x_rear = x_ref - (center_x2 - width/2)/c,
    with x2 positive toward the leading edge (m) and x_ref = reference_x_c.
    """
    centre = reference_x_c - _prepare(center_x2) / _prepare(chord)
    half = 0.5 * _prepare(width) / _prepare(chord)
    return centre - half, centre + half


def box_inside_airfoil_margins(
    width, height, center_x2, chord, thickness_ratio, reference_x_c=0.25, clearance=0.0,
    thickness_form: str = "naca4",
):
    """Margins (m) of a rectangular box inside the airfoil envelope; all >= 0 when inside.

    For a box of outer width W (chordwise) and outer height H (normal to the chord), centred
    on the chord line at chordwise offset ``center_x2`` from the reference line (positive
    toward the LE), with x_front / x_rear its faces in chord fractions from the LE
    (see ``box_chord_fractions``) and ``clearance`` a skin allowance (m):

        front_corner  = y_t(x_front) - H/2 - clearance
        rear_corner   = y_t(x_rear)  - H/2 - clearance
        leading_edge  = x_front c - clearance          (box front face behind the LE)
        trailing_edge = (1 - x_rear) c - clearance     (box rear face ahead of the TE)

    The lower corners mirror the upper ones (symmetric envelope), and the concave envelope
    makes the corner checks sufficient (y_t of ``thickness_form``, see
    :func:`airfoil_half_thickness`). Returns columns in the order ``BOX_MARGIN_NAMES``:
    a CasADi (n x 4) matrix for symbolic input, a numpy array (n, 4) -- or (4,) for scalar
    input -- for numeric input. Inputs may be scalars or length-n columns (one per element).
    """
    symbolic = _is_symbolic(width, height, center_x2, chord, thickness_ratio, clearance)
    scalar = _all_scalar(width, height, center_x2, chord, thickness_ratio, clearance)
    w, h, x2c, c, tc, gap = (
        _prepare(v) for v in (width, height, center_x2, chord, thickness_ratio, clearance)
    )
    x_front, x_rear = box_chord_fractions(w, x2c, c, reference_x_c)
    half_height = 0.5 * h
    tc_value = thickness_ratio if thickness_form == "naca64" else tc
    front = airfoil_half_thickness(x_front, c, tc_value, thickness_form) - half_height - gap
    rear = airfoil_half_thickness(x_rear, c, tc_value, thickness_form) - half_height - gap
    leading = x_front * c - gap
    trailing = (1.0 - x_rear) * c - gap
    n = max(front.shape[0], rear.shape[0], leading.shape[0], trailing.shape[0])
    columns = [_broadcast(v, n) for v in (front, rear, leading, trailing)]
    result = ca.horzcat(*columns)
    return result if symbolic else _numeric(result, squeeze=scalar)


def thin_wall_ratios(width, height, wall_thickness_horizontal, wall_thickness_vertical):
    """Thin-wall ratios of a box: [t_h / H, t_v / W] (dimensionless).

    Definition used by the project: each wall thickness divided by the box dimension across
    which that wall pair is separated -- the horizontal (top/bottom) walls' thickness over the
    box height H, the vertical (front/rear) walls' thickness over the box width W (all outer
    dimensions, m). The paper's thin-walled theory is applied while both are <= 0.1.
    Returns a CasADi (n x 2) matrix for symbolic input, numpy (n, 2) or (2,) for numeric.
    """
    symbolic = _is_symbolic(width, height, wall_thickness_horizontal, wall_thickness_vertical)
    scalar = _all_scalar(width, height, wall_thickness_horizontal, wall_thickness_vertical)
    w, h, th, tv = (
        _prepare(v)
        for v in (width, height, wall_thickness_horizontal, wall_thickness_vertical)
    )
    horizontal = th / h
    vertical = tv / w
    n = max(horizontal.shape[0], vertical.shape[0])
    result = ca.horzcat(_broadcast(horizontal, n), _broadcast(vertical, n))
    return result if symbolic else _numeric(result, squeeze=scalar)


def _broadcast(column, n: int):
    if column.shape[0] == n:
        return column
    if column.shape[0] == 1:
        return ca.repmat(column, n, 1)
    raise ValueError(f"inconsistent lengths {column.shape[0]} and {n}")


def baseline_box(chord, thickness_ratio, clearance: float, thickness_form: str = "naca64",
                 width_fraction: float = 0.30, height_fraction: float = 0.95,
                 wall_fraction: float = 0.08) -> dict:
    """The baseline box of problems/xv15.yaml by its stated rule, element by element (numeric):

    width  W = width_fraction c centred on the quarter chord (faces at 0.10c and 0.40c),
           rounded to 0.1 mm;
    height H = height_fraction x the largest height that keeps the box corners ``clearance``
           (m) inside the envelope (the front corners bind for both forms: y_t(0.10) <
           y_t(0.40)), floored to 0.1 mm;
    walls  t_h = t_v = wall_fraction H, rounded to 0.01 mm.

    Returns {"width_m", "height_m", "wall_thickness_m"} (arrays) and the corner margins of
    the result (m, ``margins``: n x 4 in BOX_MARGIN_NAMES order).
    """
    chord = np.atleast_1d(np.asarray(chord, dtype=float))
    ratio = np.atleast_1d(np.asarray(thickness_ratio, dtype=float))
    width = np.round(width_fraction * chord, 4)
    x_front, x_rear = box_chord_fractions(width, 0.0, chord)
    y_front = airfoil_half_thickness(np.array(x_front).ravel(), chord, ratio, thickness_form)
    y_rear = airfoil_half_thickness(np.array(x_rear).ravel(), chord, ratio, thickness_form)
    largest = 2.0 * (np.minimum(y_front, y_rear) - clearance)
    # floor to 0.1 mm (the 1e-9 guards values that are exact multiples up to rounding)
    height = np.floor(height_fraction * largest * 1e4 + 1e-9) / 1e4
    wall = np.round(wall_fraction * height, 5)
    margins = np.atleast_2d(box_inside_airfoil_margins(width, height, 0.0, chord, ratio,
                                                       clearance=clearance,
                                                       thickness_form=thickness_form))
    return {"width_m": width, "height_m": height, "wall_thickness_m": wall, "margins": margins}
