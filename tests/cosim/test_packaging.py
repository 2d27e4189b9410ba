"""Packaging, CLI polish and the Foxglove layout (issue 10)."""
from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from cosim.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = next((p / "shared" / "reference" / "foxglove-jsonschema" for p in ROOT.parents[:2]
                  if (p / "shared" / "reference" / "foxglove-jsonschema").is_dir()),
                 ROOT.parent / "shared" / "reference" / "foxglove-jsonschema")


def test_metadata_has_one_version_an_spdx_licence_and_extras():
    meta = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert meta["license"] == "MIT" and meta["license-files"] == ["LICENSE"]
    assert "version" in meta["dynamic"] and meta["classifiers"]
    assert "urls" not in meta  # the project has no public home yet: no invented addresses
    assert not any(d.startswith("matplotlib") for d in meta["dependencies"])
    assert set(meta["optional-dependencies"]) >= {"report", "dask", "all", "test"}
    assert "MIT License" in (ROOT / "LICENSE").read_text()


def test_the_shipped_data_is_read_through_importlib_resources():
    from importlib.resources import files
    data = files("cosim") / "data"
    assert (data / "diagrams" / "paper" / "_base.yaml").is_file()
    assert (data / "fmus" / "common" / "fmi2_wrapper.c").is_file()
    assert (data / "diagram.schema.json").is_file()


def test_cosim_examples_copies_runnable_diagrams(tmp_path, monkeypatch, capsys):
    assert main(["examples", str(tmp_path / "ex")]) == 0
    assert (tmp_path / "ex" / "diagrams" / "demo.yaml").is_file()
    assert not list((tmp_path / "ex" / "fmus").rglob("*.fmu"))
    assert main(["examples", str(tmp_path / "ex")]) == 2  # not over an existing copy
    monkeypatch.chdir(tmp_path)
    assert main(["validate", "ex/diagrams/fmu/rac_afc_harmonic_motor_fmu.yaml"]) == 0


def _subparsers(parser):
    for a in parser._actions:
        if getattr(a, "choices", None) and isinstance(a.choices, dict):
            for name, sp in a.choices.items():
                yield name, sp
                for sub, ssp in _subparsers(sp):
                    yield f"{name} {sub}", ssp


def test_every_subcommand_has_a_description_and_an_example():
    for name, sp in _subparsers(build_parser(True)):
        assert sp.description, name
        assert "example" in (sp.epilog or ""), name


def test_python_dash_m_and_fast_help():
    out = subprocess.run([sys.executable, "-m", "cosim", "--help"], capture_output=True,
                         text=True, check=True).stdout
    assert "examples" in out and "report" in out
    code = ("import sys, cosim.cli; cosim.cli.build_parser(False); "
            "print(sorted(m for m in ('numpy', 'yaml', 'matplotlib', 'mcap', 'fmpy') "
            "if m in sys.modules))")
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            check=True).stdout.strip()
    assert loaded == "[]"  # `cosim --help` imports none of the heavy modules


def test_completion_script():
    pytest.importorskip("shtab")
    out = subprocess.run([sys.executable, "-m", "cosim", "completion", "bash"],
                         capture_output=True, text=True, check=True).stdout
    assert "complete" in out and "examples" in out


def test_trace_layout_matches_the_topics(tmp_path):
    trace = tmp_path / "demo.mcap"
    assert main(["run", str(ROOT / "diagrams" / "demo.yaml"), "-o", str(trace), "-q",
                 "--stop-time", "0.5"]) == 0
    out = tmp_path / "layout.json"
    assert main(["trace", "layout", str(trace), "-o", str(out)]) == 0
    layout = json.loads(out.read_text())
    paths = [p["value"] for c in layout["configById"].values() for p in c.get("paths", [])]
    assert any(p.startswith("/plant/y.") for p in paths)
    assert "3D!scene" in layout["configById"] and layout["layout"]["first"] == "3D!scene"


@pytest.mark.skipif(not REFERENCE.is_dir(), reason="no ../shared/reference/foxglove-jsonschema")
def test_embedded_foxglove_schemas_match_the_reference():
    from cosim import foxglove
    names = [n for n in dir(foxglove) if n.isupper() and isinstance(getattr(foxglove, n), dict)]
    checked = 0
    for n in names:
        schema = getattr(foxglove, n)
        title = schema.get("title", "")
        ref = REFERENCE / f"{title}.json"
        if not title.startswith("foxglove.") or not ref.is_file():
            continue
        want = json.loads(ref.read_text())
        assert set(schema.get("properties", {})) <= set(want.get("properties", {})), title
        checked += 1
    assert checked or not names
