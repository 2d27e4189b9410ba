"""Reading and checking an FMU before the run: archive, model description, binary, kind.

``inspect_fmu(path, kind, fmi_version)`` returns an :class:`FmuSpec` or raises one
ParameterError naming the FMU and the problem. Checks, in order: the file exists; it is a
ZIP archive; no entry would land outside the extraction folder (zip-slip, refused before
anything is extracted); ``modelDescription.xml`` exists and parses (fmpy's
``read_model_description``; schema problems alone are kept as warnings); FMI 2.0 or 3.0;
the requested version and kind (cs|me) exist; a binary for this platform is present.
"""
from __future__ import annotations

import difflib
import os
import zipfile
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from typing import Any

from ..errors import ParameterError

KINDS = ("auto", "cs", "me")


@dataclass
class FmuSpec:
    """What is known of an FMU file before it is extracted."""

    path: Path
    md: Any                       # fmpy ModelDescription
    kind: str                     # "cs" | "me"
    fmi3: bool
    model_identifier: str
    platforms: list[str]
    schema_problems: list[str] = field(default_factory=list)
    port_notes: dict[str, dict] = field(default_factory=dict)

    @property
    def label(self) -> str:
        return f"FMU '{self.path.name}'"

    @property
    def interface(self):
        return self.md.coSimulation if self.kind == "cs" else self.md.modelExchange

    def variable(self, name: str):
        for v in self.md.modelVariables:
            if v.name == name:
                return v
        return None


def _fail(path: Path, message: str, param: str = "path", hint: str | None = None):
    raise ParameterError(f"FMU '{path.name}': {message}", param, hint=hint)


def unsafe_entry(name: str) -> bool:
    """True if a ZIP entry name could escape the folder it is extracted into."""
    if not name or "\\" in name or name.startswith("/") or ":" in name:
        return True
    parts = PurePosixPath(name).parts
    return ".." in parts or os.path.isabs(name)


def check_archive(path: Path) -> list[str]:
    """Entry names of an FMU archive; ParameterError if it is not one or is unsafe."""
    if not path.exists():
        _fail(path, f"no such file: {path}",
              hint="a relative path is taken from the current directory, then the project root")
    if not path.is_file():
        _fail(path, f"{path} is a folder but not an FMU source folder "
              "(needs modelDescription.xml and sources/)")
    if not zipfile.is_zipfile(path):
        _fail(path, "is not an FMU: not a ZIP archive",
              hint="an FMU is a .zip file holding modelDescription.xml and binaries/")
    try:
        with zipfile.ZipFile(path) as zf:
            names = zf.namelist()
    except (zipfile.BadZipFile, OSError) as e:
        _fail(path, f"is not an FMU: cannot read the ZIP archive ({e})")
    for name in names:
        if unsafe_entry(name):
            _fail(path, f"refused: archive entry {name!r} would be extracted outside the "
                  "extraction folder (zip-slip); nothing was extracted",
                  hint="rebuild the FMU with relative, forward-slash entry names")
    if "modelDescription.xml" not in names:
        _fail(path, "is not an FMU: the archive has no modelDescription.xml")
    return names


def read_description(path: Path) -> tuple[Any, list[str]]:
    """The parsed model description and its schema problems (empty if valid)."""
    from fmpy import read_model_description
    from fmpy.model_description import ValidationError

    try:
        return read_model_description(str(path), validate=True), []
    except ValidationError as e:
        problems = list(e.problems)
    except Exception as e:  # noqa: BLE001 - lxml and fmpy raise plain Exceptions
        _fail(path, f"modelDescription.xml does not parse (fmpy.read_model_description: {e})")
    try:
        return read_model_description(str(path), validate=False), problems
    except Exception as e:  # noqa: BLE001
        _fail(path, "modelDescription.xml does not parse (fmpy.read_model_description: "
              f"{e}; schema: {'; '.join(problems[:3])})")


