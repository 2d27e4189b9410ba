"""``cosim draw DIAGRAM -o FILE``: registered through the ``cosim.commands`` entry points."""
from __future__ import annotations

import sys

EXIT_OK, EXIT_BAD_INPUT = 0, 2


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "draw", help="draw a diagram as a picture (.svg, .png, .html)",
        description="Draw a diagram: blocks with their ports, connections with signal sizes "
                    "and element selections, sample-time colours, algebraic loops, one-step "
                    "delays and FMU blocks. A diagram that fails validation is still drawn, "
                    "its problems in red and listed (exit 2). Layout: Graphviz dot when "
                    "installed, else grandalf.")
    p.add_argument("diagram", help="diagram YAML file")
    p.add_argument("-o", "--output", required=True,
                   help="picture file; the extension picks the format: .svg, .png or .html")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a value, as for cosim run")
    p.add_argument("--layout", choices=("auto", "grandalf", "dot"), default="auto",
                   help="layout engine (default auto: dot when installed, else grandalf)")
    p.add_argument("--no-modules", action="store_true",
                   help="refuse diagrams that load Python modules (modules:)")
    p.set_defaults(func=cmd_draw)


def cmd_draw(args) -> int:
    from . import draw
    scene = draw(args.diagram, args.output, overrides=args.set, engine=args.layout,
                 no_modules=args.no_modules)
    for line in scene.problems:
        print(line, file=sys.stderr)
    n = len(scene.problems)
    print(f"wrote {args.output} ({len(scene.blocks)} blocks, {len(scene.edges)} connections"
          + (f"; {n} problem(s) marked in red)" if n else ")"))
    return EXIT_BAD_INPUT if n else EXIT_OK
