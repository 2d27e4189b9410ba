"""The ``cosim`` command line. A thin layer: parse arguments, call the engine, turn errors
into one line each and an exit code (0 ok, 1 the run failed, 2 bad input).

Sub-commands of other packages (e.g. ``cosim report``, ``cosim plan``) register through the
``cosim.commands`` entry-point group: each entry point loads to ``register(subparsers)``.
"""
from __future__ import annotations

import argparse
import os
import sys
from importlib.metadata import entry_points
from pathlib import Path

from . import __version__
from .errors import CosimError, DiagramError, InputError, Problem, RunError

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors and exit code 2."""

    def error(self, message: str):  # noqa: D401
        self.exit(EXIT_BAD_INPUT, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


_FMT = argparse.RawDescriptionHelpFormatter

# Commands of other packages (``cosim.commands`` entry points) are loaded only when used or
# when the whole parser is needed (completion); ``cosim --help`` lists them with the one-line
# help of this table and of the ``cosim.command_help`` entry points (a package's mapping
# ``{command: {"help": ..., "example": ...}}``, in a module that is cheap to import).
PLUGIN_HELP = {
    "fmu": "build and inspect FMUs",
    "draw": "draw a diagram as a picture (.svg, .png, .html)",
    "sweep": "run a parameter sweep / Monte Carlo study (docs/sweeps.md)",
}
# One example per command, shown at the end of its --help.
EXAMPLES = {
    "run": "cosim run diagrams/demo.yaml -o traces/demo.mcap --set parameters.kp=60",
    "validate": "cosim validate diagrams/*.yaml --schedule",
    "explain": "cosim explain diagrams/demo.yaml",
    "ssp": "cosim ssp export diagrams/fmu/robot_all_fmu.yaml -o robot.ssp",
    "ssp export": "cosim ssp export diagrams/fmu/robot_all_fmu.yaml -o robot.ssp",
    "ssp import": "cosim ssp import robot.ssp -o robot.yaml  # then: cosim run robot.ssp",
    "blocks": "cosim blocks transfer_fn",
    "schema": "cosim schema -o diagram.schema.json",
    "examples": "cosim examples my-study && cosim run my-study/diagrams/demo.yaml",
    "trace": "cosim trace info traces/demo.mcap",
    "trace info": "cosim trace info traces/demo.mcap",
    "trace export": "cosim trace export traces/demo.mcap -o demo.csv --topics /plant/y",
    "trace recover": "cosim trace recover traces/killed.mcap",
    "trace layout": "cosim trace layout traces/roundabout_rac_afc_kf.mcap -o layout.json",
    "compare": "cosim compare a.mcap ref.csv --map motor.tau[0]=tau[1] --rtol 1e-6",
    "linearize": "cosim linearize diagrams/demo.yaml --at 2 --inputs plant.u --outputs plant.y",
    "completion": "cosim completion bash > ~/.local/share/bash-completion/completions/cosim",
    "fmu": "cosim fmu build fmus/dc_motor",
    "fmu build": "cosim fmu build fmus/dc_motor -o out/",
    "fmu info": "cosim fmu info fmus/dc_motor",
    "draw": "cosim draw diagrams/demo.yaml -o demo.svg",
}


def _add(sub, name: str, help: str, description: str | None = None, prog: str = ""):
    """A sub-command with its one-line help, a description and an example."""
    key = f"{prog} {name}".strip()
    return sub.add_parser(name, help=help, description=description or _sentence(help),
                          epilog=f"example:\n  {EXAMPLES[key]}" if key in EXAMPLES else None,
                          formatter_class=_FMT)


def _sentence(text: str) -> str:
    return text[:1].upper() + text[1:] + ("" if text.endswith(".") else ".")


def build_parser(plugins: str | bool = True) -> argparse.ArgumentParser:
    """The whole parser. ``plugins``: True loads every plugin command, a name loads that one
    only (the others appear as stubs listed in ``cosim --help``), False loads none."""
    p = _Parser(prog="cosim", formatter_class=_FMT,
                description="Run YAML block diagrams (Python blocks and FMUs) with a fixed-step "
                            "master; write MCAP traces for Foxglove.",
                epilog="examples:\n  cosim run diagrams/demo.yaml -o traces/demo.mcap\n"
                       "  cosim examples my-study      # editable copies of the diagrams\n"
                       "exit codes: 0 ok, 1 the run failed, 2 bad input, 130 Ctrl-C, "
                       "143 SIGTERM\n`cosim COMMAND --help` describes each command.")
    p.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    p.add_argument("--version", action="version", version=f"wmr-cosim {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    r = _add(sub, "run", "run a diagram and write its MCAP trace",
             "Run a diagram and write its MCAP trace. Ctrl-C or SIGTERM stop the run at the "
             "next step boundary; the trace is finished (exit 130 or 143).")
    r.add_argument("diagram", help="diagram YAML file")
    r.add_argument("-o", "--output", help="trace file (default: traces/<diagram>.mcap)")
    _add_set(r)
    r.add_argument("--stop-time", type=_nonneg_float, help="override simulation.stop_time [s]")
    r.add_argument("--no-record", action="store_true", help="run without writing a trace")
    r.add_argument("-q", "--quiet", action="store_true", help="no progress bar or summary")
    _add_checkpoint(r)
    _add_no_modules(r)
    r.add_argument("--isolate-fmus", action="store_true",
                   help="run every fmu block (isolate: auto) in its own process")
    r.add_argument("--accelerated", action="store_true",
                   help="compile the diagram (simulation.mode: accelerated; needs numba)")
    _add_live(r)
    r.set_defaults(func=cmd_run)

    v = _add(sub, "validate", "check diagrams without running them",
             "Check diagrams without running them: one line per problem, exit 2 if any. "
             "Python modules a diagram loads (modules:) are listed.")
    v.add_argument("diagrams", nargs="+", help="diagram YAML files")
    _add_set(v)
    v.add_argument("--schedule", action="store_true",
                   help="also print the execution order and every one-step delay")
    _add_no_modules(v)
    v.set_defaults(func=cmd_validate)

    e = _add(sub, "explain", "print the execution order and one-step delays")
    e.add_argument("diagram", help="diagram YAML file")
    _add_set(e)
    _add_no_modules(e)
    e.set_defaults(func=cmd_explain)

    b = _add(sub, "blocks", "list block types, or describe one",
             "List the block types (built in, from packages), or describe one: ports, "
             "parameters, units.")
    b.add_argument("type", nargs="?", help="block type to describe")
    b.add_argument("--markdown", action="store_true",
                   help="print TYPE's port table as Markdown (as the docs embed it)")
    b.set_defaults(func=cmd_blocks)

    s = _add(sub, "schema", "print the JSON Schema of the diagram format",
             "Print the JSON Schema of the diagram format (for editors' YAML support).")
    s.add_argument("-o", "--output", help="write to this file instead of stdout")
    s.set_defaults(func=cmd_schema)

    x = _add(sub, "examples", "copy the example diagrams and FMU sources into a folder",
             "Copy the shipped example diagrams (diagrams/) and FMU sources (fmus/) into "
             "FOLDER, to run and edit them. Relative paths inside them keep working.")
    x.add_argument("folder", nargs="?", default="cosim-examples",
                   help="destination folder (default: cosim-examples)")
    x.add_argument("--force", action="store_true", help="overwrite files already there")
    x.set_defaults(func=cmd_examples)

    t = _add(sub, "trace", "inspect, export, recover a trace or write its Foxglove layout")
    tsub = t.add_subparsers(dest="trace_command", metavar="ACTION", parser_class=_Parser)
    ti = _add(tsub, "info", "channels, message counts, time range, metadata", prog="trace")
    ti.add_argument("trace", help="MCAP trace")
    ti.set_defaults(func=cmd_trace_info)
    te = _add(tsub, "export", "export signals to CSV", prog="trace")
    te.add_argument("trace", help="MCAP trace")
    te.add_argument("-o", "--output", help="CSV file (default: TRACE with .csv)")
    te.add_argument("--topics", nargs="+", help="only these topics")
    te.set_defaults(func=cmd_trace_export)
    tr = _add(tsub, "recover", "rebuild a trace cut short (killed run)", prog="trace")
    tr.add_argument("trace", help="MCAP trace")
    tr.add_argument("-o", "--output", help="recovered file (default: TRACE.recovered.mcap)")
    tr.set_defaults(func=cmd_trace_recover)
    tl = _add(tsub, "layout", "write a Foxglove layout matching a trace's topics",
              "Write a Foxglove layout (JSON) for a trace: a 3D panel with the map, plan and "
              "poses it holds, plots of its signals and the log. Import it in Foxglove with "
              "Layouts > Import from file (docs/foxglove.md).", prog="trace")
    tl.add_argument("trace", help="MCAP trace")
    tl.add_argument("-o", "--output", help="layout file (default: TRACE with .layout.json)")
    tl.set_defaults(func=cmd_trace_layout)
    t.set_defaults(func=lambda a: _need(t))

    c = _add(sub, "compare", "compare a trace with another trace or a reference CSV",
             "Compare a trace with another trace (largest difference per signal) or with a "
             "reference CSV such as `fmpy simulate` writes (a tube per signal, "
             "docs/compare.md): exit 0 if all pass, 1 if any fails.")
    c.add_argument("trace_a", help="MCAP trace")
    c.add_argument("trace_b", help="MCAP trace, or a reference .csv (first column time)")
    c.add_argument("--topics", nargs="+", help="two traces: only these topics")
    c.add_argument("--tolerance", type=_nonneg_float,
                   help="two traces: exit 1 if any absolute difference exceeds this")
    c.add_argument("--map", action="append", default=[], metavar="SIGNAL=COLUMN",
                   help="CSV: compare recorded SIGNAL (plant.pose.x, motor.tau[0]) with COLUMN")
    c.add_argument("--rtol", type=_nonneg_float, default=1e-3,
                   help="CSV: tube half height relative to the reference's range (1e-3)")
    c.add_argument("--atol", type=_nonneg_float, default=1e-9,
                   help="CSV: tube half height added in the signal's unit (1e-9)")
    c.add_argument("--time-tol", type=_nonneg_float, default=0.0,
                   help="CSV: tube half width in time [s] (0)")
    c.add_argument("--report", help="CSV: report file (default: TRACE.compare.csv)")
    c.add_argument("--plot", help="CSV: PNG of the worst signal (default: TRACE.compare.png)")
    c.set_defaults(func=cmd_compare)

    li = _add(sub, "linearize", "linear model (A, B, C, D) of a diagram at a time",
              "Run a diagram to time T, then compute A, B, C, D by central finite differences "
              "on the continuous states, the chosen input ports (perturbed where they enter "
              "their block) and output ports; discrete outputs are held "
              "(docs/linearisation.md). Prints eigenvalues and DC gains.")
    li.add_argument("diagram", help="diagram YAML file")
    li.add_argument("--at", type=_nonneg_float, required=True, help="time T [s]")
    li.add_argument("--inputs", nargs="+", default=[], metavar="BLOCK.PORT",
                    help="input ports (u)")
    li.add_argument("--outputs", nargs="+", default=[], metavar="BLOCK.PORT",
                    help="output ports (y)")
    li.add_argument("-o", "--output", help="write A, B, C, D and the names to this .npz")
    li.add_argument("--rel-step", type=float,
                    help="perturbation relative to |v| (the default is printed with the result)")
    li.add_argument("--abs-step", type=float,
                    help="smallest perturbation (the default is printed with the result)")
    _add_set(li)
    _add_no_modules(li)
    li.set_defaults(func=cmd_linearize)

    k = _add(sub, "completion", "print a shell completion script (bash, zsh, tcsh)",
             "Print a shell completion script for cosim, generated from this parser (shtab).")
    k.add_argument("shell", choices=("bash", "zsh", "tcsh"), help="the shell")
    k.set_defaults(func=cmd_completion)

    from .ssp.cli import register as register_ssp
    register_ssp(sub, _add)

    _register_plugins(sub, plugins)
    _polish(p, type(sub))
    return p


def _add_live(p) -> None:
    from .live.options import DEFAULT, LIVE_RATE, parse_address

    def address(text: str):
        try:
            return parse_address(text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
    p.add_argument("--live", nargs="?", const=parse_address(DEFAULT), type=address,
                   metavar="HOST:PORT",
                   help=f"serve the run over the Foxglove WebSocket protocol while it runs "
                        f"(default {DEFAULT}; localhost unless a host is given); without "
                        f"--realtime at most {LIVE_RATE:g} messages per second per channel "
                        f"are sent, the trace keeps every one (docs/foxglove.md)")
    p.add_argument("--realtime", nargs="?", const=1.0, type=_positive_float, metavar="FACTOR",
                   help="pace the run to wall time, FACTOR x real time (default 1); with "
                        "--live every recorded step is sent")


def _positive_float(text: str) -> float:
    v = _nonneg_float(text)
    if v == 0:
        raise argparse.ArgumentTypeError("must be > 0")
    return v


def _add_no_modules(p) -> None:
    p.add_argument("--no-modules", action="store_true",
                   help="refuse diagrams that load Python modules (modules:); for untrusted "
                        "diagrams")


def _polish(parser, subparsers_type, prog: str = "") -> None:
    """Every sub-command of plugins too: a description and an example in its --help."""
    for action in parser._actions:
        if not isinstance(action, subparsers_type):
            continue
        helps = {a.dest: a.help for a in action._choices_actions}
        for name, sp in action.choices.items():
            key = f"{prog} {name}".strip()
            if not sp.description and helps.get(name):
                sp.description = _sentence(helps[name])
            if not sp.epilog and key in EXAMPLES:
                sp.epilog = f"example:\n  {EXAMPLES[key]}"
                sp.formatter_class = _FMT
            _polish(sp, subparsers_type, key)


def _add_set(p) -> None:
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a value: rac.kp=3, simulation.step=1e-4, parameters.robot.m=40")


def _nonneg_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not 0 <= v < float("inf"):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return v


def _need(parser) -> int:
    parser.print_help(sys.stderr)
    return EXIT_BAD_INPUT


def _plugin_texts() -> None:
    """Add the plugin packages' one-line help and examples (``cosim.command_help``)."""
    for ep in sorted(entry_points(group="cosim.command_help"), key=lambda e: e.name):
        try:
            texts = ep.load()
            for name, text in texts.items():
                PLUGIN_HELP.setdefault(name, text["help"])
                if "example" in text:
                    EXAMPLES.setdefault(name, text["example"])
        except Exception as exc:  # a broken plugin must not break the CLI
            print(f"cosim: warning: command help {ep.name!r} failed to load: {exc}",
                  file=sys.stderr)