def inspect_fmu(path: Path, kind: str = "auto", fmi_version: str = "auto") -> FmuSpec:
    import fmpy

    path = Path(path)
    names = check_archive(path)
    md, problems = read_description(path)
    version = md.fmiVersion or "?"
    if version == "1.0" or not (version == "2.0" or version.startswith("3.")):
        _fail(path, f"FMI {version} is not supported (FMI 2.0 and 3.0 are)", "fmi_version")
    fmi3 = version.startswith("3.")
    if fmi_version not in ("auto", "", None) and fmi_version.split(".")[0] != version.split(".")[0]:
        _fail(path, f"is an FMI {version} FMU, but fmi_version={fmi_version} was requested",
              "fmi_version", hint="remove fmi_version or point path at an FMI "
              f"{fmi_version} FMU")
    available = [k for k, iface in (("cs", md.coSimulation), ("me", md.modelExchange)) if iface]
    if not available:
        se = getattr(md, "scheduledExecution", None) is not None
        _fail(path, "offers only Scheduled Execution, which is not supported (co-simulation "
              "and model exchange are)" if se else
              "offers neither co-simulation nor model exchange", "kind")
    clocks = [v.name for v in md.modelVariables if v.type == "Clock"]
    if clocks:
        _fail(path, f"has clocks ({', '.join(clocks[:3])}{', ...' if len(clocks) > 3 else ''}),"
              " which are not supported (no clocked variables, no co-simulation event mode)",
              "path")
    if kind in ("auto", "", None):
        kind = available[0]
    elif kind not in available:
        full = {"cs": "co-simulation", "me": "model exchange"}
        _fail(path, f"has no {full[kind]} interface (kind={kind}); it offers "
              + " and ".join(full[k] for k in available), "kind",
              hint=f"use kind: {available[0]}")
    iface = md.coSimulation if kind == "cs" else md.modelExchange
    ident = iface.modelIdentifier
    platform = fmpy.platform_tuple if fmi3 else fmpy.platform
    platforms = sorted({n.split("/")[1] for n in names
                        if n.startswith("binaries/") and n.count("/") >= 2 and n.split("/")[2]})
    binary = f"binaries/{platform}/{ident}{fmpy.sharedLibraryExtension}"
    if binary not in names:
        have = ", ".join(platforms) or "none"
        src = any(n.startswith("sources/") for n in names)
        hint = (f"the FMU ships C sources: compile them with `fmpy compile {path.name}`"
                if src else f"ask the vendor for a binary for {platform}")
        _fail(path, f"has no binary for this platform ({binary} missing; binaries for: {have})",
              hint=hint)
    return FmuSpec(path, md, kind, fmi3, ident, platforms, problems, read_port_notes(path))


TOOL = "wmr-cosim"


def read_port_notes(path: Path) -> dict[str, dict]:
    """This tool's annotation in the model description: per FMU (base) name, the element
    names of a vector port and whether an input may stay unconnected::

        <VendorAnnotations><Tool name="wmr-cosim"><Ports>          (FMI 2.0; FMI 3.0:
          <Port name="omega" elements="right left" optional="true"/>  Annotations/Annotation
        </Ports></Tool></VendorAnnotations>                          type="wmr-cosim")
    """
    import xml.etree.ElementTree as ET

    try:
        with zipfile.ZipFile(path) as zf:
            root = ET.fromstring(zf.read("modelDescription.xml"))
    except (ET.ParseError, KeyError, zipfile.BadZipFile):
        return {}
    notes = {}
    for tool in [*root.findall(f"VendorAnnotations/Tool[@name='{TOOL}']"),
                 *root.findall(f"Annotations/Annotation[@type='{TOOL}']")]:
        for port in tool.findall("Ports/Port"):
            name = port.get("name")
            if name:
                notes[name] = {"elements": tuple((port.get("elements") or "").split()),
                               "optional": port.get("optional") in ("true", "1")}
    return notes


def did_you_mean(name: str, candidates) -> str | None:
    """'did you mean 'kt'?' for a near miss (difflib, case-insensitive), else None."""
    by_lower: dict[str, str] = {}
    for c in candidates:
        by_lower.setdefault(str(c).lower(), str(c))
    close = [by_lower[c] for c in
             difflib.get_close_matches(name.lower(), list(by_lower), n=3, cutoff=0.6)]
    if not close:
        return None
    return "did you mean " + " or ".join(repr(c) for c in close) + "?"
