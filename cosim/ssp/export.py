"""``cosim ssp export DIAGRAM -o system.ssp``: a diagram whose blocks are all FMUs as an
SSP 1.0 package (SystemStructure.ssd + resources/<block>.fmu)."""
from __future__ import annotations

import io
import zipfile
from pathlib import Path

from ..errors import DiagramError, Problem
from .model import SSD_NAME, Component, Connection, Connector, Parameter, System, to_ssd, validate

ZIP_DATE = (1980, 1, 1, 0, 0, 0)
"""Every member's timestamp: the same diagram gives the same package, byte for byte."""
_SSP_TYPE = {"Real": "Real", "Float64": "Real", "Float32": "Real", "Integer": "Integer",
             "Int32": "Integer", "Boolean": "Boolean", "String": "String"}


def system_of(model) -> tuple[System, dict[str, Path]]:
    """The SSP system of a checked model, and the FMU file of each component; DiagramError
    naming the blocks that are no FMUs."""
    others = [n for n in model.nodes.values() if n.type_name != "fmu"]
    if others:
        names = ", ".join(f"{n.name} ({n.type_name})" for n in others)
        raise DiagramError(Problem(f"cannot export as SSP: {len(others)} block"
                                   f"{'s are' if len(others) > 1 else ' is'} not an FMU: "
                                   f"{names}", others[0].where, block=others[0].name,
                                   hint="SSP holds FMUs only: replace them by fmu blocks, or "
                                        "export the diagram as one FMU (cosim fmu export)"))
    sim = model.spec.simulation
    system = System(model.spec.name, stop_time=sim.stop_time, step=sim.step, solver=sim.solver)
    files, ports = {}, {}
    for node in model.nodes.values():
        st = node.block.structure()
        if st["arrays"]:
            raise DiagramError(Problem(f"cannot export as SSP: ports {', '.join(st['arrays'])} "
                                       "are FMI 3.0 arrays", node.where, block=node.name,
                                       hint="SSP 1.0 connects scalar variables"))
        ports[node.name] = st["ports"]
        comp = Component(node.name, f"resources/{node.name}.fmu",
                         "CoSimulation" if st["kind"] == "cs" else "ModelExchange")
        inputs = set(st["inputs"])
        for port, variables in st["ports"].items():
            kind = "input" if port in inputs else "output"
            comp.connectors += [Connector(v, kind, _type(t, node)) for v, t in variables]
        comp.connectors += [Connector(v, "parameter", _type(t, node)) for v, t in st["parameters"]]
        comp.parameters = [Parameter(v, _type(t, node), val) for v, t, val in st["starts"]]
        system.components.append(comp)
        files[node.name] = Path(st["file"])
    for w in model.wires:
        src, dst = ports[w.src][w.src_port], ports[w.dst][w.dst_port]
        for i, j in zip(w.src_idx, w.dst_idx):
            system.connections.append(Connection(w.src, src[i][0], w.dst, dst[j][0]))
    return system, files


def _type(t: str, node) -> str:
    if t not in _SSP_TYPE:
        raise DiagramError(Problem(f"cannot export as SSP: FMU variable type {t!r}", node.where,
                                   block=node.name, hint="SSP 1.0 carries Real, Integer, "
                                                         "Boolean and String"))
    return _SSP_TYPE[t]


def package(system: System, files: dict[str, Path]) -> bytes:
    """The .ssp zip: SystemStructure.ssd first, then resources/<component>.fmu."""
    ssd = to_ssd(system)
    problems = validate(ssd, SSD_NAME)
    if problems:   # what this module writes must be valid SSP: a bug if not
        raise AssertionError(f"exported .ssd is not valid SSP 1.0: {problems[0]}")
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr(zipfile.ZipInfo(SSD_NAME, ZIP_DATE), ssd, zipfile.ZIP_DEFLATED)
        for comp in system.components:
            z.writestr(zipfile.ZipInfo(comp.source, ZIP_DATE), files[comp.name].read_bytes(),
                       zipfile.ZIP_DEFLATED)
    return buf.getvalue()


def export(model, out: str | Path, force: bool = False) -> System:
    """Write ``model`` as an SSP package to ``out`` (refused if it exists, unless ``force``)."""
    out = Path(out)
    if out.exists() and not force:
        raise DiagramError(Problem(f"{out} exists", hint="give another -o or add --force"))
    system, files = system_of(model)
    data = package(system, files)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(data)
    return system