def _plugin_points() -> dict[str, object]:
    points = {"fmu": None}  # the engine's own (cosim.fmu.cli)
    for ep in sorted(entry_points(group="cosim.commands"), key=lambda e: e.name):
        points.setdefault(ep.name, ep)
    return points


def _register_plugins(sub, which: str | bool = True) -> None:
    _plugin_texts()
    for name, ep in _plugin_points().items():
        if which is not True and which != name:  # not needed now: a stub in the listing
            stub = sub.add_parser(name, help=PLUGIN_HELP.get(name, f"(from {ep and ep.value})"),
                                  add_help=False)
            stub.set_defaults(func=lambda a, s=stub: _need(s))
            continue
        try:
            if ep is None:
                from .fmu.cli import register
            else:
                register = ep.load()
            register(sub)
        except Exception as exc:  # a broken plugin must not break the CLI
            print(f"cosim: warning: command plugin {name!r} failed to load: {exc}",
                  file=sys.stderr)


# -- commands ---------------------------------------------------------------------------
def _load_model(path: str, overrides: list[str], stop_time: float | None = None,
                no_modules: bool = False):
    from .diagram import load
    from .elaborate import elaborate
    if str(path).endswith(".ssp"):   # an SSP package: imported into a temporary folder
        from .ssp.importer import diagram_for_run
        path = str(diagram_for_run(path))
    spec = load(path, _sets(overrides, stop_time))
    spec.allow_modules = not no_modules
    return elaborate(spec)


