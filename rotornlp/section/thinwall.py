"""Closed-form stiffness of a single-cell thin-walled composite box (Berdichevsky, Armanios &
Badir 1992, "Theory of anisotropic thin-walled closed-cross-section beams", Compos. Eng. 2).

Section frame and contour
-------------------------
Seen from the blade tip looking inboard (b1 toward the viewer), b2 points to the leading edge
(right) and b3 to the thrust side (up). The contour s runs CLOCKWISE in this view, the same way
round every wall; each wall has its own right-handed axes (x1 = b1, s, n) with n the OUTWARD
normal (x1 x s = n)::

                         top wall: s -> +b2 (toward the LE), n = +b3
              TT o-------------------------------->---o TL
                 |                                     |
      trailing   ^  s = +b3                  s = -b3   v  leading
      wall       |  n = -b2                  n = +b2   |  wall
                 |            b3 ^                     |
                 |               |                     |
                 |               +--> b2 (LE)          |
                 |          (b1 out of the page)       |
              BT o---<--------------------------------o BL
                         bottom wall: s -> -b2, n = -b3

Ply angle: in each wall, the fibre lies at angle theta from x1 toward s (so on the top wall a
positive ply leans toward the leading edge as it goes outboard). The same list in all four
walls is circumferentially uniform (CUS): a positive CUS angle gives S14 = S[0, 1] < 0, so
tension twists the section nose-up (paper, Fig. 5; project convention in rotornlp/__init__.py).
Opposite lists in the top and bottom walls give flap-twist coupling (CAS), opposite lists in
the leading and trailing walls lag-twist coupling. Plies are listed outer to inner surface.

Box geometry: OUTER width (chordwise) and height (flapwise), per-wall thicknesses. The mid-line
contour is the rectangle through the mid-surface of each wall (outer box minus half of each
wall's thickness); its enclosed area is A_e. Contour integrals run over each wall between the
mid-line corners; for a rectangle this reproduces the exact wall area (corner squares are
neither missed nor counted twice in total area) and makes an O(t^2) error in the corner
contributions to first and second moments.

Theory
------
Per wall: the laminate [[A, B], [B, D]] (laminate.py, axes x = x1, y = s) with the hoop
resultants free, N_ss = M_ss = 0 (hoop strain and curvature condensed out). The beam controls
the wall's axial strain, axial curvature and twist curvature::

    eps11 = gamma11 + x3 kappa2 - x2 kappa3           (fibre strain at the mid-line point)
    k11   = n3 kappa2 - n2 kappa3                     (wall bending along b1)
    k1s   = -2 kappa1                                 (wall twist, Kirchhoff plate)

and the membrane shear strain gamma follows from the constant shear flow q = N_1s (axial
equilibrium with N_ss = 0) and single-valued warping, ∮ gamma ds = -2 A_e kappa1 (clockwise s).
With the reduced wall law N_1s = R_gc c + R_gg gamma, c = (eps11, k11, k1s), the strain energy
per unit length is 1/2 ∮ c^T (R_cc - R_cg R_gc / R_gg) c ds + 1/2 q^2 ∮ ds / R_gg, giving::

    S = ∮ G^T R_red G ds + b b^T / L,    L = ∮ ds / R_gg,
    b = ∮ G^T (R_cg / R_gg) ds - 2 A_e e_kappa1,      q = b . [gamma11, kappa1, kappa2, kappa3] / L

(c = G(s) [gamma11, kappa1, kappa2, kappa3]). Without the wall-bending rows (``wall_bending=
False``: membrane A only, wall curvatures ignored) this is exactly the BAB closed form of
DESIGN.md: A' = A11 - A12^2/A22, B' = A16 - A12 A26/A22, C' = A66 - A26^2/A22, K_gg' =
∮(A' - B'^2/C') g g' + ∮(B'/C') g ∮(B'/C') g' / ∮1/C' (g in {1, x3, -x2}), GJ = 4 A_e^2 / ∮ ds/C',
S14 = -2 A_e ∮ (B'/C') / ∮ 1/C' and bending-twist -2 A_e ∮ (B'/C') g / ∮ 1/C' (minus sign:
clockwise contour). The wall-bending rows (default) add the walls' own bending (b t^3/12-type
terms), the plate-twisting torsion ∮ 4 (D66 - D26^2/D22) ds and, for unsymmetric wall
laminates, their B coupling; these are O(t^2/h^2): for the XV-15-like box (0.12 x 0.045 m,
3 mm walls, CUS 5 deg) they add 0.31 % to GJ, 0.17 % to EI_flap and 0.01 % to EI_lag, nothing
to EA and S14. Integrands are at most quadratic in s along a straight wall, so Simpson's rule
per wall is exact.

Not included: transverse shear (classical 4x4 model), restrained warping, hoop (in-plane)
deformation of the contour, pretwist, shear centre.

Units: SI (m, N). Stiffness order [gamma11, kappa1, kappa2, kappa3]; S in N, N m, N m^2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from rotornlp.errors import ProblemError
from rotornlp.section.laminate import (
    Material,
    _laminate_abd_lists,
    _number,
    as_output,
    inverse_2x2,
    is_symbolic,
    mat_mul,
    scalar,
    transpose,
)

__all__ = [
    "WALL_NAMES",
    "Wall",
    "Box",
    "box_stiffness",
    "layup_walls",
    "LayupRule",
    "LAYUP_FAMILIES",
    "FAMILY_ANGLES",
    "FAMILY_ANGLE_NAMES",
    "BALANCED_FAMILIES",
    "LAYUP_VARY",
    "extension_twist_parameter",
    "tension_center",
    "shift_reference",
    "enclosed_area",
]

#: walls in contour order (clockwise seen from the tip)
WALL_NAMES = ("top", "leading", "bottom", "trailing")

LAYUP_FAMILIES = ("cus", "cas_flap", "cas_lag", "ext_flap", "ext_lag", "ext_twist_bending",
                  "fully_coupled")


@dataclass
class Wall:
    """One box wall: total thickness (m, may be symbolic) and ply angles (rad, outer to inner).

    Each ply is ``thickness / len(plies)`` thick.
    """

    thickness: object
    plies: list

    def __post_init__(self):
        if len(self.plies) == 0:
            raise ValueError("a wall needs at least one ply")

    def ply_thicknesses(self):
        n = len(self.plies)
        return [self.thickness / n] * n


@dataclass
class Box:
    """Single-cell rectangular box.

    width, height: OUTER chordwise (b2) and flapwise (b3) size (m).
    walls: {'top', 'bottom', 'leading', 'trailing'} -> Wall.
    center: (x2c, x3c) of the outer rectangle's centre from the beam reference point (m).
    """

    width: object
    height: object
    walls: dict
    center: tuple = field(default=(0.0, 0.0))

    def __post_init__(self):
        if set(self.walls) != set(WALL_NAMES):
            raise ValueError(f"walls must be exactly {WALL_NAMES}, got {sorted(self.walls)}")

    @classmethod
    def from_layup(cls, width, height, t_horizontal, t_vertical, layup: dict,
                   center=(0.0, 0.0)) -> Box:
        """Box from top/bottom ('horizontal') and leading/trailing ('vertical') thicknesses
        and a dict wall -> list of ply angles (e.g. from ``layup_walls``)."""
        thickness = {"top": t_horizontal, "bottom": t_horizontal,
                     "leading": t_vertical, "trailing": t_vertical}
        walls = {name: Wall(thickness[name], list(layup[name])) for name in WALL_NAMES}
        return cls(width, height, walls, tuple(center))

    @classmethod
    def from_dict(cls, d, path: str = "box") -> Box:
        """Validated construction from the YAML mapping (plies in degrees, see the CLI)::

            width: 0.0242            # outer chordwise size, m
            height: 0.0135           # outer flapwise size, m
            center: [0.0, 0.0]       # optional, box centre from the reference point, m
            walls:
              top: {ply_thickness: 1.27e-4, plies_deg: [15, 15, 15, 15, 15, 15]}
              bottom: ...; leading: ...; trailing: ...
        """
        if not isinstance(d, dict):
            raise ProblemError(path, "must be a mapping with width, height and walls")
        allowed = ("width", "height", "walls", "center")
        for key in d:
            if key not in allowed:
                raise ProblemError(f"{path}.{key}", f"unknown key (allowed: {', '.join(allowed)})")
        for key in ("width", "height", "walls"):
            if key not in d:
                raise ProblemError(f"{path}.{key}", "missing required field")
        width = _number(d["width"], f"{path}.width")
        height = _number(d["height"], f"{path}.height")
        for key, value in (("width", width), ("height", height)):
            if value <= 0.0:
                raise ProblemError(f"{path}.{key}", f"must be positive, got {value:g}")
        center = (0.0, 0.0)
        if "center" in d:
            c = d["center"]
            if not isinstance(c, (list, tuple)) or len(c) != 2:
                raise ProblemError(f"{path}.center", "must be a list [x2, x3] in m")
            center = (_number(c[0], f"{path}.center[0]"), _number(c[1], f"{path}.center[1]"))
        walls_d = d["walls"]
        wpath = f"{path}.walls"
        if not isinstance(walls_d, dict):
            raise ProblemError(wpath, "must be a mapping with top, bottom, leading, trailing")
        for key in walls_d:
            if key not in WALL_NAMES:
                raise ProblemError(f"{wpath}.{key}",
                                   f"unknown wall (allowed: {', '.join(WALL_NAMES)})")
        walls = {}
        for name in WALL_NAMES:
            if name not in walls_d:
                raise ProblemError(f"{wpath}.{name}", "missing required wall")
            walls[name] = _wall_from_dict(walls_d[name], f"{wpath}.{name}")
        if walls["top"].thickness + walls["bottom"].thickness >= height:
            raise ProblemError(f"{path}.height",
                               "must exceed the top plus bottom wall thickness "
                               f"({walls['top'].thickness + walls['bottom'].thickness:g} m)")
        if walls["leading"].thickness + walls["trailing"].thickness >= width:
            raise ProblemError(f"{path}.width",
                               "must exceed the leading plus trailing wall thickness "
                               f"({walls['leading'].thickness + walls['trailing'].thickness:g} m)")
        return cls(width, height, walls, center)


def _wall_from_dict(d, path: str) -> Wall:
    if not isinstance(d, dict):
        raise ProblemError(path, "must be a mapping {ply_thickness, plies_deg}")
    allowed = ("ply_thickness", "plies_deg")
    for key in d:
        if key not in allowed:
            raise ProblemError(f"{path}.{key}", f"unknown key (allowed: {', '.join(allowed)})")
    for key in allowed:
        if key not in d:
            raise ProblemError(f"{path}.{key}", "missing required field")
    ply_thickness = _number(d["ply_thickness"], f"{path}.ply_thickness")
    if ply_thickness <= 0.0:
        raise ProblemError(f"{path}.ply_thickness", "must be positive")
    plies_deg = d["plies_deg"]
    if not isinstance(plies_deg, list) or not plies_deg:
        raise ProblemError(f"{path}.plies_deg", "must be a non-empty list of ply angles (deg)")
    plies = []
    for k, value in enumerate(plies_deg):
        angle = _number(value, f"{path}.plies_deg[{k}]")
        if not -90.0 <= angle <= 90.0:
            raise ProblemError(f"{path}.plies_deg[{k}]",
                               f"ply angle must be within [-90, 90] deg, got {angle:g}")
        plies.append(math.radians(angle))
    return Wall(ply_thickness * len(plies), plies)


#: number of design angles of each layup family (LayupRule.family)
FAMILY_ANGLES = {"cus": 1, "cas_flap": 1, "cas_lag": 1, "ext_flap": 2, "ext_lag": 2,
                 "ext_twist_bending": 2, "fully_coupled": 4}
#: names of the design angles of each family, in the order of the angle vector
FAMILY_ANGLE_NAMES = {
    "cus": ("theta",), "cas_flap": ("theta",), "cas_lag": ("theta",),
    "ext_flap": ("theta_top", "theta_bottom"), "ext_lag": ("theta_leading", "theta_trailing"),
    "ext_twist_bending": ("theta_top", "theta_bottom"),
    "fully_coupled": ("theta_top", "theta_bottom", "theta_leading", "theta_trailing"),
}
#: families whose walls are balanced angle-ply walls [+t/-t/+t/-t ...] (even ply count)
BALANCED_FAMILIES = ("ext_flap", "ext_lag")
#: how the design angles may vary: one set for the blade, per element, per ply position
LAYUP_VARY = ("none", "element", "ply")


@dataclass(frozen=True)
class LayupRule:
    """A documented rule from k design angles theta (rad) to every wall's ply list::

        angle(wall, ply) = offset[wall][ply] + sum_j multiplier[wall][ply][j] * theta_j

    (plies outer to inner, rad). ``family`` names the rule; ``n_angles`` = k (0 for fixed
    explicit lists, whose angles are all offsets); ``angle_names`` label theta_j.
    Build one with ``LayupRule.family_rule`` or ``LayupRule.explicit``; ``walls(theta)``
    gives the dict wall -> ply list that ``Box.from_layup`` takes (floats or CasADi).
    """

    family: str
    n_angles: int
    multipliers: dict  # wall -> tuple (per ply) of tuples (k multipliers)
    offsets: dict  # wall -> tuple (per ply) of floats, rad
    angle_names: tuple = ()

    @classmethod
    def family_rule(cls, family: str, plies_per_wall: int = 1, vary: str = "none"
                    ) -> LayupRule:
        """The rule of a coupling family with ``plies_per_wall`` plies of equal thickness in
        every wall (theta_j as in FAMILY_ANGLE_NAMES; "balanced 0" walls are 0-deg plies):

        * ``cus`` (k = 1): every ply of every wall +theta: extension-twist (CUS, paper Fig. 6).
        * ``cas_flap`` (1): top +theta, bottom -theta, leading/trailing 0: flap-twist (CAS,
          paper Fig. 12).
        * ``cas_lag`` (1): leading +theta, trailing -theta, top/bottom 0: lag-twist.
        * ``ext_flap`` (2): top balanced [+t1/-t1/-t1/+t1...], bottom the same with t2,
          vertical walls 0: extension-flap (different balanced layups in the horizontal
          walls; |t1| > |t2| makes the top axially softer, the tension centre moves down).
        * ``ext_lag`` (2): leading [+t1/-t1/...], trailing [+t2/-t2/...], horizontal walls 0:
          extension-lag.
        * ``ext_twist_bending`` (2): top every ply t1, bottom every ply t2, vertical walls 0:
          extension-twist + flap-twist + extension-flap (t1 = t2 is the CUS of the horizontal
          walls, t1 = -t2 the CAS flap family).
        * ``fully_coupled`` (4): top t1, bottom t2, leading t3, trailing t4, every ply alike:
          no symmetry about either mid-plane in general; t1 = t2 = t3 = t4 is CUS.

        Balanced walls (even ``plies_per_wall`` required): A16 = A26 = 0 exactly, so the
        membrane (BAB) theory sees no extension-shear coupling in them. With plies_per_wall
        divisible by 4 they are symmetric, [(+t/-t)_(n/4)]_s, e.g. [+t/-t/-t/+t]: B = 0 and
        only the small D16/D26 of the wall plate remain (XV-15-like box, 4 plies, t1 = 30,
        t2 = 10 deg: flap-twist 3e-5 of sqrt(S22 S33)); otherwise antisymmetric [+t/-t]_(n/2),
        whose B16 adds an extension-twist of -2.3e-2 (2 plies) of sqrt(S11 S22). Use 4 (8...)
        plies for clean extension-bending families.

        ``vary``: ``none``/``element`` keep the k angles (``element``: the caller gives a set
        per blade element); ``ply``: every angle becomes one angle per ply position p (angle
        index j * plies_per_wall + p), e.g. ``cus`` with 4 plies -> 4 angles, ply p of every
        wall at theta_p. Not for balanced families (it would unbalance their walls).
        """
        if family not in FAMILY_ANGLES:
            raise ValueError(f"unknown layup family {family!r} "
                             f"(known: {', '.join(LAYUP_FAMILIES)})")
        n = int(plies_per_wall)
        if n < 1:
            raise ValueError("plies_per_wall must be >= 1")
        if vary not in LAYUP_VARY:
            raise ValueError(f"vary must be one of {LAYUP_VARY}, got {vary!r}")
        if family in BALANCED_FAMILIES and n % 2:
            raise ValueError(f"{family} has balanced [+t/-t] walls: plies_per_wall must be "
                             f"even, got {n}")
        if family in BALANCED_FAMILIES and vary == "ply":
            raise ValueError(f"vary: ply would unbalance the walls of {family}")
        k = FAMILY_ANGLES[family]
        # per wall: (angle index or None, sign pattern over the plies)
        # balanced wall: symmetric [(+t/-t)_(n/4)]_s when n % 4 == 0, else [+t/-t]_(n/2)
        half = tuple(1 if p % 2 == 0 else -1 for p in range(n // 2))
        alternating = (half + half[::-1] if n % 4 == 0
                       else tuple(1 if p % 2 == 0 else -1 for p in range(n)))
        uniform = (1,) * n
        spec = {
            "cus": {w: (0, uniform) for w in WALL_NAMES},
            "cas_flap": {"top": (0, uniform), "bottom": (0, (-1,) * n),
                         "leading": (None, uniform), "trailing": (None, uniform)},
            "cas_lag": {"leading": (0, uniform), "trailing": (0, (-1,) * n),
                        "top": (None, uniform), "bottom": (None, uniform)},
            "ext_flap": {"top": (0, alternating), "bottom": (1, alternating),
                         "leading": (None, uniform), "trailing": (None, uniform)},
            "ext_lag": {"leading": (0, alternating), "trailing": (1, alternating),
                        "top": (None, uniform), "bottom": (None, uniform)},
            "ext_twist_bending": {"top": (0, uniform), "bottom": (1, uniform),
                                  "leading": (None, uniform), "trailing": (None, uniform)},
            "fully_coupled": {"top": (0, uniform), "bottom": (1, uniform),
                              "leading": (2, uniform), "trailing": (3, uniform)},
        }[family]
        names = FAMILY_ANGLE_NAMES[family]
        k_total = k * n if vary == "ply" else k
        if vary == "ply":
            names = tuple(f"{name}_ply{p}" for name in names for p in range(n))
        multipliers = {}
        for wall in WALL_NAMES:
            index, signs = spec[wall]
            rows = []
            for p in range(n):
                row = [0] * k_total
                if index is not None:
                    row[index * n + p if vary == "ply" else index] = signs[p]
                rows.append(tuple(row))
            multipliers[wall] = tuple(rows)
        offsets = {wall: (0.0,) * n for wall in WALL_NAMES}
        return cls(family, k_total, multipliers, offsets, names)

    @classmethod
    def explicit(cls, walls: dict) -> LayupRule:
        """Fixed per-wall lists (rad, outer to inner), no design angle (k = 0)."""
        if set(walls) != set(WALL_NAMES):
            raise ValueError(f"walls must be exactly {WALL_NAMES}")
        offsets = {w: tuple(float(a) for a in walls[w]) for w in WALL_NAMES}
        multipliers = {w: tuple(() for _ in offsets[w]) for w in WALL_NAMES}
        return cls("explicit", 0, multipliers, offsets, ())

    @classmethod
    def pattern(cls, pattern: dict) -> LayupRule:
        """One angle, per-wall per-ply MULTIPLIERS (section.blade_layup's pattern dict)."""
        if set(pattern) != set(WALL_NAMES):
            raise ValueError(f"a multiplier pattern needs exactly the walls {WALL_NAMES}")
        multipliers = {w: tuple((float(m),) for m in pattern[w]) for w in WALL_NAMES}
        offsets = {w: (0.0,) * len(pattern[w]) for w in WALL_NAMES}
        return cls("pattern", 1, multipliers, offsets, ("theta",))

    @property
    def n_inputs(self) -> int:
        """Length of the angle input of the section Functions: max(k, 1) (a dummy for k=0)."""
        return max(self.n_angles, 1)

    def walls(self, angles) -> dict:
        """wall -> list of ply angles (rad) for the design angles ``angles`` (length k: a
        sequence, numpy array or CasADi column; a scalar for k = 1; ignored for k = 0)."""
        k = self.n_angles
        if k == 0:
            theta = []
        elif isinstance(angles, (ca.SX, ca.MX, ca.DM)):
            if angles.numel() < k:
                raise ValueError(f"layup {self.family} needs {k} angle(s), got "
                                 f"{angles.numel()}")
            theta = [angles[j] for j in range(k)]
        elif isinstance(angles, (list, tuple)):
            if len(angles) != k:
                raise ValueError(f"layup {self.family} needs {k} angle(s), got {len(angles)}")
            theta = list(angles)
        else:
            arr = np.atleast_1d(np.asarray(angles, dtype=float)).ravel()
            if arr.size != k:
                raise ValueError(f"layup {self.family} needs {k} angle(s), got {arr.size}")
            theta = [float(a) for a in arr]
        out = {}
        for wall in WALL_NAMES:
            plies = []
            for offset, row in zip(self.offsets[wall], self.multipliers[wall], strict=True):
                value = offset
                for m, t in zip(row, theta, strict=True):
                    if m:
                        term = t if m == 1 else (-t if m == -1 else m * t)
                        value = term if (isinstance(value, float) and value == 0.0) \
                            else value + term
                plies.append(value)
            out[wall] = plies
        return out


def layup_walls(family: str, ply_angle, plies_per_wall: int = 1) -> dict:
    """Per-wall ply-angle lists (rad) of a coupling family (LayupRule.family_rule), e.g.

    * ``cus``      all walls +theta (extension-twist coupling);
    * ``cas_flap`` top +theta, bottom -theta, leading/trailing 0 (flap-twist coupling);
    * ``cas_lag``  leading +theta, trailing -theta, top/bottom 0 (lag-twist coupling);
    * two- and four-angle families (ext_flap, ext_lag, ext_twist_bending, fully_coupled)
      take a sequence of angles.

    The 0-deg walls stand for the balanced layups of the paper ("assumed to be made of zero-deg
    ply angle for the sake of simplicity"). Any other layup: give Box the lists directly.
    """
    return LayupRule.family_rule(family, plies_per_wall).walls(ply_angle)


# ---------------------------------------------------------------------------------------------
# geometry
# ---------------------------------------------------------------------------------------------


def _contour(box: Box):
    """Mid-line walls in contour order: name, start and end points, outward normal, length."""
    x2c, x3c = scalar(box.center[0]), scalar(box.center[1])
    width, height = scalar(box.width), scalar(box.height)
    t = {name: scalar(box.walls[name].thickness) for name in WALL_NAMES}
    x3_top = x3c + 0.5 * height - 0.5 * t["top"]
    x3_bot = x3c - 0.5 * height + 0.5 * t["bottom"]
    x2_le = x2c + 0.5 * width - 0.5 * t["leading"]
    x2_tr = x2c - 0.5 * width + 0.5 * t["trailing"]
    tt, tl = (x2_tr, x3_top), (x2_le, x3_top)
    bl, bt = (x2_le, x3_bot), (x2_tr, x3_bot)
    b = x2_le - x2_tr
    h = x3_top - x3_bot
    walls = [
        ("top", tt, tl, (0.0, 1.0), b),
        ("leading", tl, bl, (1.0, 0.0), h),
        ("bottom", bl, bt, (0.0, -1.0), b),
        ("trailing", bt, tt, (-1.0, 0.0), h),
    ]
    return walls, b * h


def enclosed_area(box: Box):
    """Area A_e enclosed by the wall mid-line (m^2)."""
    return _contour(box)[1]


# ---------------------------------------------------------------------------------------------
# wall law with the hoop resultants condensed out
# ---------------------------------------------------------------------------------------------


def _wall_law(material: Material, wall: Wall, wall_bending: bool):
    """Reduced wall law. Returns (R_red [nc x nc], h [nc], 1/R_gg, recovery data).

    Kept (controlled) strains c: (eps11, k11, k1s) with wall bending, (eps11,) without;
    gamma = membrane shear; free (condensed): eps_ss (and k_ss) with N_ss (= M_ss) = 0.
    """
    plies = [scalar(p) for p in wall.plies]
    a, b, d = _laminate_abd_lists(material, plies, [scalar(t) for t in wall.ply_thicknesses()])
    if wall_bending:
        full = [a[i] + b[i] for i in range(3)] + [b[i] + d[i] for i in range(3)]
        controlled, gamma_index, free = [0, 3, 5], 2, [1, 4]
    else:
        full = a
        controlled, gamma_index, free = [0], 2, [1]
    kept = controlled + [gamma_index]
    k_ff = [[full[i][j] for j in free] for i in free]
    k_fk = [[full[i][j] for j in kept] for i in free]
    k_kk = [[full[i][j] for j in kept] for i in kept]
    k_ff_inv = inverse_2x2(k_ff) if len(free) == 2 else [[1.0 / k_ff[0][0]]]
    # free strains = recover @ kept strains
    recover = [[-v for v in row] for row in mat_mul(k_ff_inv, k_fk)]
    correction = mat_mul(transpose(k_fk), mat_mul(k_ff_inv, k_fk))
    reduced = [[k_kk[i][j] - correction[i][j] for j in range(len(kept))]
               for i in range(len(kept))]
    nc = len(controlled)
    r_gg = reduced[nc][nc]
    r_gc = reduced[nc][:nc]
    r_red = [[reduced[i][j] - reduced[i][nc] * r_gc[j] / r_gg for j in range(nc)]
             for i in range(nc)]
    h = [r_gc[j] / r_gg for j in range(nc)]
    data = {"plies": plies, "abd_indices": (controlled, gamma_index, free), "recover": recover,
            "r_gc": r_gc, "r_gg": r_gg,
            "thicknesses": [scalar(t) for t in wall.ply_thicknesses()]}
    return r_red, h, 1.0 / r_gg, data


def _g_matrix(x2, x3, normal, wall_bending: bool):
    """Rows of c = G [gamma11, kappa1, kappa2, kappa3] at a mid-line point."""
    n2, n3 = normal
    rows = [[1.0, 0.0, x3, -x2]]
    if wall_bending:
        rows.append([0.0, 0.0, n3, -n2])
        rows.append([0.0, -2.0, 0.0, 0.0])
    return rows


def _quadratic_form(g, r):
    """G^T R G (4x4)."""
    return mat_mul(transpose(g), mat_mul(r, g))


def _section_analysis(material: Material, box: Box, wall_bending: bool = True):
    """Stiffness (nested 4x4), b vector, L and per-wall data for stress recovery."""
    contour, area_enclosed = _contour(box)
    stiffness = [[0.0] * 4 for _ in range(4)]
    bvec = [0.0, -2.0 * area_enclosed, 0.0, 0.0]
    length_over_c = 0.0
    walls = []
    for name, start, end, normal, length in contour:
        r_red, h, inv_rgg, data = _wall_law(material, box.walls[name], wall_bending)
        mid = (0.5 * (start[0] + end[0]), 0.5 * (start[1] + end[1]))
        g0 = _g_matrix(start[0], start[1], normal, wall_bending)
        gm = _g_matrix(mid[0], mid[1], normal, wall_bending)
        g1 = _g_matrix(end[0], end[1], normal, wall_bending)
        q0, qm, q1 = _quadratic_form(g0, r_red), _quadratic_form(gm, r_red), _quadratic_form(
            g1, r_red)
        for i in range(4):
            for j in range(4):
                # Simpson's rule: exact for the quadratic integrand along a straight wall
                stiffness[i][j] = stiffness[i][j] + length / 6.0 * (
                    q0[i][j] + 4.0 * qm[i][j] + q1[i][j])
        # G is linear along the wall: the midpoint rule is exact for G^T h
        gm_t = transpose(gm)
        for i in range(4):
            bvec[i] = bvec[i] + length * sum(gm_t[i][k] * h[k] for k in range(len(h)))
        length_over_c = length_over_c + length * inv_rgg
        walls.append({"name": name, "start": start, "end": end, "normal": normal,
                      "length": length, "law": data})
    for i in range(4):
        for j in range(4):
            stiffness[i][j] = stiffness[i][j] + bvec[i] * bvec[j] / length_over_c
    return {"stiffness": stiffness, "bvec": bvec, "length_over_c": length_over_c,
            "walls": walls, "enclosed_area": area_enclosed}


def box_stiffness(material: Material, box: Box, wall_bending: bool = True):
    """Classical 4x4 section stiffness about the reference point (SI units).

    Order [gamma11 (extension), kappa1 (twist), kappa2 (flap bending about b2), kappa3 (lag
    bending about b3)], fibre strain eps11 = gamma11 + x3 kappa2 - x2 kappa3; resultants
    [F1 (N), M1, M2, M3 (N m)] = S [gamma11, kappa1, kappa2, kappa3]. S is symmetric; S[0, 0]
    = EA (N), S[1, 1] = GJ, S[2, 2] = EI_flap, S[3, 3] = EI_lag (N m^2), S[0, 1] = S14
    extension-twist (N m), S[1, 2] flap-twist, S[1, 3] lag-twist (N m^2). Theory in the module
    docstring; ``wall_bending=False`` drops the O(t^2) wall bending/twisting terms (pure BAB).
    Returns numpy (4, 4) for numeric input, a CasADi 4x4 if any dimension/angle is symbolic.
    """
    analysis = _section_analysis(material, box, wall_bending)
    return as_output(analysis["stiffness"])


def extension_twist_parameter(stiffness):
    """beta_14 = S14 / sqrt(S11 S44) = S[0,1] / sqrt(S[0,0] S[1,1]) (dimensionless; paper)."""
    return stiffness[0, 1] / ca.sqrt(stiffness[0, 0] * stiffness[1, 1])


def tension_center(stiffness):
    """(x2, x3) of the tension centre (m): the point where an axial force F1 produces no
    bending curvature (M1 = 0). With the compliance C = S^-1 and the force F1 at (x2, x3),
    loads [F1, 0, F1 x3, -F1 x2] -> kappa2 = kappa3 = 0::

        C22 x3 - C23 x2 = -C20,   C32 x3 - C33 x2 = -C30
    """
    if is_symbolic(stiffness):
        c = ca.inv(stiffness)
    else:
        c = np.linalg.inv(np.asarray(stiffness, dtype=float))
    # unknowns (x2, x3): [[-C23, C22], [-C33, C32]] [x2, x3] = [-C20, -C30]
    a11, a12, a21, a22 = -c[2, 3], c[2, 2], -c[3, 3], c[3, 2]
    r1, r2 = -c[2, 0], -c[3, 0]
    det = a11 * a22 - a12 * a21
    x2 = (r1 * a22 - a12 * r2) / det
    x3 = (a11 * r2 - a21 * r1) / det
    return x2, x3


def shift_reference(stiffness, offset_x2, offset_x3):
    """Stiffness about a new reference point at (offset_x2, offset_x3) from the old one.

    eps11 is the same fibre strain in both descriptions: gamma11_old = gamma11_new
    - a3 kappa2 + a2 kappa3, i.e. e_old = T e_new and S_new = T^T S_old T with
    T = I + [row 0: 0, 0, -a3, a2].
    """
    t = [[1.0, 0.0, -offset_x3, offset_x2], [0.0, 1.0, 0.0, 0.0],
         [0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0]]
    if is_symbolic(stiffness, offset_x2, offset_x3):
        tm = ca.vertcat(*[ca.horzcat(*row) for row in t])
        return ca.mtimes([tm.T, stiffness, tm])
    tm = np.array(t, dtype=float)
    return tm.T @ np.asarray(stiffness, dtype=float) @ tm
