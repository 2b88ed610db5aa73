"""results/*.md are rendered by scripts from the JSON beside them (results/README.md, issue 16).

For every ``results/make_*.py`` that defines ``render`` (the convention of
``results/_pipeline.py``):

1. re-rendering from the stored JSON reproduces the stored markdown byte for byte (a hand
   edit of a .md, or a render template changed without re-rendering, fails naming the file
   and the first differing line);
2. no number of the markdown is typed into the template. The check perturbs the inputs: every
   float of the JSON inputs (paper_values.json included) is multiplied by its own random
   factor in [2.5, 3.5] and the page is rendered again, twice (two seeds). A number written
   from the data changes (such a factor changes the leading digits of any value, at any
   rounding, except a value rounded to 0); a number that stays in both, at the same place of
   the page (the pages are aligned piece by piece), is a literal of the template -- unless
   it is an integer of the JSON or a count of its entries (integers are not perturbed:
   indices must stay valid), a number inside a string of the JSON (overrides, reasons), 0,
   or in the documented allowlist below.
   Derived numbers (a percentage, a difference, a torque from a thrust) are fine: they move
   with the data.

Imports the render functions only: nothing is solved (a few seconds).
"""

from __future__ import annotations

import difflib
import importlib.util
import random
import re
import sys
from pathlib import Path

import pytest

RESULTS = Path(__file__).resolve().parent.parent / "results"
sys.path.insert(0, str(RESULTS))
import _pipeline  # noqa: E402

SCRIPTS = sorted(p for p in RESULTS.glob("make_*.py") if p.name != "make_all.py")

# numbers that are structural, or are inputs of the model/method stated in prose rather than
# results: {markdown file: {number: reason}}; every entry says why it is not from the JSON.
ALLOWED: dict[str, dict[str, str]] = {
    "baseline.md": {"0.5": "the weights of the objective 0.5 F_M + 0.5 eta (its definition)"},
    "rotor_speed.md": {"0.5": "the weights of the objective 0.5 F_M + 0.5 eta (its definition)"},
    "couplings.md": {"0.5": "the weights of the objective 0.5 F_M + 0.5 eta (its definition)"},
    "hover_sweep.md": {"219486": "citation: NASA/CR-2017-219486"},
    "nested_benchmark.md": {"1e-6": "a key of rotornlp.nested.summarize: time to reach the "
                                    "SAND objective to 1e-6 relative"},
    "sweep_benchmark.md": {  # the set-up of rotornlp.sweep.bench_sweep (its docstring)
        "8": "bench_sweep: 8 ply-angle analyses", "40": "bench_sweep: angles -40..30, -40..40",
        "4": "8 points over 2 workers, the ideal", "0.5": "the weights K1 = K2 = 0.5",
        "1e-6": "bench_sweep: optima equal to 1e-6 in the objective are one",
        "1e-3": "bench_sweep: and to 1e-3 deg in the ply angle",
        "5": "load average over 1/5/15 min (a label)", "15": "load average over 1/5/15 min",
    },
    "baseline_box.md": {"64": "the name of the airfoil family, NACA 64-series"},
    "fe_section.md": {
        "4": "the order of the classical 4x4 stiffness matrix",
        "6": "the order of the Timoshenko 6x6 matrix; the [-15]6 layup of the published case",
        "15": "the name of the published case, CUS [-15]6 box",
        "59": "citation: Int. J. Eng. Sci. volume 59",
        "735": "the paper's computer, HP 9000-735",
        "9000": "the paper's computer, HP 9000-735",
    },
}
# work in progress (issue 16): pages whose template still carries typed numbers, and scripts
# without a render step yet; each entry is on the lead's TODO list
PENDING_TYPED: dict[str, str] = {}
PENDING_SCRIPTS: set[str] = set()
# the number after these words is a reference, not a value: Table 2, Fig. 7, eq. 25, issue 6
# ... and a radial station (0.75R) names a place on the blade
REFERENCE = re.compile(r"\b(?:issues?|Tables?|Figs?\.|eqs?\.|Eqs?\.|equation|Ref\.|runs?|"
                       r"Appendix|App\.|Section)\s+\d+(?:\s*(?:-|–|and|,)\s*\d+)*"
                       r"|\b\d\.\d+R\b")
INLINE_CODE = re.compile(r"`[^`\n]*`")
# a number: not part of a name (S11, xv15, beta_14, XV-15, [15]6) nor an exponent (C_T^1.5)
NUMBER = re.compile(r"(?<![\w.\]^])(?<![A-Za-z_][-−])[-+−]?\d[\d,]*(?:\.\d+)?(?:[eE][-+]?\d+)?")
YEAR = re.compile(r"(?:19|20)\d\d")