def _sets(overrides: list[str], stop_time: float | None) -> list[str]:
    """The ``--set`` overrides, ``--stop-time`` last."""
    sets = list(overrides)
    if stop_time is not None:
        sets.append(f"simulation.stop_time={stop_time!r}")
    return sets


def _add_checkpoint(p) -> None:
    p.add_argument("--checkpoint-every", type=_positive_float, metavar="SECONDS",
                   help="write a checkpoint every SECONDS of simulated time into "
                        "<trace>.checkpoints/ (docs/checkpoints.md)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--resume", metavar="CHECKPOINT",
                   help="continue the run that wrote CHECKPOINT (same diagram and --set); "
                        "the trace starts at the checkpoint")
    g.add_argument("--from", dest="start_from", metavar="CHECKPOINT",
                   help="start a new run (other --set allowed) from CHECKPOINT's state")


def _checkpointing(args, out: str | None):
    every, start = args.checkpoint_every, args.resume or args.start_from
    if not every and not start:
        return None
    from .checkpoint import Checkpointing
    folder = str(Path(out).with_suffix(".checkpoints")) if out else "checkpoints"
    return Checkpointing(every or 0.0, folder, start, resume=bool(args.resume))


def cmd_run(args) -> int:
    from .runner import run_diagram
    if args.isolate_fmus:   # the same as the diagram's simulation.fmu_isolation: process
        args.set = [*args.set, "simulation.fmu_isolation=process"]
    if args.accelerated:
        args.set = [*args.set, "simulation.mode=accelerated"]
    model = _load_model(args.diagram, args.set, args.stop_time, args.no_modules)
    out = None if args.no_record else (args.output or str(Path("traces") /
                                                          f"{Path(args.diagram).stem}.mcap"))
    if out is not None:
        _refuse_overwriting_inputs(out, model)
    show = not args.quiet and sys.stderr.isatty()
    summary = run_diagram(model, out, progress=show, handle_signals=True,
                          argv=["cosim", *getattr(args, "argv", [])],
                          overrides=_sets(args.set, args.stop_time), live=args.live,
                          realtime=args.realtime, checkpoint=_checkpointing(args, out))
    if not args.quiet:
        for w in summary.result.warnings:
            print(f"cosim: warning: {w}", file=sys.stderr)
        print(summary.text())
    if summary.stop_signal:  # issue 10: 130 on Ctrl-C, 143 on SIGTERM (trace finished)
        return 128 + int(summary.stop_signal)
    return EXIT_OK if summary.result.completed else EXIT_FAILED


