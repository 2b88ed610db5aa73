"""``python -m rotornlp.schema --markdown | --json-schema``: the reference page of the problem
file or its JSON Schema on stdout (docs/problem_file.md, docs/problem.schema.json)."""

from __future__ import annotations

import argparse
import sys

from rotornlp.schema.export import json_schema_text, markdown


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rotornlp.schema",
                                     description="The problem-file schema: reference page or "
                                                 "JSON Schema on stdout.")
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--markdown", action="store_true", help="the reference page (markdown)")
    what.add_argument("--json-schema", action="store_true", help="the JSON Schema (draft-07)")
    args = parser.parse_args(argv)
    sys.stdout.write(markdown() if args.markdown else json_schema_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
