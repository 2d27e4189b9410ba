"""YAML reading that keeps where every value came from.

Only plain YAML data (the SafeLoader's tags: maps, lists, strings, numbers, booleans, null)
is accepted; any other tag is refused, so no object is ever constructed from YAML. Every
value's position is kept in a ``marks`` dict keyed by its path, e.g.
``("blocks", "rac", "params", "kp") -> Location(file, line, column)``.

Hostile input is refused with a located problem, never an exception: files larger than
:data:`MAX_FILE_BYTES`, nesting deeper than :data:`MAX_DEPTH`, more than :data:`MAX_VALUES`
values after alias expansion (the "billion laughs"), numbers longer than
:data:`MAX_NUMBER_CHARS` characters, characters YAML forbids and bytes that are not UTF-8.
"""
from __future__ import annotations

import copy
import re
from pathlib import Path
from typing import Any

import yaml
from yaml.constructor import ConstructorError, SafeConstructor
from yaml.nodes import MappingNode, ScalarNode, SequenceNode

from .errors import DiagramError, Location, Problem

_NUMBER = re.compile(r"[-+]?[0-9_.]+([eE][-+]?[0-9]+)?")

Marks = dict[tuple, Location]
MAX_FILE_BYTES = 8 << 20
"""Largest YAML file read (8 MiB): diagrams are small; a larger file is a mistake."""
MAX_DEPTH = 64
"""Deepest nesting of maps and lists."""
MAX_VALUES = 200_000
"""Most values in one document, counting every alias expansion."""
MAX_NUMBER_CHARS = 100
"""Longest number literal (digits, sign, dot and exponent)."""
KEY = "\x00key"
"""``marks[path + (KEY,)]`` is where the *key* of the mapping entry at ``path`` stands."""


def _loc(file: str, mark) -> Location:
    return Location(file, mark.line + 1, mark.column + 1)


PARSED_KEPT = 256
"""How many parsed texts are kept: a sweep's runs read the same few files again and again
(a diagram, its ``extends`` chain and sub-diagrams, twice per run), and PyYAML's pure-Python
parser costs more than a short compiled run."""
_parsed: dict[tuple[str, str], tuple[Any, Marks]] = {}


def load_text(text: str, file: str) -> tuple[Any, Marks]:
    """Parse YAML text; return (data, marks) or raise DiagramError with positions. The same
    text of the same file parsed before gives a copy of the kept result."""
    kept = _parsed.get((file, text))
    if kept is not None:
        return copy.deepcopy(kept[0]), dict(kept[1])
    data, marks = _parse(text, file)
    if len(_parsed) >= PARSED_KEPT:
        _parsed.pop(next(iter(_parsed)))
    _parsed[(file, text)] = (copy.deepcopy(data), dict(marks))
    return data, marks


def _parse(text: str, file: str) -> tuple[Any, Marks]:
    try:
        loader = yaml.SafeLoader(text)
    except yaml.reader.ReaderError as exc:
        raise DiagramError(_reader_problem(exc, text, file)) from None
    try:
        node = loader.get_single_node()
    except yaml.reader.ReaderError as exc:
        raise DiagramError(_reader_problem(exc, text, file)) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = _loc(file, mark) if mark else Location(file)
        raise DiagramError(Problem(f"not valid YAML: {exc.problem or exc.context}", where,
                                   hint="check indentation, colons and brackets")) from None
    except yaml.YAMLError as exc:
        raise DiagramError(Problem(f"not valid YAML: {exc}", Location(file))) from None
    except RecursionError:
        raise DiagramError(Problem(f"nesting deeper than {MAX_DEPTH} levels", Location(file),
                                   hint="diagrams nest a few levels; check the brackets"))
    finally:
        loader.dispose()
    marks: Marks = {}
    problems: list[Problem] = []
    if node is None:
        return None, marks
    budget = _Budget()
    try:
        data = _build(node, (), file, marks, problems, SafeConstructor(), budget)
    except _TooBig as exc:
        raise DiagramError(exc.problem) from None
    if problems:
        raise DiagramError(problems)
    return data, marks