def _refuse_overwriting_inputs(out: str, model) -> None:
    """``-o`` must not name the diagram, a file it extends, or a file a block reads (an FMU,
    a map): a run never overwrites its own input."""
    target = Path(out)
    if not target.exists():
        return
    spec = model.spec
    inputs = [Path(f) for f in spec.texts]
    folders = {Path(f).parent for f in spec.texts}
    for bs in spec.blocks.values():
        for value in bs.params.values():
            if isinstance(value, str) and value:
                inputs += [Path(value)] + [d / value for d in folders]
    real = target.resolve()
    for f in inputs:
        try:
            same = f.exists() and (os.path.samefile(f, target) or
                                   f.is_dir() and f.resolve() in real.parents)
        except OSError:
            same = False
        if same:
            raise DiagramError(Problem(f"-o {out} is an input of this run ({f}); it would be "
                                       "overwritten", hint="write the trace to another file, "
                                       "e.g. traces/<name>.mcap"))


def cmd_validate(args) -> int:
    from .diagram import load
    from .elaborate import elaborate
    bad = 0
    for path in args.diagrams:
        try:
            spec = load(path, args.set)
            spec.allow_modules = not args.no_modules
            model = elaborate(spec)
        except DiagramError as exc:
            bad += 1
            for p in exc.problems:
                print(p if p.where else f"cosim: {p}", file=sys.stderr)
            continue
        print(f"{path}: ok ({len(model.nodes)} blocks, {len(model.wires)} connections, "
              f"{model.n_steps} steps)")
        for ref in spec.modules:  # code a diagram loads is always shown
            types = sorted(t for t, m in spec.module_types.items() if m == ref.text)
            print(f"  module {ref.text} ({ref.path or 'import'}): {', '.join(types)}")
        if args.schedule:
            from .explain import explain
            print(explain(model))
    return EXIT_BAD_INPUT if bad else EXIT_OK


