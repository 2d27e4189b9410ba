"""Helpers shared by the FMU tests (imported as a plain module; see conftest.py)."""
from __future__ import annotations

import shutil
import zipfile
from pathlib import Path
from types import SimpleNamespace

from cosim.fmu.build import build

ROOT = Path(__file__).resolve().parents[3]
MOTOR_SRC = ROOT / "fmus" / "dc_motor"
PROBE_SRC = Path(__file__).parent / "probe"
PYFMU_SRC = Path(__file__).parent / "pyfmu"
COMMON_SRC = ROOT / "fmus" / "common"
WRAPPERS = ("model.h", "fmi2_wrapper.c", "fmi3_wrapper.c")


def copy_motor(dst: Path) -> Path:
    """The motor's source folder, and the shared sources beside it (../common)."""
    shutil.copytree(MOTOR_SRC, dst, ignore=shutil.ignore_patterns("build"))
    if not (dst.parent / "common").exists():
        shutil.copytree(COMMON_SRC, dst.parent / "common")
    return dst


VENDOR_NAMES = {"command[1]": "motorR.command", "command[2]": "motorL.command",
                "omega[1]": "motorR.omega", "omega[2]": "motorL.omega",
                "tau[1]": "motorR.tau", "tau[2]": "motorL.tau",
                "current[1]": "motorR.current", "current[2]": "motorL.current"}


def write_fmu(path: Path, files: dict[str, str | bytes]) -> Path:
    """A ZIP archive with the given entries (names used verbatim)."""
    with zipfile.ZipFile(path, "w") as zf:
        for name, data in files.items():
            zf.writestr(name, data)
    return path


def rewrite_fmu(src: Path, dst: Path, **replace: str) -> Path:
    """A copy of an FMU whose modelDescription.xml has text replaced (old=new pairs in order)."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                text = data.decode()
                for old, new in replace.values():
                    text = text.replace(old, new)
                data = text.encode()
            zout.writestr(item, data)
    return dst


def build_test_fmu(tmp: Path, src: Path, model: str) -> SimpleNamespace:
    """A test model's folder (modelDescription*.xml, <model>.c, buildDescription.xml) with
    the generic wrappers of fmus/common, built into FMI 2.0 and 3.0 FMUs under ``tmp``."""
    folder = tmp / model
    (folder / "sources").mkdir(parents=True)
    for name in ("modelDescription.xml", "modelDescription.fmi3.xml"):
        shutil.copyfile(src / name, folder / name)
    for name in (f"{model}.c", "buildDescription.xml"):
        shutil.copyfile(src / name, folder / "sources" / name)
    for name in WRAPPERS:
        shutil.copyfile(COMMON_SRC / name, folder / "sources" / name)
    fmu2, fmu3 = build(folder)
    return SimpleNamespace(folder=folder, fmu2=fmu2, fmu3=fmu3)
