"""YAML reading that keeps where every value came from.

Only plain YAML data (the SafeLoader's tags: maps, lists, strings, numbers, booleans, null)
is accepted; any other tag is refused, so no object is ever constructed from YAML. Every
value's position is kept in a ``marks`` dict keyed by its path, e.g.
``("blocks", "rac", "params", "kp") -> Location(file, line, column)``.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml
from yaml.constructor import ConstructorError, SafeConstructor
from yaml.nodes import MappingNode, ScalarNode, SequenceNode

from .errors import DiagramError, Location, Problem

Marks = dict[tuple, Location]
KEY = "\x00key"
"""``marks[path + (KEY,)]`` is where the *key* of the mapping entry at ``path`` stands."""


def _loc(file: str, mark) -> Location:
    return Location(file, mark.line + 1, mark.column + 1)


def load_text(text: str, file: str) -> tuple[Any, Marks]:
    """Parse YAML text; return (data, marks) or raise DiagramError with positions."""
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = _loc(file, mark) if mark else Location(file)
        raise DiagramError(Problem(f"not valid YAML: {exc.problem or exc.context}", where,
                                   hint="check indentation, colons and brackets")) from None
    except yaml.YAMLError as exc:
        raise DiagramError(Problem(f"not valid YAML: {exc}", Location(file))) from None
    finally:
        loader.dispose()
    marks: Marks = {}
    problems: list[Problem] = []
    if node is None:
        return None, marks
    data = _build(node, (), file, marks, problems, SafeConstructor())
    if problems:
        raise DiagramError(problems)
    return data, marks


def load_file(path: str | Path) -> tuple[Any, Marks, str]:
    """Read and parse a YAML file; return (data, marks, text)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise DiagramError(Problem("file not found", Location(str(path)),
                                   hint="check the path")) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise DiagramError(Problem(f"cannot read file: {exc}", Location(str(path)))) from None
    data, marks = load_text(text, str(path))
    return data, marks, text


_PLAIN_TAGS = ("tag:yaml.org,2002:map", "tag:yaml.org,2002:seq")


def _build(node, path: tuple, file: str, marks: Marks, problems: list[Problem],
           cons: SafeConstructor) -> Any:
    marks[path] = _loc(file, node.start_mark)
    if isinstance(node, (MappingNode, SequenceNode)) and node.tag not in _PLAIN_TAGS:
        problems.append(Problem(f"YAML tag {node.tag!r} is not allowed", marks[path],
                                hint="diagrams hold plain data only: remove the tag"))
        return None
    if isinstance(node, MappingNode):
        try:
            cons.flatten_mapping(node)
        except ConstructorError as exc:
            problems.append(Problem(f"bad merge key: {exc.problem}", marks[path]))
            return {}
        out: dict = {}
        for knode, vnode in node.value:
            key = _scalar(knode, file, problems, cons)
            if isinstance(key, (list, dict)) or key is None and not isinstance(knode, ScalarNode):
                problems.append(Problem("mapping keys must be plain scalars",
                                        _loc(file, knode.start_mark)))
                continue
            if key in out:
                problems.append(Problem(f"key {key!r} given twice", _loc(file, knode.start_mark),
                                        hint="remove one of them"))
                continue
            marks[path + (key, KEY)] = _loc(file, knode.start_mark)
            out[key] = _build(vnode, path + (key,), file, marks, problems, cons)
        return out
    if isinstance(node, SequenceNode):
        return [_build(v, path + (i,), file, marks, problems, cons)
                for i, v in enumerate(node.value)]
    return _scalar(node, file, problems, cons)


def _scalar(node, file: str, problems: list[Problem], cons: SafeConstructor) -> Any:
    if not isinstance(node, ScalarNode):
        problems.append(Problem("expected a plain value here", _loc(file, node.start_mark)))
        return None
    try:
        value = cons.construct_object(node, deep=True)
    except ConstructorError:
        problems.append(Problem(f"YAML tag {node.tag!r} is not allowed", _loc(file, node.start_mark),
                                hint="diagrams hold plain data only: remove the tag"))
        return None
    if not isinstance(value, (str, int, float, bool, type(None))):
        value = str(value)  # e.g. timestamps: keep as text
    # YAML 1.1 reads 1e-3 (no dot) as a string: accept it as a number.
    if isinstance(value, str) and node.style is None:
        try:
            num = float(value)
        except ValueError:
            pass
        else:
            if any(c in value for c in "eE") and value.strip()[0] in "+-.0123456789":
                return num
    return value