def load_file(path: str | Path) -> tuple[Any, Marks, str]:
    """Read and parse a YAML file; return (data, marks, text)."""
    p = Path(path)
    where = Location(str(path))
    if p.is_dir():
        raise DiagramError(Problem("is a folder, not a YAML file", where,
                                   hint="name a .yaml file"))
    try:
        with open(p, "rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise DiagramError(Problem("file not found", where, hint="check the path")) from None
    except OSError as exc:
        raise DiagramError(Problem(f"cannot read file: {exc.strerror or exc}", where)) from None
    if len(raw) > MAX_FILE_BYTES:
        raise DiagramError(Problem(f"larger than {MAX_FILE_BYTES >> 20} MiB: not a diagram",
                                   where, hint="name the diagram's YAML file"))
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line, col = _line_col(raw, exc.start)
        raise DiagramError(Problem(f"byte 0x{raw[exc.start]:02x} is not UTF-8",
                                   Location(str(path), line, col),
                                   hint="save the file as UTF-8")) from None
    data, marks = load_text(text, str(path))
    return data, marks, text


def _line_col(text, offset: int) -> tuple[int, int]:
    """1-based line and column of ``offset`` in ``text`` (str or bytes)."""
    nl = "\n" if isinstance(text, str) else b"\n"
    line = text.count(nl, 0, offset) + 1
    return line, offset - (text.rfind(nl, 0, offset) + 1) + 1


def _reader_problem(exc, text: str, file: str) -> Problem:
    line, col = _line_col(text, exc.position) if exc.position is not None else (0, 0)
    what = (f"character U+{exc.character:04X}" if isinstance(exc.character, int)
            else "a character")
    return Problem(f"{what} is not allowed in YAML", Location(file, line, col),
                   hint="remove control characters; quote or escape them as \\uXXXX")


class _TooBig(Exception):
    def __init__(self, problem: Problem):
        self.problem = problem


class _Budget:
    """Counts built values against MAX_VALUES (aliases count each time they expand)."""

    __slots__ = ("left",)

    def __init__(self) -> None:
        self.left = MAX_VALUES


_PLAIN_TAGS = ("tag:yaml.org,2002:map", "tag:yaml.org,2002:seq")


def _build(node, path: tuple, file: str, marks: Marks, problems: list[Problem],
           cons: SafeConstructor, budget: _Budget) -> Any:
    marks[path] = _loc(file, node.start_mark)
    budget.left -= 1
    if budget.left < 0:
        raise _TooBig(Problem(f"more than {MAX_VALUES} values (aliases expand each time they "
                              "are used)", marks[path], hint="a diagram needs far fewer; "
                              "check anchors (&) and aliases (*)"))
    if len(path) > MAX_DEPTH:
        raise _TooBig(Problem(f"nesting deeper than {MAX_DEPTH} levels", marks[path],
                              hint="diagrams nest a few levels"))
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
            out[key] = _build(vnode, path + (key,), file, marks, problems, cons, budget)
        return out
    if isinstance(node, SequenceNode):
        return [_build(v, path + (i,), file, marks, problems, cons, budget)
                for i, v in enumerate(node.value)]
    return _scalar(node, file, problems, cons)


def _scalar(node, file: str, problems: list[Problem], cons: SafeConstructor) -> Any:
    if not isinstance(node, ScalarNode):
        problems.append(Problem("expected a plain value here", _loc(file, node.start_mark)))
        return None
    if len(node.value) > MAX_NUMBER_CHARS and node.style is None \
            and node.value.lstrip("+-.")[:1].isdigit() and _NUMBER.fullmatch(node.value):
        problems.append(Problem(f"a number of {len(node.value)} characters (at most "
                                f"{MAX_NUMBER_CHARS})", _loc(file, node.start_mark),
                                hint="write large or small values with an exponent, e.g. 1e6"))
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
