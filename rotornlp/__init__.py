"""rotornlp: composite tilt-rotor blade design by aeroelastic tailoring as one CasADi NLP.

Conventions (fixed once, used by every stage)
---------------------------------------------
Units: SI everywhere inside the package (m, kg, s, N, rad). The YAML may use ``*_deg``,
``*_rpm``, ``*_kt`` and ``*_ft`` keys; ``rotornlp.problem`` converts them at load time.

Frames (as in the paper):

* ``a`` -- rotating hub frame. a3 along the shaft, in the thrust direction; the rotor turns
  about +a3 with speed Omega; the undeformed blade (before precone) lies along +a1, so a
  blade point at radius r moves in +a2 (the leading edge points toward +a2).
* ``b`` -- undeformed blade section frame: b1 along the reference line (precone tilts it
  out of the disk plane toward +a3), b2 chordwise toward the leading edge, b3 normal to the
  chord on the thrust side. It includes precone, collective pitch and built-in twist
  (pitch is a nose-up rotation about b1: b2 = cos(th) a2 + sin(th) a3 for zero precone).
* ``B`` -- deformed section frame.

Beam reference line: the pitch axis at the quarter chord. Section coordinates (x2, x3) are
measured from it along b2 (toward the leading edge) and b3 (toward the thrust side).
Axial strain of a fibre: eps11 = gamma11 + x3*kappa2 - x2*kappa3.

Beam strain / stress-resultant order: [gamma11, 2gamma12, 2gamma13, kappa1, kappa2, kappa3]
and [F1, F2, F3, M1, M2, M3]. The classical 4x4 section stiffness uses the order
[extension, twist, flap bending (about b2), lag bending (about b3)] = [gamma11, kappa1,
kappa2, kappa3]; S14 = S[0, 1] is the paper's extension-twist coupling.

Ply angle: angle between the fibre and b1 measured in each wall's own axes, positive from
b1 toward the contour tangent, the contour running the same way round every wall, so the
same angle in all four walls is a circumferentially uniform (CUS) layup. A positive CUS ply
angle gives S14 < 0 (paper, Fig. 5), so the centrifugal force twists the blade nose-up.

Rotations: Rodrigues parameters theta = 2 tan(alpha/2) n (paper eq. 5). C(theta) is the
direction-cosine matrix of the deformation, C^{Ba} = C^{ba} C.

Inflow: lambda positive down through the disk (adds to the axial velocity seen by the
blade); the relative wind of a section is W = C^{Ba}(v_a + omega_a x u_a + u_a_dot +
lambda a3) (paper eq. 13).
"""

__version__ = "0.1.0"

# The public Python API (rotornlp.api), imported on first use so that ``import rotornlp`` and
# the command-line modules stay light:
#   rotornlp.load(path, overrides=()) -> RotorProblem   (edit by dotted path, free/fix/bound,
#       set_study, analyze(), optimize(warm_start=...))
#   rotornlp.Result, rotornlp.load_result(path)
# and the sweep module (rotornlp.sweep.run_sweep(problem, params, ...): grids on Dask), which
# is built on the API (the API does not import it).
_API_NAMES = ("load", "load_result", "RotorProblem", "Result", "model_key", "nlp_key",
              "DESIGN_PATHS")
_LAZY_MODULES = ("sweep",)
__all__ = ["__version__", *_API_NAMES, *_LAZY_MODULES]


def __getattr__(name):
    if name in _API_NAMES:
        from rotornlp import api

        return getattr(api, name)
    if name in _LAZY_MODULES:
        import importlib

        return importlib.import_module(f"rotornlp.{name}")
    raise AttributeError(f"module 'rotornlp' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_API_NAMES) | set(_LAZY_MODULES))
