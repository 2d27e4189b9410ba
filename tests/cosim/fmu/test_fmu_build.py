"""Building FMUs from source folders, fmpy validation, and the `cosim fmu` commands."""
from __future__ import annotations

import argparse
import zipfile

import fmpy
import pytest
from fmpy.validation import validate_fmu

from cosim.errors import ParameterError
from cosim.fmu.block import FmuBlock
from cosim.fmu.build import BuildError, ensure_built, variants
from cosim.fmu.cli import register
from cosim.testing import harness

from fmu_helpers import copy_motor


@pytest.mark.parametrize("which", ["fmu2", "fmu3"])
def test_motor_fmus_pass_fmpy_validation(motor, which):
    assert validate_fmu(str(getattr(motor, which))) == []


def test_motor_fmu_contents(motor):
    with zipfile.ZipFile(motor.fmu2) as zf:
        names = set(zf.namelist())
    assert {"modelDescription.xml", f"binaries/{fmpy.platform}/dc_motor{fmpy.sharedLibraryExtension}",
            "sources/dc_motor.c", "sources/fmi2_wrapper.c", "sources/model.h"} <= names
    assert "sources/fmi3_wrapper.c" not in names
    md = fmpy.read_model_description(str(motor.fmu2))
    assert md.coSimulation and md.modelExchange and md.fmiVersion == "2.0"
    md3 = fmpy.read_model_description(str(motor.fmu3))
    assert md3.coSimulation and md3.modelExchange and md3.fmiVersion == "3.0"


def test_motor_model_structure_declares_default_feedthrough(motor):
    md = fmpy.read_model_description(str(motor.fmu2))
    deps = {u.variable.name: sorted(v.name for v in u.dependencies) for u in md.outputs}
    assert deps == {"tau[1]": ["command[1]", "i[1]"], "tau[2]": ["command[2]", "i[2]"],
                    "current[1]": ["command[1]", "i[1]"], "current[2]": ["command[2]", "i[2]"]}


def test_variants_of_the_motor_folder(motor):
    vs = variants(motor.folder)
    assert [(v.fmi_version, v.fmu_name) for v in vs] == [("2.0", "dc_motor.fmu"),
                                                         ("3.0", "dc_motor-fmi3.fmu")]
    assert vs[1].sources == ("dc_motor.c", "fmi3_wrapper.c")


def test_fmpy_simulates_the_built_fmu(motor):
    res = fmpy.simulate_fmu(str(motor.fmu2), stop_time=0.01, output_interval=0.01,
                            start_values={"command[1]": 2.0})
    assert res["tau[1]"][-1] == pytest.approx(0.53)


def test_compile_error_is_reported(tmp_path):
    folder = copy_motor(tmp_path / "dc_motor")
    (folder / "sources" / "dc_motor.c").write_text("this is not C;\n")
    with pytest.raises(BuildError, match="compiling dc_motor .dc_motor.fmu. failed") as e:
        ensure_built(folder)
    assert "dc_motor.c" in str(e.value)
    with pytest.raises(ParameterError, match="FMU source folder 'dc_motor': compiling"):
        harness(FmuBlock, {"path": str(folder)})


def test_missing_listed_source(tmp_path):
    folder = copy_motor(tmp_path / "dc_motor")
    (folder.parent / "common" / "fmi2_wrapper.c").unlink()
    with pytest.raises(BuildError, match="listed source sources/fmi2_wrapper.c does not exist"):
        variants(folder)


def cli(argv):
    ap = argparse.ArgumentParser(prog="cosim")
    register(ap.add_subparsers(dest="command"))
    args = ap.parse_args(argv)
    return args.func(args)


def test_cli_build_and_info(tmp_path, capsys):
    folder = copy_motor(tmp_path / "dc_motor")
    assert cli(["fmu", "build", str(folder), "-o", str(tmp_path / "out"), "--fmi", "3"]) == 0
    out = capsys.readouterr().out
    assert "dc_motor-fmi3.fmu (fmpy validate: no problems)" in out
    assert (tmp_path / "out" / "dc_motor-fmi3.fmu").is_file()
    assert not (tmp_path / "out" / "dc_motor.fmu").exists()
    assert cli(["fmu", "info", str(tmp_path / "out" / "dc_motor-fmi3.fmu"), "--kind", "me"]) == 0
    out = capsys.readouterr().out
    assert "FMI 3.0, kinds cs+me (block uses me)" in out
    assert "command [2] (any) <- command, start [0, 0]" in out
    assert "omega [2] (rad/s) <- omega, start [0, 0]  (no feedthrough)" in out
    assert "tau [2] (N m) -> tau" in out and "kt = 0.265 N.m/A" in out


def test_cli_errors(tmp_path, capsys):
    assert cli(["fmu", "build", str(tmp_path)]) == 2
    assert "cosim: error: " in (e := capsys.readouterr().err) and "not an FMU source folder" in e
    assert cli(["fmu", "info", str(tmp_path / "none.fmu")]) == 2
    assert "no such file" in capsys.readouterr().err
    folder = copy_motor(tmp_path / "dc_motor")
    (folder / "sources" / "dc_motor.c").write_text("broken(\n")
    assert cli(["fmu", "build", str(folder)]) == 1
    assert capsys.readouterr().err.startswith("cosim: ")
