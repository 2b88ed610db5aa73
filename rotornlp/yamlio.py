"""Reading YAML inputs (problem, section and beam files) with the project's errors.

Every YAML document of the project is read by :func:`safe_load`: PyYAML's safe loader (no
tags that construct Python objects) that also refuses a mapping with the same key twice.
Plain YAML keeps the last of two equal keys without a word (``blades: 3`` then ``blades: 4``
silently runs with 4); here it is a :class:`DuplicateKeyError` naming the key and both lines.
"""

from __future__ import annotations

import yaml

from rotornlp.errors import ProblemError


class DuplicateKeyError(yaml.constructor.ConstructorError):
    """A mapping with the same key twice (``key``, 1-based ``first_line`` and ``line``)."""

    def __init__(self, key, first_line: int, line: int, node_mark):
        self.key = key
        self.first_line = first_line
        self.line = line
        super().__init__(None, None, f"duplicate key '{key}' (lines {first_line} and {line})",
                         node_mark)


class _StrictSafeLoader(yaml.SafeLoader):
    """yaml.SafeLoader refusing duplicate mapping keys (merge keys ``<<`` still work)."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    hash(key)
                except TypeError:
                    continue  # PyYAML reports an unhashable key itself
                line = key_node.start_mark.line + 1
                if key in seen:
                    raise DuplicateKeyError(key, seen[key], line, key_node.start_mark)
                seen[key] = line
        return super().construct_mapping(node, deep=deep)


def safe_load(text):
    """``yaml.safe_load`` that refuses duplicate mapping keys (DuplicateKeyError)."""
    return yaml.load(text, Loader=_StrictSafeLoader)  # noqa: S506 -- a SafeLoader subclass


def describe_error(exc: yaml.YAMLError) -> str:
    """'duplicate key ...' or 'YAML syntax error at line L, column C: problem'."""
    if isinstance(exc, DuplicateKeyError):
        return exc.problem
    mark = getattr(exc, "problem_mark", None)
    where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
    problem = getattr(exc, "problem", None) or "invalid YAML"
    if isinstance(exc, yaml.constructor.ConstructorError):  # e.g. !!python/object tags
        return f"YAML tag refused{where} (plain YAML only, nothing is constructed): {problem}"
    return f"YAML syntax error{where}: {problem}"


def read_yaml(path: str):
    """:func:`safe_load` of a file; I/O and syntax errors become a one-line ProblemError."""
    try:
        with open(path, encoding="utf-8") as handle:
            return safe_load(handle)
    except FileNotFoundError:
        raise ProblemError("", f"cannot open {path}: no such file") from None
    except IsADirectoryError:
        raise ProblemError("", f"cannot read {path}: is a directory") from None
    except OSError as exc:
        raise ProblemError("", f"cannot read {path}: {exc.strerror}") from None
    except UnicodeDecodeError:
        raise ProblemError("", f"cannot read {path}: not UTF-8 text") from None
    except DuplicateKeyError as exc:
        raise ProblemError("", f"{path}: {exc.problem}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ProblemError("", f"{path} is not valid YAML{where}") from None
