"""``cosim ssp export DIAGRAM -o system.ssp`` and ``cosim ssp import system.ssp -o diagram.yaml``
(``cosim run system.ssp`` runs a package directly). Errors are the CLI's one line, exit 2."""
from __future__ import annotations


def register(sub, add) -> None:
    """Add the ``ssp`` command to the CLI's subparsers (``add``: the CLI's parser factory)."""
    p = add(sub, "ssp", "export a diagram of FMUs as SSP, or import an SSP package",
            "SSP 1.0 packages (.ssp: SystemStructure.ssd + FMUs): export a diagram whose "
            "blocks are all FMUs, or import a package as a diagram of fmu blocks.")
    s = p.add_subparsers(dest="ssp_command", metavar="ACTION")
    s.required = True
    e = add(s, "export", "write a diagram of FMU blocks as an SSP package", prog="ssp")
    e.add_argument("diagram", help="diagram YAML file")
    e.add_argument("-o", "--output", required=True, help="the .ssp file to write")
    e.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a value before exporting (as cosim run --set)")
    e.add_argument("--force", action="store_true", help="overwrite an existing output")
    e.set_defaults(func=cmd_export)
    i = add(s, "import", "write an SSP package as a diagram of fmu blocks", prog="ssp")
    i.add_argument("package", help="the .ssp file")
    i.add_argument("-o", "--output", required=True,
                   help="diagram YAML file to write (its FMUs go to <stem>_fmus/ beside it)")
    i.add_argument("--force", action="store_true", help="overwrite existing files")
    i.set_defaults(func=cmd_import)


def cmd_export(args) -> int:
    from ..diagram import load
    from ..elaborate import elaborate
    from .export import export
    system = export(elaborate(load(args.diagram, args.set)), args.output, args.force)
    print(f"{args.output}: {len(system.components)} components, "
          f"{len(system.connections)} connections")
    return 0


def cmd_import(args) -> int:
    from .importer import write_diagram
    out = write_diagram(args.package, args.output, args.force)
    print(f"{out}: imported from {args.package}")
    return 0