def cmd_explain(args) -> int:
    from .explain import explain
    print(explain(_load_model(args.diagram, args.set, no_modules=args.no_modules)))
    return EXIT_OK


def cmd_blocks(args) -> int:
    from .describe import describe, list_blocks, port_table
    if args.type and args.markdown:
        print(port_table(args.type))
    elif args.type:
        print(describe(args.type))
    else:
        print(list_blocks())
    return EXIT_OK


def cmd_schema(args) -> int:
    import json
    from .schema import diagram_schema
    text = json.dumps(diagram_schema(), indent=2)
    if args.output:
        Path(args.output).write_text(text + "\n", encoding="utf-8")
    else:
        print(text)
    return EXIT_OK


def cmd_examples(args) -> int:
    """Copy the shipped diagrams and FMU sources (package data) into a folder."""
    import shutil
    from importlib.resources import as_file, files
    dest = Path(args.folder)
    data = files("cosim") / "data"
    skip = shutil.ignore_patterns("build", "__pycache__", "*.pyc", "*.fmu")
    copied = []
    for name in ("diagrams", "fmus"):
        target = dest / name
        if target.exists() and any(target.iterdir()) and not args.force:
            raise InputError(f"{target} exists and is not empty (use --force to overwrite)")
        with as_file(data / name) as src:
            shutil.copytree(src, target, ignore=skip, dirs_exist_ok=True)
        copied.append(sum(1 for f in target.rglob("*") if f.is_file()))
    with as_file(data / "diagram.schema.json") as src:
        shutil.copyfile(src, dest / "diagram.schema.json")
    print(f"wrote {dest}/: diagrams/ ({copied[0]} files), fmus/ ({copied[1]} files), "
          f"diagram.schema.json\ntry: cosim run {dest / 'diagrams' / 'demo.yaml'}")
    return EXIT_OK


