"""Building FMUs from FMU source folders (e.g. ``fmus/dc_motor/``).

A source folder holds one model description per FMU variant plus the C sources::

    fmus/dc_motor/
        modelDescription.xml          FMI 2.0; <SourceFiles> lists the C files -> build/dc_motor.fmu
        modelDescription.fmi3.xml     optional variant (FMI 3.0)              -> build/dc_motor-fmi3.fmu
        sources/*.c, *.h              sources/buildDescription.xml lists the FMI 3.0 C files

``build(folder)`` compiles each variant with the C compiler (``$CC``, else gcc/cc/clang; the
FMI headers are the ones fmpy ships in ``fmpy/c-code``) into ``<folder>/build/`` (not
committed), or with fmpy's CMake helper (``fmpy.build.build_platform_binary``) when no
compiler is on PATH. ``ensure_built`` rebuilds only when a source is newer than the FMU.
Each FMU is written to a temporary name and renamed, so concurrent builds do not clash.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
import zipfile
from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path

from ..errors import BuildError

BUILD_DIR = "build"


@dataclass(frozen=True)
class Variant:
    """One FMU a source folder builds: its model description and C sources."""

    xml: Path
    fmi_version: str
    model_identifier: str
    sources: tuple[str, ...]
    tag: str                      # "" for modelDescription.xml, "fmi3" for modelDescription.fmi3.xml

    @property
    def fmu_name(self) -> str:
        return f"{self.model_identifier}-{self.tag}.fmu" if self.tag else f"{self.model_identifier}.fmu"


def is_source_folder(path: Path) -> bool:
    return path.is_dir() and (path / "modelDescription.xml").is_file() and (path / "sources").is_dir()


def variants(folder: Path) -> list[Variant]:
    """The FMU variants of a source folder, ``modelDescription.xml`` first."""
    from fmpy import read_model_description
    from fmpy.model_description import read_build_description

    folder = Path(folder)
    if not is_source_folder(folder):
        raise BuildError(f"{folder} is not an FMU source folder "
                         "(needs modelDescription.xml and a sources/ folder)")
    xmls = [folder / "modelDescription.xml"]
    xmls += sorted(p for p in folder.glob("modelDescription.*.xml"))
    out = []
    for xml in xmls:
        tag = xml.name[len("modelDescription."):-len(".xml")] if xml.name != "modelDescription.xml" else ""
        try:
            md = read_model_description(str(xml), validate=False)
        except Exception as e:  # noqa: BLE001 - lxml/fmpy raise many kinds
            raise BuildError(f"{xml}: cannot read the model description: {e}") from e
        if md.fmiVersion == "2.0":
            sources = md.buildConfigurations[0].sourceFileSets[0].sourceFiles \
                if md.buildConfigurations else []
        elif md.fmiVersion.startswith("3."):
            bd = folder / "sources" / "buildDescription.xml"
            if not bd.is_file():
                raise BuildError(f"{xml}: FMI 3.0 needs sources/buildDescription.xml listing the C files")
            configs = read_build_description(str(bd))
            sources = [f for c in configs for s in c.sourceFileSets for f in s.sourceFiles]
        else:
            raise BuildError(f"{xml}: FMI {md.fmiVersion} cannot be built (2.0 and 3.0 can)")
        if not sources:
            raise BuildError(f"{xml}: no C source files listed")
        for s in sources:
            if source_file(folder, s) is None:
                raise BuildError(f"{xml}: listed source sources/{s} does not exist (nor in "
                                 f"../{SHARED_DIR}/)")
        out.append(Variant(xml, md.fmiVersion, md.modelIdentifier, tuple(sources), tag))
    return out


def pick_variant(folder: Path, fmi_version: str | None = None) -> Variant:
    """The variant for an FMI version ("2.0"/"3.0"; None: modelDescription.xml)."""
    vs = variants(folder)
    if not fmi_version:
        return vs[0]
    for v in vs:
        if v.fmi_version.split(".")[0] == fmi_version.split(".")[0]:
            return v
    have = ", ".join(sorted({v.fmi_version for v in vs}))
    raise BuildError(f"{folder} has no FMI {fmi_version} model description (it has FMI {have})")


SHARED_DIR = "common"
"""Sibling folder of FMU source folders holding sources several FMUs share (the generic
FMI wrappers): a listed source not in ``<folder>/sources`` is taken from ``../common``."""


def shipped_common() -> Path:
    """The shared FMI wrappers shipped with the package (``cosim/data/fmus/common``): used
    when an FMU source folder copied elsewhere has no ``../common`` beside it."""
    return Path(str(files("cosim") / "data" / "fmus" / SHARED_DIR))


def shared_dir(folder: Path) -> Path:
    """``../common`` of ``folder`` if present, else the wrappers shipped with the package."""
    own = folder.parent / SHARED_DIR
    return own if own.is_dir() else shipped_common()


def source_file(folder: Path, name: str) -> Path | None:
    """Where a listed source of ``folder`` is: its own sources/ first, then ../common/ (or
    the shipped wrappers when there is no ../common)."""
    for base in (folder / "sources", shared_dir(folder)):
        if (base / name).is_file():
            return base / name
    return None


def default_out_dir(folder: Path) -> Path:
    """Where a built FMU goes: ``<folder>/build`` if the source folder is writable, else a
    per-folder cache (``$XDG_CACHE_HOME/wmr-cosim/fmus/<name>-<hash>``)."""
    folder = Path(folder)
    own = folder / BUILD_DIR
    if os.access(own if own.is_dir() else folder, os.W_OK):
        return own
    key = hashlib.sha256(str(folder.resolve()).encode()).hexdigest()[:12]
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return cache / "wmr-cosim" / "fmus" / f"{folder.name}-{key}"


def _newest_source(folder: Path, variant: Variant) -> int:
    times = [variant.xml.stat().st_mtime_ns]
    times += [p.stat().st_mtime_ns for p in (folder / "sources").rglob("*") if p.is_file()]
    shared = shared_dir(folder)
    if shared.is_dir():
        times += [p.stat().st_mtime_ns for p in shared.iterdir() if p.is_file()]
    return max(times)


def ensure_built(folder: Path, fmi_version: str | None = None,
                 out_dir: Path | None = None) -> Path:
    """The built FMU of ``folder`` for ``fmi_version``, (re)built if missing or stale."""
    folder = Path(folder)
    variant = pick_variant(folder, fmi_version)
    target = Path(out_dir or default_out_dir(folder)) / variant.fmu_name
    if target.is_file() and target.stat().st_mtime_ns >= _newest_source(folder, variant):
        return target
    return build_variant(folder, variant, target.parent)


def build(folder: Path, out_dir: Path | None = None, fmi_version: str | None = None) -> list[Path]:
    """Build every variant of ``folder`` (or the one for ``fmi_version``); return the FMUs."""
    folder = Path(folder)
    out = Path(out_dir or default_out_dir(folder))
    chosen = [pick_variant(folder, fmi_version)] if fmi_version else variants(folder)
    return [build_variant(folder, v, out) for v in chosen]


def build_variant(folder: Path, variant: Variant, out_dir: Path) -> Path:
    import fmpy

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / variant.fmu_name
    with tempfile.TemporaryDirectory(prefix=".build-", dir=out_dir) as tmp:
        stage = Path(tmp) / "fmu"
        (stage / "sources").mkdir(parents=True)
        shutil.copyfile(variant.xml, stage / "modelDescription.xml")
        src, shared = folder / "sources", shared_dir(folder)
        names = set(variant.sources) | {p.name for p in src.glob("*.h")}
        if shared.is_dir():
            names |= {p.name for p in shared.glob("*.h")}
        if variant.fmi_version.startswith("3."):
            names.add("buildDescription.xml")
        for name in sorted(names):  # the source FMU is self-contained: shared files copied in
            shutil.copyfile(source_file(folder, name), stage / "sources" / name)
        is_fmi2 = variant.fmi_version == "2.0"
        platform = fmpy.platform if is_fmi2 else fmpy.platform_tuple
        binary = stage / "binaries" / platform / (variant.model_identifier + fmpy.sharedLibraryExtension)
        binary.parent.mkdir(parents=True)
        _compile(stage, variant, binary)
        part = Path(tmp) / variant.fmu_name
        _zip(stage, part)
        os.replace(part, target)
    return target


def _compiler() -> str | None:
    cc = os.environ.get("CC")
    if cc:
        return cc
    for name in ("gcc", "cc", "clang"):
        if shutil.which(name):
            return name
    return None


def _compile(stage: Path, variant: Variant, binary: Path) -> None:
    import fmpy

    cc = _compiler()
    if cc is None or sys.platform.startswith("win"):
        if not shutil.which("cmake"):
            raise BuildError("no C compiler found (set CC, or install gcc or cmake)")
        from fmpy.build import build_platform_binary
        try:
            build_platform_binary(stage)
        except Exception as e:  # noqa: BLE001
            raise BuildError(f"cmake build of {variant.xml} failed: {e}") from e
        return
    headers = Path(fmpy.__file__).parent / "c-code"
    shared = ["-dynamiclib"] if sys.platform == "darwin" else ["-shared"]
    cmd = [cc, *shared, "-fPIC", "-O2", "-std=c99", "-Wall", "-fvisibility=hidden",
           "-I", str(stage / "sources"), "-I", str(headers), "-o", str(binary)]
    cmd += [str(stage / "sources" / s) for s in variant.sources] + ["-lm"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        tail = "\n".join((proc.stderr or proc.stdout).strip().splitlines()[-20:])
        raise BuildError(f"compiling {variant.xml.parent.name} ({variant.fmu_name}) failed:\n"
                         f"$ {' '.join(cmd)}\n{tail}")


def _zip(stage: Path, target: Path) -> None:
    with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as zf:
        for p in sorted(stage.rglob("*")):
            if p.is_file():
                zf.write(p, p.relative_to(stage).as_posix())
