"""``cosim fmu build DIR`` and ``cosim fmu info FMU``; the lead wires :func:`register` in.

    cosim fmu build fmus/dc_motor            # -> fmus/dc_motor/build/dc_motor.fmu (+ -fmi3.fmu)
    cosim fmu info fmus/dc_motor/build/dc_motor.fmu
    cosim fmu info diagram.yaml [--block motor]   # the diagram's fmu blocks, unconnected inputs

Exit codes: 0 ok, 1 build failure or validation problems, 2 bad input. Errors and
validation problems go to stderr as ``cosim: error: ...`` (a located diagram problem keeps
its ``file:line:`` prefix); the FMU description goes to stdout.
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import CosimError, ParameterError
from . import limits


def _error(message: str) -> None:
    """One error line on stderr, ``cosim: error: ...`` (as the main command prints them)."""
    print(f"cosim: error: {message}", file=sys.stderr)


def register(subparsers) -> None:
    """Add the ``fmu`` command (with ``build`` and ``info``) to an argparse subparsers object."""
    p = subparsers.add_parser("fmu", help="build and inspect FMUs",
                              description="Build FMUs from FMU source folders and show FMUs "
                                          "as the fmu block sees them.")
    sub = p.add_subparsers(dest="fmu_command", metavar="{build,info,export}")
    sub.required = True
    b = sub.add_parser("build", help="build the FMUs of an FMU source folder",
                       description="Compile an FMU source folder (modelDescription*.xml + "
                                   "sources/) into .fmu files and validate them with fmpy.")
    b.add_argument("folder", help="FMU source folder, e.g. fmus/dc_motor")
    b.add_argument("-o", "--out", help="output folder (default: FOLDER/build)")
    b.add_argument("--fmi", choices=["2", "3"], help="build only this FMI version")
    b.add_argument("--no-validate", action="store_true", help="skip fmpy validation")
    b.set_defaults(func=cmd_build)
    i = sub.add_parser("info", help="show an FMU's ports, parameters and checks",
                       description="Show an FMU (or FMU source folder) as the fmu block maps it; "
                                   "given a diagram, show its fmu blocks and the inputs it "
                                   "leaves unconnected.")
    i.add_argument("fmu", help=".fmu file, FMU source folder, or diagram (.yaml)")
    i.add_argument("--block", help="with a diagram: only this fmu block")
    i.add_argument("--kind", choices=["auto", "cs", "me"], default="auto")
    i.add_argument("--fmi", choices=["auto", "2", "3"], default="auto",
                   help="variant of a source folder")
    i.set_defaults(func=cmd_info)
    e = sub.add_parser("export", help="export a diagram with inports/outports as an FMU",
                       description="Write an FMI 2.0 co-simulation FMU (Python-hosted, "
                                   "pythonfmu) whose inputs and outputs are the diagram's "
                                   "inports and outports and whose parameters are its "
                                   "numeric parameters; each doStep advances the diagram.",
                       epilog="example:\n  cosim fmu export diagrams/paper/subsystems/"
                              "rac_afc.yaml -o rac_afc.fmu",
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    e.add_argument("diagram", help="diagram YAML file with inports and outports")
    e.add_argument("-o", "--output", required=True, help="the .fmu file to write")
    e.add_argument("--force", action="store_true", help="overwrite an existing output")
    e.set_defaults(func=cmd_export)


def cmd_export(args: argparse.Namespace) -> int:
    from ..export.fmu import export_fmu
    out = export_fmu(args.diagram, args.output, args.force)
    print(f"{out}: FMI 2.0 co-simulation FMU of {args.diagram}")
    return 0


def cmd_build(args: argparse.Namespace) -> int:
    from fmpy.validation import validate_fmu

    from .build import BuildError, build, is_source_folder

    folder = Path(args.folder)
    if not is_source_folder(folder):
        _error(f"{folder} is not an FMU source folder (needs modelDescription.xml and sources/)")
        return 2
    try:
        fmus = build(folder, Path(args.out) if args.out else None,
                     f"{args.fmi}.0" if args.fmi else None)
    except BuildError as e:
        _error(str(e))
        return 1
    code = 0
    for fmu in fmus:
        problems = [] if args.no_validate else validate_fmu(str(fmu))
        print(f"built {fmu}" + ("" if args.no_validate else
                                f" (fmpy validate: {len(problems) or 'no'} problems)"))
        for prob in problems:
            print(f"cosim: {fmu}: problem: {prob}", file=sys.stderr)
            code = 1
    return code


def cmd_info(args: argparse.Namespace) -> int:
    from .block import FmuBlock

    if Path(args.fmu).suffix in (".yaml", ".yml"):
        return _diagram_info(args)
    block = FmuBlock("info", {"path": args.fmu, "kind": args.kind, "fmi_version": args.fmi})
    try:
        block.check()
    except (ParameterError, CosimError) as e:
        _error(f"{e}" + (f" (hint: {e.hint})" if getattr(e, "hint", None) else ""))
        return 2
    print(describe(block))
    return 0


def _diagram_info(args: argparse.Namespace) -> int:
    from ..api import check
    from .block import FmuBlock

    try:
        model = check(args.fmu)
    except CosimError as e:
        text = str(e)
        if ": error:" in text:      # located problems: file:line:col: error: ... (one a line)
            print(text, file=sys.stderr)
        else:
            _error(text[len("error: "):] if text.startswith("error: ") else text)
        return 2
    nodes = {n: node for n, node in model.nodes.items() if isinstance(node.block, FmuBlock)}
    if args.block:
        if args.block not in nodes:
            _error(f"{args.fmu}: no fmu block {args.block!r} (fmu blocks: "
                   f"{', '.join(nodes) or 'none'})")
            return 2
        nodes = {args.block: nodes[args.block]}
    if not nodes:
        print(f"{args.fmu}: no fmu blocks")
    for name, node in nodes.items():
        print(f"block {name!r}:")
        print(describe(node.block, unconnected(model, name)))
    return 0


def unconnected(model, block: str) -> dict[str, list[int]]:
    """Per input port of ``block``, the elements no connection of the diagram drives."""
    node = model.nodes[block]
    driven: dict[str, set[int]] = {}
    for w in model.wires:
        if w.dst == block:
            driven.setdefault(w.dst_port, set()).update(w.dst_idx)
    out = {}
    for port in node.inputs:
        size = node.in_sizes.get(port, 1)
        idle = [k for k in range(size) if k not in driven.get(port, set())]
        if idle:
            out[port] = idle
    return out


def describe(block, unconnected: dict[str, list[int]] | None = None) -> str:
    """A text summary of a checked FmuBlock: FMU facts, ports, parameters, notes; with
    ``unconnected`` (port -> element indices, from a diagram), which inputs stay unwritten."""
    from .ports import start_values, port_groups

    spec = block._spec
    md = spec.md
    kinds = [k for k, i in (("cs", md.coSimulation), ("me", md.modelExchange)) if i]
    lines = [f"{spec.path}",
             f"  model {md.modelName!r}, FMI {md.fmiVersion}, kinds {'+'.join(kinds)} "
             f"(block uses {spec.kind}), identifier {spec.model_identifier}",
             f"  platforms: {', '.join(spec.platforms) or 'none'}; continuous states "
             f"{md.numberOfContinuousStates}; event indicators {md.numberOfEventIndicators}",
             "  schema: " + (f"{len(spec.schema_problems)} problems: {spec.schema_problems[0]}"
                             if spec.schema_problems else "valid")]
    lines.append("  inputs:")
    given = {id(v): vals for v, vals in block._input_starts}
    for m in block._in_maps:
        starts = [x for v in m.variables for x in (given.get(id(v)) or start_values(v))]
        idle = (unconnected or {}).get(m.name)
        if not idle:
            where = ""
        elif len(idle) == m.size:
            where = f"  UNCONNECTED: not written, keeps start {_fmt(starts)}"
        else:
            where = f"  elements {idle} unconnected: not written"
        ranges = sorted({limits.describe(*b) for b in map(limits.bounds, m.variables) if b})
        lines.append(f"    {m.name} [{m.size}] ({_u(m.unit)}) <- {m.label}, start "
                     f"{_fmt(starts)}{f', range {ranges[0]}' if len(ranges) == 1 else ''}"
                     f"{'' if m.feedthrough else '  (no feedthrough)'}"
                     f"{'  (discrete)' if m.discrete else ''}{where}")
    lines.append("  outputs:")
    for m in block._out_maps:
        deps = ("" if m.depends is None else "  (depends on no input)" if not m.depends
                else f"  (depends on {', '.join(m.depends)})")
        lines.append(f"    {m.name} [{m.size}] ({_u(m.unit)}) -> {m.label}{deps}")
    params = [v for v in md.modelVariables if v.causality in ("parameter", "structuralParameter")]
    lines.append("  parameters (set with params.start):")
    for v in params:
        unit = v.unit or (v.declaredType.unit if v.declaredType else None)
        lines.append(f"    {v.name} = {v.start} {unit or ''}  {v.type}"
                     + (f"  {v.description}" if v.description else ""))
    notes = port_groups(spec)[1] + list(getattr(block, "_rename_notes", []))
    if notes:
        lines.append("  notes:")
        lines += [f"    {n}" for n in notes]
    return "\n".join(lines)


def _fmt(values) -> str:
    vals = [f"{float(x):g}" for x in values]
    return vals[0] if len(vals) == 1 else "[" + ", ".join(vals) + "]"


def _u(unit):
    from ..block import unit_text
    return unit_text(unit)    # any | - | m | m, m, rad (per element)