def cmd_trace_layout(args) -> int:
    import json
    from .recording.layout import layout_for_trace
    out = args.output or str(Path(args.trace).with_suffix("")) + ".layout.json"
    layout = layout_for_trace(args.trace)
    Path(out).write_text(json.dumps(layout, indent=2) + "\n", encoding="utf-8")
    print(f"wrote {out} ({len(layout['configById'])} panels); import it in Foxglove: "
          "Layouts > Import from file")
    return EXIT_OK


def cmd_completion(args) -> int:
    try:
        import shtab
    except ImportError:
        raise InputError("shell completion needs shtab: pip install shtab") from None
    print(shtab.complete(build_parser(True), shell=args.shell))
    return EXIT_OK


def cmd_trace_info(args) -> int:
    from .recording.tools import format_info, info
    print(format_info(info(args.trace)))
    return EXIT_OK


def cmd_trace_export(args) -> int:
    from .recording.tools import export_csv
    out = args.output or str(Path(args.trace).with_suffix(".csv"))
    n = export_csv(args.trace, out, topics=args.topics)
    print(f"wrote {out} ({n['rows']} rows, {n['columns']} columns)")
    return EXIT_OK


def cmd_trace_recover(args) -> int:
    from .recording.recover import recover
    out = args.output or str(Path(args.trace).with_suffix("")) + ".recovered.mcap"
    counts = recover(args.trace, out)
    print(f"wrote {out}: " + ", ".join(f"{k} {v}" for k, v in counts.items()))
    return EXIT_OK


def cmd_compare(args) -> int:
    if args.trace_b.lower().endswith(".csv"):
        return _compare_csv(args)
    if args.map:
        raise InputError("--map pairs a trace's signals with a reference CSV's columns; "
                         f"{args.trace_b} is not a .csv file")
    from .recording.compare import compare, format_diffs
    diffs = compare(args.trace_a, args.trace_b, args.topics)
    print(format_diffs(diffs, args.tolerance))
    if args.tolerance is not None and any(d.max_abs > args.tolerance for d in diffs):
        return EXIT_FAILED
    return EXIT_OK


