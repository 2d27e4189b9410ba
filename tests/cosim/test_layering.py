"""The import rules of docs/architecture.md, checked by parsing imports with ``ast``."""
from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
TREES = ("cosim", "blocks", "wmr_study", "bench")

# Engine layers, lowest first: a module may import modules of its own or a lower layer only.
LAYERS = [
    ("errors", ["cosim.errors"]),
    ("contract", ["cosim.block"]),
    ("leaves", ["cosim.yamlsrc", "cosim.graph", "cosim.solvers", "cosim.loops", "cosim.probe",
                "cosim.foxglove", "cosim.state", "cosim.ccall"]),
    ("spec", ["cosim.diagram", "cosim.subsystem", "cosim.schema", "cosim.registry",
              "cosim.instance"]),
    ("model", ["cosim.model", "cosim.elaborate", "cosim.testing", "cosim.fmu"]),
    ("schedule", ["cosim.schedule", "cosim.explain"]),
    ("step", ["cosim.codegen", "cosim.master"]),
    ("recording", ["cosim.recording"]),
    ("run", ["cosim.runner", "cosim.describe", "cosim.api", "cosim.cli", "cosim.fmu.cli",
             "cosim.checkpoint",
             "cosim"]),
]
TOP = len(LAYERS) - 1  # modules not listed (added later) count as the top layer

# What code outside the engine may import from it.
BLOCK_FACING = {"cosim", "cosim.block", "cosim.errors", "cosim.testing", "cosim.foxglove",
                "cosim.recording"}
STUDY_FACING = {"cosim", "cosim.recording", "cosim.sweep"}

# Standard-library names documented as public despite the underscore.
PUBLIC_UNDERSCORE = {("os", "_exit"), ("sys", "_getframe")}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _files(tree: str) -> list[Path]:
    base = ROOT / tree
    return sorted(base.rglob("*.py")) if base.is_dir() else []


def _is_module(name: str) -> bool:
    p = ROOT.joinpath(*name.split("."))
    return p.with_suffix(".py").is_file() or (p / "__init__.py").is_file()


def _absolute(path: Path, node: ast.ImportFrom) -> str:
    if not node.level:
        return node.module or ""
    package = list(path.relative_to(ROOT).parts[:-1])
    package = package[:len(package) - (node.level - 1)]
    return ".".join(package + ([node.module] if node.module else []))


def imports(path: Path) -> list[tuple[int, str, str | None]]:
    """(line, module, name) for each import: ``import a.b`` gives (n, "a.b", None); ``from a
    import b`` gives (n, "a.b", None) when a.b is a module of this tree, else (n, "a", "b")."""
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name, None) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = _absolute(path, node)
            for a in node.names:
                sub = f"{base}.{a.name}"
                out.append((node.lineno, sub, None) if _is_module(sub) else
                           (node.lineno, base, a.name))
    return out


def _layer(module: str) -> int:
    best, rank = -1, TOP
    for i, (_, members) in enumerate(LAYERS):
        for m in members:
            if (module == m or module.startswith(m + ".")) and len(m) > best:
                best, rank = len(m), i
    return rank


def _engine(module: str) -> bool:
    return module == "cosim" or module.startswith("cosim.")


ENGINE_FILES = _files("cosim")


@pytest.mark.parametrize("path", ENGINE_FILES, ids=lambda p: _module_name(p))
def test_engine_imports_only_its_own_or_lower_layers(path):
    me = _module_name(path)
    bad = []
    for line, mod, name in imports(path):
        if mod.split(".")[0] in ("blocks", "wmr_study"):
            bad.append(f"{line}: {mod} (the engine never imports blocks or the study)")
        elif _engine(mod) and mod != me and not (mod == "cosim" and name == "__version__"):
            if _layer(mod) > _layer(me):
                bad.append(f"{line}: {mod} ({LAYERS[_layer(mod)][0]}) from "
                           f"{LAYERS[_layer(me)][0]}")
    assert not bad, f"{me} imports upwards:\n" + "\n".join(bad)


def test_errors_and_block_import_nothing_heavier():
    allowed = {"cosim.errors": set(), "cosim.block": {"cosim.errors"}}
    for me, ok in allowed.items():
        path = ROOT.joinpath(*me.split(".")).with_suffix(".py")
        engine = {mod for _, mod, _ in imports(path) if _engine(mod)}
        assert engine <= ok, f"{me} imports {sorted(engine - ok)}"
        third = {mod.split(".")[0] for _, mod, _ in imports(path) if not _engine(mod)}
        assert not third - {"__future__", "dataclasses", "typing", "math", "collections"}, third


OUTER_FILES = _files("blocks") + _files("wmr_study")


@pytest.mark.parametrize("path", OUTER_FILES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_blocks_and_study_use_only_the_public_engine(path):
    rel = path.relative_to(ROOT).parts
    allowed = STUDY_FACING if rel[0] == "wmr_study" else BLOCK_FACING
    bad = [f"{line}: {mod}" for line, mod, _ in imports(path)
           if _engine(mod) and mod not in allowed]
    if rel[0] == "blocks":
        bad += [f"{line}: {mod}" for line, mod, _ in imports(path) if mod.startswith("wmr_study")]
    assert not bad, "imports engine internals:\n" + "\n".join(bad)


# -- private names ------------------------------------------------------------------------
def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def private_uses(path: Path) -> list[str]:
    """``from x import _y``, and ``m._y`` where m is a name bound to an imported module."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    modules: dict[str, str] = {}
    bad = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                modules[a.asname or a.name.split(".")[0]] = a.name if a.asname else \
                    a.name.split(".")[0]
        elif isinstance(node, ast.ImportFrom):
            base = _absolute(path, node)
            for a in node.names:
                if _private(a.name):
                    bad.append(f"{node.lineno}: from {base} import {a.name}")
                elif _is_module(f"{base}.{a.name}"):
                    modules[a.asname or a.name] = f"{base}.{a.name}"
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) \
                and node.value.id in modules and _private(node.attr) \
                and (modules[node.value.id], node.attr) not in PUBLIC_UNDERSCORE:
            bad.append(f"{node.lineno}: {node.value.id}.{node.attr}")
    return bad


@pytest.mark.parametrize("path", [p for t in TREES for p in _files(t)],
                         ids=lambda p: p.relative_to(ROOT).as_posix())
def test_no_module_uses_another_modules_private_names(path):
    bad = private_uses(path)
    assert not bad, "uses private names of other modules:\n" + "\n".join(bad)


def test_the_private_name_check_sees_both_forms(tmp_path, monkeypatch):
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "__init__.py").write_text("")
    (tmp_path / "pkg" / "lib.py").write_text("_x = 1\n")
    f = tmp_path / "pkg" / "use.py"
    f.write_text("import os\nfrom . import lib\nfrom .lib import _x\nlib._x\nos._exit\n"
                 "os.__name__\nself_obj = object()\nself_obj._hidden\n")
    assert private_uses(f) == ["3: from pkg.lib import _x", "4: lib._x"]
