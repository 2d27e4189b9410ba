"""Block types: the engine's own table plus tables found through the ``cosim.blocks``
entry-point group (the built-in library registers itself this way, as third parties do).

An entry point may load to a Block subclass (registered under its ``type_name`` or the
entry point's name) or to a dict ``type name -> Block subclass | "module:Class"``.
Classes behind ``"module:Class"`` strings are imported only when first used.
"""
from __future__ import annotations

import difflib
import hashlib
import importlib
import importlib.util
import sys
import traceback
from importlib.metadata import entry_points
from pathlib import Path

from .block import Block
from .errors import DiagramError, Location, Problem

ENTRY_POINT_GROUP = "cosim.blocks"
ENGINE_TABLE: dict[str, str] = {"fmu": "cosim.fmu.block:FmuBlock"}


class Registry:
    """Maps block type names to classes; lazily imports them."""

    def __init__(self, table: dict[str, object] | None = None):
        self._targets: dict[str, object] = dict(ENGINE_TABLE if table is None else table)
        self._classes: dict[str, type[Block]] = {}

    @classmethod
    def default(cls) -> "Registry":
        reg = cls()
        for ep in sorted(entry_points(group=ENTRY_POINT_GROUP), key=lambda e: e.name):
            reg.add_entry(ep.name, ep.load())
        return reg

    def add_entry(self, name: str, obj: object) -> None:
        if isinstance(obj, dict):
            for k, v in obj.items():
                self.add(k, v)
        elif isinstance(obj, type) and issubclass(obj, Block):
            self.add(obj.type_name or name, obj)
        else:
            raise TypeError(f"entry point {name!r} is neither a Block class nor a table")

    def add(self, type_name: str, target: object) -> None:
        if type_name in self._targets and self._targets[type_name] != target:
            raise ValueError(f"block type {type_name!r} registered twice")
        self._targets[type_name] = target

    def extended(self, extra: dict[str, object]) -> "Registry":
        """A copy of this registry with more types (e.g. blocks defined in a script)."""
        reg = Registry(dict(self._targets))
        for k, v in extra.items():
            reg.add(k, v)
        return reg

    def names(self) -> list[str]:
        return sorted(self._targets)

    def __contains__(self, name: str) -> bool:
        return name in self._targets

    def get(self, name: str) -> type[Block]:
        """The class for ``name``; KeyError if unknown (see :meth:`suggest`)."""
        cls = self._classes.get(name)
        if cls is None:
            target = self._targets[name]
            if isinstance(target, str):
                mod, _, attr = target.partition(":")
                cls = getattr(importlib.import_module(mod), attr)
            else:
                cls = target
            if not cls.type_name:
                cls.type_name = name
            self._classes[name] = cls
        return cls

    def suggest(self, name: str) -> str | None:
        close = difflib.get_close_matches(name, self.names(), n=1)
        return close[0] if close else None


_default: Registry | None = None


def default_registry() -> Registry:
    global _default
    if _default is None:
        _default = Registry.default()
    return _default


# -- user blocks next to a diagram: ``modules:`` -----------------------------------------
_loaded: dict[tuple, object] = {}


def with_modules(spec, registry: Registry) -> Registry:
    """``registry`` extended with the Block subclasses of the diagram's ``modules:``
    (each registered under its ``type_name``). Records ``spec.module_types``. Raises one
    DiagramError listing every problem: refused (``--no-modules``), missing, failing to
    import (with the module's file and line), no Block subclass, a type defined twice."""
    refs = getattr(spec, "modules", None) or []
    if not refs:
        return registry
    if not getattr(spec, "allow_modules", True):
        raise DiagramError([Problem(f"modules: {r.text!r} refused by --no-modules", r.where,
                                    hint="this diagram loads Python code; run without "
                                         "--no-modules if you trust it") for r in refs])
    P: list[Problem] = []
    found: dict[str, tuple[type[Block], str]] = {}
    for ref in refs:
        module = _import(ref, P)
        if module is None:
            continue
        classes = [c for c in vars(module).values() if isinstance(c, type)
                   and issubclass(c, Block) and c is not Block
                   and c.__module__ == module.__name__]
        if not classes:
            P.append(Problem(f"modules: {ref.text!r} defines no Block subclass", ref.where,
                             hint="define class MyBlock(cosim.Block) with type_name = 'my_block'"))
        for cls in classes:
            name = cls.type_name or cls.__name__.lower()
            if name in found and found[name][0] is not cls:
                P.append(Problem(f"block type {name!r} is defined by both modules "
                                 f"{found[name][1]!r} and {ref.text!r}", ref.where,
                                 hint="give one of the classes another type_name"))
            elif name in registry and name not in found:
                P.append(Problem(f"block type {name!r} of module {ref.text!r} is already a "
                                 "registered type", ref.where,
                                 hint="choose another type_name (`cosim blocks` lists them)"))
            found[name] = (cls, ref.text)
    if P:
        raise DiagramError(P)
    spec.module_types = {name: text for name, (_, text) in found.items()}
    return registry.extended({name: cls for name, (cls, _) in found.items()})


def _import(ref, P: list[Problem]):
    if ref.path is None:
        try:
            return importlib.import_module(ref.text)
        except Exception as exc:  # noqa: BLE001 - reported where it happened
            P.append(_import_problem(ref, exc, None))
            return None
    path = Path(ref.path)
    if not path.is_file():
        P.append(Problem(f"modules: {ref.text!r} not found (resolved to {path})", ref.where,
                         hint="a relative path is read from the folder of the YAML file "
                              "that names it"))
        return None
    path = path.resolve()
    key = (str(path), path.stat().st_mtime_ns)
    if key in _loaded:
        return _loaded[key]
    name = f"cosim_user_{path.stem}_{hashlib.sha1(str(path).encode()).hexdigest()[:8]}"
    mspec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(mspec)
    sys.modules[name] = module
    sys.path.insert(0, str(path.parent))  # helpers beside the module import as usual
    try:
        mspec.loader.exec_module(module)
    except BaseException as exc:  # noqa: BLE001 - SystemExit in a module is an error too
        sys.modules.pop(name, None)
        if isinstance(exc, KeyboardInterrupt):
            raise
        P.append(_import_problem(ref, exc, path))
        return None
    finally:
        try:
            sys.path.remove(str(path.parent))
        except ValueError:
            pass
    _loaded[key] = module
    return module


def _import_problem(ref, exc: BaseException, path: Path | None) -> Problem:
    """The error at its own file and line (the module's), not at the diagram."""
    what = f"{type(exc).__name__}: {exc}"
    if isinstance(exc, SyntaxError) and exc.filename:
        where = Location(exc.filename, exc.lineno or 0, exc.offset or 0)
        what = f"SyntaxError: {exc.msg}"
    else:
        where = ref.where
        frames = traceback.extract_tb(exc.__traceback__)
        own = [f for f in frames if path is not None and Path(f.filename) == path]
        if own or frames and path is None:
            f = (own or frames)[-1]
            where = Location(f.filename, f.lineno or 0, 1)
    return Problem(f"module {ref.text!r} failed to load: {what}", where,
                   hint=f"named in modules: at {ref.where}" if ref.where else None)