def cmd_linearize(args) -> int:
    from .linearize import linearize
    steps = {k: v for k, v in (("rel_step", args.rel_step), ("abs_step", args.abs_step))
             if v is not None}
    model = _load_model(args.diagram, args.set, no_modules=args.no_modules)
    lin = linearize(model, args.at, args.inputs, args.outputs, **steps)
    print(lin.text())
    if args.output:
        lin.save(args.output)
        print(f"wrote {args.output} (A, B, C, D, t, states, inputs, outputs)")
    return EXIT_OK


def _compare_csv(args) -> int:
    from .recording import compare_csv as cc
    if args.topics or args.tolerance is not None:
        raise InputError("--topics and --tolerance compare two traces; against a CSV use "
                         "--map, --rtol, --atol, --time-tol")
    verdicts, curves = cc.compare_csv(args.trace_a, args.trace_b, args.map, args.rtol,
                                      args.atol, args.time_tol)
    report, plot = cc.default_outputs(args.trace_a)
    report, plot = Path(args.report or report), Path(args.plot or plot)
    print(cc.format_verdicts(verdicts))
    cc.write_report(verdicts, report)
    worst = cc.worst(verdicts)
    try:
        cc.plot_worst(worst, curves[worst.signal], plot)
        print(f"wrote {report} and {plot} ({worst.signal})")
    except ImportError as exc:
        print(f"wrote {report}; no plot: {_missing_extra(exc) or exc}", file=sys.stderr)
    return EXIT_OK if all(v.passed for v in verdicts) else EXIT_FAILED


# -- entry point ------------------------------------------------------------------------
def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser(_plugins_needed(argv))
    args = parser.parse_args(argv)
    args.argv = list(argv)   # the command line, for the trace's metadata
    if not getattr(args, "func", None):
        parser.print_help(sys.stderr)
        return EXIT_BAD_INPUT
    try:
        return int(args.func(args) or 0)
    except DiagramError as exc:
        for p in exc.problems:
            print(p if p.where else f"cosim: {p}", file=sys.stderr)
        if args.debug:
            raise
        return EXIT_BAD_INPUT
    except InputError as exc:
        if args.debug:
            raise
        print(f"cosim: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except RunError as exc:
        if args.debug:
            raise
        print(f"cosim: run failed: {_one_line(exc)}", file=sys.stderr)
        return EXIT_FAILED
    except CosimError as exc:
        if args.debug:
            raise
        print(f"cosim: error: {_one_line(exc)}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("cosim: interrupted", file=sys.stderr)
        return 130
    except ImportError as exc:  # issue 10: an optional extra not installed -> one line
        extra = _missing_extra(exc)
        if extra is None or args.debug:
            raise
        print(f"cosim: error: {extra}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except OSError as exc:
        if args.debug:
            raise
        what = f"{exc.filename}: {exc.strerror}" if exc.filename and exc.strerror else exc
        print(f"cosim: error: {what}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # noqa: BLE001 - last resort: still one line
        if args.debug:
            raise
        print(f"cosim: internal error: {type(exc).__name__}: {_one_line(exc)} "
              f"(run with --debug for the traceback)", file=sys.stderr)
        return EXIT_FAILED


# -- issue 10: optional extras, lazy plugins ----------------------------------------------
EXTRAS = {"matplotlib": "report", "dask": "dask", "distributed": "dask", "PIL": "report",
          "control": "control", "foxglove": "live"}
"""Top-level module -> the extra of wmr-cosim that installs it."""


def _missing_extra(exc: ImportError) -> str | None:
    """'this needs matplotlib: pip install 'wmr-cosim[report]'' for a missing extra's module."""
    name = (getattr(exc, "name", None) or "").partition(".")[0]
    extra = EXTRAS.get(name)
    if extra is None:
        return None
    return (f"this command needs {name}, from the optional extra [{extra}]: "
            f"pip install 'wmr-cosim[{extra}]'")


def _plugins_needed(argv: list[str]) -> str | bool:
    """Which plugin commands to load: the one named on the command line; all of them for
    ``completion``; none (stubs) otherwise, which keeps ``cosim --help`` fast."""
    first = next((a for a in argv if not a.startswith("-")), None)
    if first == "completion":
        return True
    return first if first in _plugin_points() else False


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split("\n"))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
