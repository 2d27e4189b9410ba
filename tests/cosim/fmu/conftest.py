"""Fixtures: FMUs built once per session into tmp dirs (gcc), and a ZIP helper for faulty ones.

- ``motor``: a copy of fmus/dc_motor built into <tmp>/dc_motor/build (FMI 2.0 and 3.0);
- ``probe``: tests/cosim/fmu/probe (a small test model with events, Integer/Boolean ports and
  requested failures) built with the generic wrappers of fmus/common;
- ``ball``: tests/cosim/fmu/ball (a bouncing ball: state events in model exchange), alike;
- ``vendor``: the motor C code under other variable names (motorR.tau, ...), FMI 2.0;
- ``pyfmu``: FMUs of a second exporter, pythonfmu, from tests/cosim/fmu/pyfmu/*.py (skipped
  with the reason where pythonfmu is missing or its FMUs cannot run here).
"""
from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path
from types import SimpleNamespace

import pytest

from cosim.fmu.block import FmuBlock
from cosim.fmu.build import build
from cosim.testing import harness
from fmu_helpers import (COMMON_SRC, MOTOR_SRC, PROBE_SRC, PYFMU_SRC, VENDOR_NAMES,
                         build_test_fmu, copy_motor)

MISSING_DEP = "wmr_cosim_missing_dep"


@pytest.fixture(scope="session")
def motor(tmp_path_factory) -> SimpleNamespace:
    folder = copy_motor(tmp_path_factory.mktemp("motor") / "dc_motor")
    fmu2, fmu3 = build(folder)
    return SimpleNamespace(folder=folder, fmu2=fmu2, fmu3=fmu3)


@pytest.fixture(scope="session")
def probe(tmp_path_factory) -> SimpleNamespace:
    return build_test_fmu(tmp_path_factory.mktemp("probe"), PROBE_SRC, "probe")


@pytest.fixture(scope="session")
def ball(tmp_path_factory) -> SimpleNamespace:
    """tests/cosim/fmu/ball: a bouncing ball with a state event (model exchange tests)."""
    return build_test_fmu(tmp_path_factory.mktemp("ball"), PROBE_SRC.parent / "ball", "ball")


@pytest.fixture(scope="session")
def vendor(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("vendor") / "vendor_motor"
    (folder / "sources").mkdir(parents=True)
    xml = (MOTOR_SRC / "modelDescription.xml").read_text()
    for old, new in VENDOR_NAMES.items():
        xml = xml.replace(f'name="{old}"', f'name="{new}"')
    xml = xml.replace('modelIdentifier="dc_motor"', 'modelIdentifier="vendor_motor"')
    (folder / "modelDescription.xml").write_text(xml)
    for p in [*(MOTOR_SRC / "sources").glob("*.[ch]"), *COMMON_SRC.glob("*.[ch]")]:
        shutil.copyfile(p, folder / "sources" / p.name)
    (fmu,) = build(folder)
    return fmu


@pytest.fixture
def make():
    """make(path, inputs=None, **params) -> an initialized FmuBlock; terminated after the test."""
    made = []

    def _make(path, inputs=None, name="blk", step=1e-3, **params):
        b = harness(FmuBlock, {"path": str(path), **params}, inputs=inputs, step=step, name=name)
        made.append(b)
        return b

    yield _make
    for b in made:
        b.terminate()


@pytest.fixture(scope="session")
def pyfmu(tmp_path_factory) -> SimpleNamespace:
    """vec0, boom, needs_dep, single_set (.fmu paths), built with pythonfmu at test time;
    needs_dep is boom whose copy inside the FMU imports a module that does not exist."""
    pytest.importorskip("pythonfmu", reason="pythonfmu is not installed (pip install -e .[test])")
    out = tmp_path_factory.mktemp("pyfmu")
    # needs_dep: boom under another name, then made to import a module that is missing
    src = out / "src"
    src.mkdir()
    for script in PYFMU_SRC.glob("*.py"):
        shutil.copyfile(script, src / script.name)
    (src / "needs_dep.py").write_text((PYFMU_SRC / "boom.py").read_text()
                                      .replace("class boom(", "class needs_dep("))
    fmus = {}
    for script in sorted(src.glob("*.py")):
        proc = subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f", str(script),
                               "-d", str(out)], capture_output=True, text=True, timeout=300)
        fmu = out / f"{script.stem}.fmu"
        if proc.returncode != 0 or not fmu.is_file():
            pytest.skip(f"pythonfmu cannot build {script.name} here: "
                        f"{(proc.stderr or proc.stdout).strip()[-300:]}")
        fmus[script.stem] = fmu
    _add_import(fmus["needs_dep"], "resources/needs_dep.py", f"import {MISSING_DEP}\n")
    smoke = subprocess.run([sys.executable, "-c", "import fmpy, sys; "
                            "fmpy.simulate_fmu(sys.argv[1], stop_time=0.1, step_size=0.1)",
                            str(fmus["vec0"])], capture_output=True, text=True, timeout=300)
    if smoke.returncode != 0:
        pytest.skip("pythonfmu's FMUs do not run on this platform (its exporter binary must "
                    f"find libpython): {(smoke.stderr or str(smoke.returncode)).strip()[-300:]}")
    return SimpleNamespace(**fmus)


def _add_import(fmu: Path, entry: str, line: str) -> None:
    """Prepend ``line`` to the archive entry ``entry`` (rewrites the FMU in place)."""
    part = fmu.with_suffix(".part")
    with zipfile.ZipFile(fmu) as zin, zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            zout.writestr(item, (line.encode() + data) if item.filename == entry else data)
    part.replace(fmu)


@pytest.fixture(scope="session")
def gear(tmp_path_factory) -> SimpleNamespace:
    """tests/cosim/fmu/gear: Enumeration, Int8 and UInt8 inputs, min/max on inputs and k."""
    return build_test_fmu(tmp_path_factory.mktemp("gear"), PROBE_SRC.parent / "gear", "gear")
