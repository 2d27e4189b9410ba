"""The study application uses only the engine's public API, and the library never uses it."""
import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PUBLIC_ENGINE = {"cosim", "cosim.recording", "cosim.sweep"}


def _imports(folder: Path):
    for path in sorted(folder.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                for a in node.names:
                    yield path, a.name, None
            elif isinstance(node, ast.ImportFrom):
                module = "." * node.level + (node.module or "")
                for a in node.names:
                    yield path, module, a.name


def test_the_study_uses_only_the_public_engine_api_and_no_private_names():
    for path, module, name in _imports(ROOT / "wmr_study"):
        if module.split(".")[0] == "cosim":
            assert module in PUBLIC_ENGINE, f"{path.name} imports {module}"
        assert not (name or "").startswith("_"), f"{path.name} imports {module}.{name}"


def test_the_block_library_does_not_import_the_study():
    for path, module, _ in _imports(ROOT / "blocks"):
        assert module.split(".")[0] != "wmr_study", f"{path} imports {module}"
