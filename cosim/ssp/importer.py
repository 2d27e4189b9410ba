"""``cosim ssp import system.ssp -o diagram.yaml`` and ``cosim run system.ssp``: an SSP 1.0
package as a diagram of ``fmu`` blocks (connections and parameter values carried over)."""
from __future__ import annotations

import atexit
import re
import shutil
import tempfile
import zipfile
from pathlib import Path

import yaml

from ..errors import DiagramError, Location, Problem
from .model import SSD_NAME, System, at, from_ssd

_KIND = {"CoSimulation": "cs", "ModelExchange": "me"}


def read(path: str | Path) -> tuple[System, dict[str, bytes]]:
    """The system of an .ssp file and its components' FMU bytes; DiagramError (located)."""
    path = Path(path)
    try:
        z = zipfile.ZipFile(path)
    except FileNotFoundError:
        raise DiagramError(Problem(f"no such SSP file: {path}")) from None
    except (zipfile.BadZipFile, OSError) as exc:
        raise DiagramError(Problem(f"{path} is not an SSP package (a zip file): {exc}",
                                   Location(str(path)))) from None
    with z:
        names = set(z.namelist())
        if SSD_NAME not in names:
            raise DiagramError(Problem(f"the package has no {SSD_NAME}", Location(str(path)),
                                       hint="an SSP package holds SystemStructure.ssd at its top"))
        where = f"{path}!{SSD_NAME}"
        system = from_ssd(z.read(SSD_NAME), where)
        fmus, P = {}, []
        for comp in system.components:
            if comp.source not in names:
                P.append(Problem(f"component {comp.name!r}: FMU {comp.source!r} is not in the "
                                 "package", at(where, comp.line),
                                 hint="sources are paths inside the .ssp, e.g. resources/x.fmu"))
                continue
            fmus[comp.name] = z.read(comp.source)
        if P:
            raise DiagramError(P)
    return system, fmus


def _block_names(system: System, where: str) -> dict[str, str]:
    out, P = {}, []
    for comp in system.components:
        name = re.sub(r"\W", "_", comp.name)
        if not re.match(r"[A-Za-z_]", name):
            name = "c_" + name
        if name in out.values():
            P.append(Problem(f"component {comp.name!r}: block name {name!r} taken",
                             at(where, comp.line), hint="rename a component"))
        out[comp.name] = name
    if P:
        raise DiagramError(P)
    return out


def diagram_data(system: System, fmu_paths: dict[str, str], where: str) -> dict:
    """The diagram (plain data) of ``system``; ``fmu_paths``: component -> path as written
    in the diagram (relative to its file)."""
    names = _block_names(system, where)
    blocks = {}
    for comp in system.components:
        params: dict = {"path": fmu_paths[comp.name], "optional": True}
        if comp.implementation in _KIND:
            params["kind"] = _KIND[comp.implementation]
        if comp.parameters:
            params["start"] = {p.name: p.value for p in comp.parameters}
        blocks[names[comp.name]] = {"type": "fmu", "params": params}
    sim: dict = {}
    if system.step is not None:
        sim["step"] = system.step
    if system.stop_time is not None:
        sim["stop_time"] = system.stop_time
    if system.solver is not None:
        sim["solver"] = system.solver
    return {"name": system.name, "simulation": sim, "blocks": blocks, "connections": []}


def connections(system: System, data: dict, file: str, where: str) -> list[str]:
    """SSP's scalar connections as diagram connections between ports (whole ports where
    every element goes across in order), checked against the FMUs' variables."""
    from ..diagram import loads
    from ..elaborate import elaborate
    spec = loads(yaml.safe_dump(data, sort_keys=False), file)
    model = elaborate(spec)
    names = _block_names(system, where)
    var = {}   # (block, variable) -> (port, index, size)
    for bname, node in model.nodes.items():
        for port, variables in node.block.structure()["ports"].items():
            for i, (v, _) in enumerate(variables):
                var[(bname, v)] = (port, i, len(variables))
    groups: dict[tuple, list] = {}
    P = []
    for c in system.connections:
        ends = []
        for comp, con in ((c.start_element, c.start_connector), (c.end_element, c.end_connector)):
            b = names.get(comp)
            if b is None or (b, con) not in var:
                P.append(Problem(f"connection {comp}.{con}: " + (
                    f"no component {comp!r}" if b is None else f"{comp!r} has no input or "
                    f"output {con!r}"), at(where, c.line),
                    hint="connections join connectors of the FMUs' inputs and outputs"))
                break
            ends.append((b,) + var[(b, con)])
        if len(ends) == 2:
            (sb, sp, si, sn), (db, dp, di, dn) = ends
            groups.setdefault((sb, sp, sn, db, dp, dn), []).append((si, di))
    if P:
        raise DiagramError(P)
    out = []
    for (sb, sp, sn, db, dp, dn), pairs in groups.items():
        si = [p[0] for p in pairs]
        di = [p[1] for p in pairs]
        if si == list(range(sn)) and di == list(range(dn)):
            out.append(f"{sb}.{sp} -> {db}.{dp}")
        else:
            out.append(f"{sb}.{sp}[{','.join(map(str, si))}] -> "
                       f"{db}.{dp}[{','.join(map(str, di))}]")
    return out


def write_diagram(ssp: str | Path, out: str | Path, force: bool = False) -> Path:
    """Import ``ssp`` as ``out`` (YAML) with its FMUs in ``<out stem>_fmus/`` beside it."""
    out = Path(out)
    system, fmus = read(ssp)
    folder = out.parent / f"{out.stem}_fmus"
    targets = [out] + [folder / f"{c}.fmu" for c in fmus]
    existing = [t for t in targets if t.exists()]
    if existing and not force:
        raise DiagramError(Problem(f"{existing[0]} exists", hint="give another -o or add --force"))
    folder.mkdir(parents=True, exist_ok=True)
    paths = {}
    for comp, data in fmus.items():
        (folder / f"{comp}.fmu").write_bytes(data)
        paths[comp] = f"{folder.name}/{comp}.fmu"
    where = f"{ssp}!{SSD_NAME}"
    data = diagram_data(system, paths, where)
    out.write_text("# imported from " + Path(ssp).name + "\n"
                   + yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    data["connections"] = connections(system, data, str(out), where)
    out.write_text("# imported from " + Path(ssp).name + "\n"
                   + yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    return out


def diagram_for_run(ssp: str | Path) -> Path:
    """``cosim run system.ssp``: the package imported into a temporary folder (removed when
    the process ends); returns the diagram file there."""
    tmp = Path(tempfile.mkdtemp(prefix="cosim-ssp-"))
    atexit.register(shutil.rmtree, tmp, True)
    return write_diagram(ssp, tmp / f"{Path(ssp).stem}.yaml", force=True)
