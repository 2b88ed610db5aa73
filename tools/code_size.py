"""Sizes against the style limits: modules over 800 lines, functions over 120 lines.

    python tools/code_size.py [ROOT ...]     # default: rotornlp results

A function's length is its ``def`` line to its last line (decorators and docstring
included, nested functions counted inside their parent and listed on their own too).
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

MODULE_LIMIT = 800
FUNCTION_LIMIT = 120


def sizes(roots):
    modules, functions = [], []
    for root in roots:
        for path in sorted(Path(root).rglob("*.py")):
            text = path.read_text(encoding="utf-8")
            modules.append((len(text.splitlines()), str(path)))
            for node in ast.walk(ast.parse(text)):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    length = node.end_lineno - node.lineno + 1
                    functions.append((length, f"{path}:{node.lineno} {node.name}"))
    return modules, functions


def main(argv=None) -> int:
    roots = list(sys.argv[1:] if argv is None else argv) or ["rotornlp", "results"]
    modules, functions = sizes(roots)
    for root in roots:
        total = sum(n for n, p in modules if p.startswith(root))
        count = sum(1 for _, p in modules if p.startswith(root))
        print(f"{root}: {count} files, {total} lines")
    print(f"modules over {MODULE_LIMIT} lines:")
    for n, p in sorted(modules, reverse=True):
        if n > MODULE_LIMIT:
            print(f"  {n:5d} {p}")
    print(f"functions over {FUNCTION_LIMIT} lines:")
    for n, p in sorted(functions, reverse=True):
        if n > FUNCTION_LIMIT:
            print(f"  {n:5d} {p}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
