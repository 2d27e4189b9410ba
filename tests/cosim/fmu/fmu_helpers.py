"""Helpers shared by the FMU tests (imported as a plain module; see conftest.py)."""
from __future__ import annotations

import shutil
import zipfile
from pathlib import Path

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