def _module(path: Path):
    spec = importlib.util.spec_from_file_location(f"results_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _rendering_scripts():
    modules = [_module(p) for p in SCRIPTS]
    return [m for m in modules if hasattr(m, "render")]


MODULES = _rendering_scripts()
IDS = [m.OUTPUT for m in MODULES]


def _normalize(token: str) -> str:
    token = token.replace("−", "-").replace(",", "").lstrip("+")
    return token.lstrip("-") if token.strip("-0.") else "0"


def numbers(text: str) -> set[str]:
    """The numbers of a markdown page, normalized (sign, thousands separators dropped),
    without inline code, references (Table 2, eq. 25) and years."""
    text = REFERENCE.sub(" ", INLINE_CODE.sub(" ", text))
    return {_normalize(t) for t in NUMBER.findall(text)
            if not YEAR.fullmatch(t.replace(",", ""))}


def _split(page: str) -> tuple[list[str], list[str]]:
    """A page as text pieces t0..tk with the numbers n1..nk between them."""
    parts = re.split(f"({NUMBER.pattern})", REFERENCE.sub(" ", INLINE_CODE.sub(" ", page)))
    return parts[0::2], parts[1::2]


def unmoved_numbers(text: str, moved: str) -> set[str]:
    """Numbers of ``text`` that ``moved`` has unchanged at the same place. The text pieces
    between the numbers of the two pages are aligned (difflib); inside an equal run of text
    pieces, the numbers between them correspond one to one. Position-aware: a perturbed value
    that happens to equal another value of the page does not hide a typed one, and a render
    whose structure changes with the data (a row more or less) is still compared."""
    text_a, num_a = _split(text)
    text_b, num_b = _split(moved)
    matcher = difflib.SequenceMatcher(None, text_a, text_b, autojunk=False)
    out = set()
    for block in matcher.get_matching_blocks():
        for k in range(1, block.size):  # number k-1 of the block sits between pieces k-1, k
            a, b = num_a[block.a + k - 1], num_b[block.b + k - 1]
            if _normalize(a) == _normalize(b) and not YEAR.fullmatch(a.replace(",", "")):
                out.add(_normalize(a))
    return out


def _perturb(value, rng):
    """Every float times its own factor in [2.5, 3.5] (a common factor would leave ratios,
    such as a gain in percent, unchanged)."""
    if isinstance(value, dict):
        return {k: _perturb(v, rng) for k, v in value.items()}
    if isinstance(value, list):
        return [_perturb(v, rng) for v in value]
    if isinstance(value, float):
        return value * (2.5 + rng.random())
    return value


def _json_literals(value, out: set[str]) -> set[str]:
    """Numbers the JSON holds unperturbed: its integers and the numbers inside its strings."""
    if isinstance(value, dict):
        for k, v in value.items():
            out |= numbers(str(k))
            _json_literals(v, out)
    elif isinstance(value, list):
        out.add(str(len(value)))  # a count of the JSON's entries
        for v in value:
            _json_literals(v, out)
    elif isinstance(value, bool):
        pass
    elif isinstance(value, int):
        out.add(_normalize(str(value)))
    elif isinstance(value, str):
        out |= numbers(value)
    return out


def test_every_results_script_has_a_render_step():
    """Every results script follows the convention (a new one must too)."""
    missing = [p.name for p in SCRIPTS if p not in {Path(m.__file__) for m in MODULES}
               and p.name not in PENDING_SCRIPTS]
    assert not missing, f"results scripts without render(data): {missing}"
    for m in MODULES:
        assert m.OUTPUT.endswith(".md") and m.INPUTS, m.__file__
        assert all((RESULTS / name).exists() for name in m.INPUTS), (m.OUTPUT, m.INPUTS)


@pytest.mark.parametrize("module", MODULES, ids=IDS)
def test_markdown_rerenders_identically(module):
    stored = (RESULTS / module.OUTPUT).read_text()
    fresh = module.render(_pipeline.read_inputs(module))
    if fresh != stored:
        old, new = stored.splitlines(), fresh.splitlines()
        line = next((i for i, (a, b) in enumerate(zip(old, new, strict=False)) if a != b),
                    min(len(old), len(new)))
        diff = "\n".join(list(difflib.unified_diff(old, new, "stored", "rendered",
                                                   lineterm="", n=0))[:8])
        pytest.fail(f"results/{module.OUTPUT} differs from its render at line {line + 1}: "
                    f"run python results/{Path(module.__file__).name} --render\n{diff}")


@pytest.mark.parametrize("module", MODULES, ids=IDS)
def test_no_hand_typed_numbers(module):
    if module.OUTPUT in PENDING_TYPED:
        pytest.xfail(PENDING_TYPED[module.OUTPUT])
    data = _pipeline.read_inputs(module)
    text = module.render(data)
    fixed = numbers(text)
    for seed in (1, 2):  # a number is typed if it stays under two independent perturbations
        rng = random.Random(seed)
        fixed &= unmoved_numbers(text, module.render(_perturb(data, rng)))
    literal = _json_literals(data, set()) | {"0"}
    allowed = set(ALLOWED.get(module.OUTPUT, {}))
    typed = sorted(fixed - literal - allowed, key=lambda t: float(t))
    assert not typed, (f"results/{module.OUTPUT}: numbers that do not move with the JSON "
                       f"(typed into the template?): {typed}")


def test_number_tokenizer():
    """The tokenizer the check relies on."""
    text = ("F_M 0.8946 at C_T/sigma 0.13, 25,000 ft, -0.344, +2.36%, 9.8e-11, S11, xv15, "
            "Table 2, eq. 25, Figs. 3 and 4, issue 16, `--points 11`, 2017, 0.75R, −1.5, XV-15, "
            "0.05-0.15, C_T^1.5")
    assert numbers(text) == {"0.8946", "0.13", "25000", "0.344", "2.36", "9.8e-11",
                             "1.5", "0.05", "0.15"}


def test_make_all_orders_every_script():
    """make_all.py runs every results script once, each after the scripts whose JSON it
    reads (INPUTS written by another script's compute: that script comes first)."""
    make_all = _module(RESULTS / "make_all.py")
    order = make_all.scripts()
    assert sorted(order) == sorted(p.stem for p in SCRIPTS)
    writer = {name: Path(m.__file__).stem for m in MODULES
              for name in getattr(m, "WRITES", m.INPUTS[:1])}
    for m in MODULES:
        me = Path(m.__file__).stem
        for name in m.INPUTS:
            if name in writer and writer[name] != me:
                assert order.index(writer[name]) < order.index(me), (me, name)
