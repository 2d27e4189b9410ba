"""The SSP 1.0 system structure (.ssd) as plain dataclasses, written and read as XML and
validated against the Modelica Association's SSP 1.0.1 schemas (vendored in ``schema/``,
BSD 2-Clause, see schema/LICENSE.txt)."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..errors import DiagramError, Location, Problem

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
NSMAP = {"ssd": SSD, "ssc": SSC, "ssv": SSV}
TYPES = ("Real", "Integer", "Boolean", "String")
"""Connector and parameter types this tool carries (SSP's Enumeration and Binary are not)."""
KINDS = ("input", "output", "parameter")
SSD_NAME = "SystemStructure.ssd"
FMU_MIME = "application/x-fmu-sharedlibrary"
ANNOTATION = "org.wmr-cosim.simulation"
"""Annotation type holding what SSP 1.0 has no element for: the step and the solver."""
SCHEMA_DIR = Path(__file__).parent / "schema"


@dataclass
class Connector:
    name: str            # FMU variable name, e.g. tau[1]
    kind: str            # input | output | parameter
    type: str            # one of TYPES


@dataclass
class Parameter:
    name: str
    type: str
    value: float | int | bool | str


@dataclass
class Component:
    name: str
    source: str          # resources/<name>.fmu inside the package
    implementation: str = "CoSimulation"   # or ModelExchange
    connectors: list[Connector] = field(default_factory=list)
    parameters: list[Parameter] = field(default_factory=list)
    line: int = 0


@dataclass
class Connection:
    start_element: str
    start_connector: str
    end_element: str
    end_connector: str
    line: int = 0


@dataclass
class System:
    name: str
    components: list[Component] = field(default_factory=list)
    connections: list[Connection] = field(default_factory=list)
    stop_time: float | None = None
    step: float | None = None
    solver: str | None = None


def at(where: str, line: int | None) -> Location:
    """A position in the .ssd (lxml knows lines, not columns: column 1)."""
    return Location(where, line or 0, 1 if line else 0)


def _q(ns: str, tag: str) -> str:
    return f"{{{NSMAP[ns]}}}{tag}"


def _text(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    return repr(v) if isinstance(v, float) else str(v)


def to_ssd(system: System) -> bytes:
    """The .ssd document (UTF-8 XML) of ``system``."""
    from lxml import etree
    E = etree.Element
    root = E(_q("ssd", "SystemStructureDescription"), nsmap=NSMAP, version="1.0",
             name=system.name)
    sysel = etree.SubElement(root, _q("ssd", "System"), name=system.name)
    elements = etree.SubElement(sysel, _q("ssd", "Elements"))
    for c in system.components:
        comp = etree.SubElement(elements, _q("ssd", "Component"), name=c.name, type=FMU_MIME,
                                source=c.source, implementation=c.implementation)
        if c.connectors:
            cons = etree.SubElement(comp, _q("ssd", "Connectors"))
            for k in c.connectors:
                con = etree.SubElement(cons, _q("ssd", "Connector"), name=k.name, kind=k.kind)
                etree.SubElement(con, _q("ssc", k.type))
        if c.parameters:
            binds = etree.SubElement(comp, _q("ssd", "ParameterBindings"))
            bind = etree.SubElement(binds, _q("ssd", "ParameterBinding"))
            values = etree.SubElement(bind, _q("ssd", "ParameterValues"))
            pset = etree.SubElement(values, _q("ssv", "ParameterSet"), version="1.0",
                                    name=c.name)
            params = etree.SubElement(pset, _q("ssv", "Parameters"))
            for p in c.parameters:
                pe = etree.SubElement(params, _q("ssv", "Parameter"), name=p.name)
                etree.SubElement(pe, _q("ssv", p.type), value=_text(p.value))
    if system.connections:
        conns = etree.SubElement(sysel, _q("ssd", "Connections"))
        for k in system.connections:
            etree.SubElement(conns, _q("ssd", "Connection"), startElement=k.start_element,
                             startConnector=k.start_connector, endElement=k.end_element,
                             endConnector=k.end_connector)
    if system.step is not None or system.solver is not None:
        ann = etree.SubElement(etree.SubElement(root, _q("ssd", "Annotations")),
                               _q("ssc", "Annotation"), type=ANNOTATION)
        sim = etree.SubElement(ann, "simulation")
        if system.step is not None:
            sim.set("step", repr(system.step))
        if system.solver is not None:
            sim.set("solver", system.solver)
    if system.stop_time is not None:
        # DefaultExperiment comes before Annotations in the schema's sequence
        exp = E(_q("ssd", "DefaultExperiment"), startTime="0.0",
                stopTime=repr(float(system.stop_time)))
        ann = root.find(_q("ssd", "Annotations"))
        if ann is not None:
            ann.addprevious(exp)
        else:
            root.append(exp)
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


_SCHEMA = None


def schema():
    """The SSP 1.0 .ssd schema with its parameter-value schema (inline ParameterSets are
    checked too), loaded once from the vendored files: never from the network."""
    global _SCHEMA
    if _SCHEMA is None:
        from lxml import etree
        wrapper = (
            '<xs:schema xmlns:xs="http://www.w3.org/2001/XMLSchema">'
            f'<xs:import namespace="{SSD}" schemaLocation="'
            f'{(SCHEMA_DIR / "SystemStructureDescription.xsd").as_uri()}"/>'
            f'<xs:import namespace="{SSV}" schemaLocation="'
            f'{(SCHEMA_DIR / "SystemStructureParameterValues.xsd").as_uri()}"/>'
            '</xs:schema>')
        parser = etree.XMLParser(no_network=True)
        _SCHEMA = etree.XMLSchema(etree.fromstring(wrapper.encode(), parser))
    return _SCHEMA


def validate(data: bytes, where: str) -> list[Problem]:
    """Schema problems of a .ssd document, each at its line (empty: valid)."""
    from lxml import etree
    try:
        doc = etree.fromstring(data, etree.XMLParser(no_network=True, resolve_entities=False))
    except etree.XMLSyntaxError as exc:
        return [Problem(f"malformed XML: {exc.msg}", Location(where, exc.lineno or 0,
                                                             exc.offset or 0),
                        hint="the .ssd must be well-formed XML")]
    s = schema()
    if s.validate(doc):
        return []
    return [Problem(f"not valid SSP 1.0: {e.message}", at(where, e.line),
                    hint="checked against the SSP 1.0.1 XML schema") for e in s.error_log]


def from_ssd(data: bytes, where: str) -> System:
    """The system of a .ssd document; DiagramError (located) if it is malformed, not valid
    SSP 1.0, or uses what this tool does not carry (a nested system, a connector type other
    than Real, Integer, Boolean, String)."""
    problems = validate(data, where)
    if problems:
        raise DiagramError(problems[0])
    from lxml import etree
    root = etree.fromstring(data, etree.XMLParser(no_network=True, resolve_entities=False))
    P: list[Problem] = []
    sysel = root.find(_q("ssd", "System"))
    out = System(root.get("name") or sysel.get("name"))
    for el in sysel.findall(f"{_q('ssd', 'Elements')}/*"):
        here = at(where, el.sourceline)
        if el.tag != _q("ssd", "Component"):
            P.append(Problem(f"element {etree.QName(el).localname} {el.get('name')!r} is not "
                             "supported (only FMU components)", here,
                             hint="flatten nested systems in the exporting tool"))
            continue
        if (el.get("type") or FMU_MIME) != FMU_MIME:
            P.append(Problem(f"component {el.get('name')!r}: type {el.get('type')!r} is not an "
                             "FMU", here, hint=f"only {FMU_MIME} components are supported"))
            continue
        comp = Component(el.get("name"), el.get("source"),
                         el.get("implementation") or "any", line=el.sourceline)
        for con in el.findall(f"{_q('ssd', 'Connectors')}/{_q('ssd', 'Connector')}"):
            types = [etree.QName(t).localname for t in con if etree.QName(t).namespace == SSC]
            if len(types) != 1 or types[0] not in TYPES:
                P.append(Problem(f"component {comp.name!r}: connector {con.get('name')!r} has "
                                 f"type {types[0] if types else 'none'!r}",
                                 at(where, con.sourceline),
                                 hint=f"connector types: {', '.join(TYPES)}"))
                continue
            comp.connectors.append(Connector(con.get("name"), con.get("kind"), types[0]))
        for bind in el.findall(f"{_q('ssd', 'ParameterBindings')}/{_q('ssd', 'ParameterBinding')}"):
            if bind.get("source"):
                P.append(Problem(f"component {comp.name!r}: parameter binding from a file "
                                 f"({bind.get('source')!r}) is not supported",
                                 at(where, bind.sourceline),
                                 hint="give the values inline (ssd:ParameterValues)"))
                continue
            for p in bind.iter(_q("ssv", "Parameter")):
                typed = [t for t in p if etree.QName(t).namespace == SSV]
                kind = etree.QName(typed[0]).localname if typed else None
                if kind not in TYPES:
                    P.append(Problem(f"component {comp.name!r}: parameter {p.get('name')!r} of "
                                     f"type {kind!r}", at(where, p.sourceline),
                                     hint=f"parameter types: {', '.join(TYPES)}"))
                    continue
                comp.parameters.append(Parameter(p.get("name"), kind,
                                                 _value(kind, typed[0].get("value"))))
        out.components.append(comp)
    for c in sysel.findall(f"{_q('ssd', 'Connections')}/{_q('ssd', 'Connection')}"):
        out.connections.append(Connection(c.get("startElement"), c.get("startConnector"),
                                          c.get("endElement"), c.get("endConnector"),
                                          c.sourceline))
    exp = root.find(_q("ssd", "DefaultExperiment"))
    if exp is not None and exp.get("stopTime") is not None:
        out.stop_time = float(exp.get("stopTime"))
    for ann in root.iter(_q("ssc", "Annotation")):
        if ann.get("type") == ANNOTATION and len(ann):
            sim = ann[0]
            out.step = float(sim.get("step")) if sim.get("step") else None
            out.solver = sim.get("solver")
    if P:
        raise DiagramError(P)
    return out


def _value(kind: str, text: str | None):
    if kind == "Real":
        return float(text)
    if kind == "Integer":
        return int(text)
    if kind == "Boolean":
        return text in ("true", "1")
    return text or ""
