"""Paths are relative to the YAML file that names them (issue 10)."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from cosim.cli import main
from cosim.diagram import load, resolve_relative
from cosim.fmu import build

ROOT = Path(__file__).resolve().parents[2]


def test_a_string_value_remembers_its_file(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "base.yaml").write_text(
        "blocks:\n  motor: {type: fmu, params: {path: ../fmus/dc_motor}}\n")
    (tmp_path / "d.yaml").write_text("extends: sub/base.yaml\nblocks:\n"
                                     "  k: {type: constant, params: {value: 1.0}}\n")
    spec = load(tmp_path / "d.yaml")
    assert resolve_relative(spec.blocks["motor"].params["path"]) == \
        tmp_path.resolve() / "sub" / "../fmus/dc_motor"
    spec = load(tmp_path / "d.yaml", ["motor.path=x.fmu"])  # --set: from the cwd
    assert resolve_relative(spec.blocks["motor"].params["path"]) == Path.cwd() / "x.fmu"
    assert resolve_relative("/abs/x.fmu") == Path("/abs/x.fmu")


def test_the_fmu_diagrams_run_from_another_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    d = ROOT / "diagrams" / "fmu" / "rac_afc_harmonic_motor_fmu_me.yaml"
    assert main(["run", str(d), "--stop-time", "0.05", "--no-record", "-q"]) == 0


def test_a_missing_fmu_names_both_paths(tmp_path, capsys):
    d = tmp_path / "d.yaml"
    d.write_text("blocks:\n  m: {type: fmu, params: {path: fmus/none}}\n")
    assert main(["validate", str(d)]) == 2
    err = capsys.readouterr().err
    assert "'fmus/none'" in err and f"resolved to {tmp_path.resolve() / 'fmus/none'}" in err


def test_a_copied_source_folder_builds_without_common(tmp_path):
    folder = tmp_path / "dc_motor"
    shutil.copytree(ROOT / "fmus" / "dc_motor", folder, ignore=shutil.ignore_patterns("build"))
    assert not (tmp_path / "common").exists()
    assert build.shared_dir(folder) == build.shipped_common()
    out = build.ensure_built(folder, "2.0")
    assert out.parent == folder / "build" and out.is_file()


@pytest.mark.skipif(hasattr(__import__("os"), "geteuid") and __import__("os").geteuid() == 0,
                    reason="root writes to read-only folders")
def test_a_read_only_source_folder_builds_into_the_cache(tmp_path, monkeypatch):
    folder = tmp_path / "dc_motor"
    shutil.copytree(ROOT / "fmus" / "dc_motor", folder, ignore=shutil.ignore_patterns("build"))
    folder.chmod(0o555)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    try:
        assert build.default_out_dir(folder).is_relative_to(tmp_path / "cache")
    finally:
        folder.chmod(0o755)


def test_the_cache_folder_when_not_writable(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setattr(build.os, "access", lambda p, mode: False)
    out = build.default_out_dir(tmp_path / "dc_motor")
    assert out.is_relative_to(tmp_path / "cache" / "wmr-cosim" / "fmus")
