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


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="cosim", description="Run YAML block diagrams; write MCAP traces.")
    p.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    p.add_argument("--version", action="version", version=f"wmr-cosim {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    r = sub.add_parser("run", help="run a diagram and write its MCAP trace")
    r.add_argument("diagram", help="diagram YAML file")
    r.add_argument("-o", "--output", help="trace file (default: traces/<diagram>.mcap)")
    _add_set(r)
    r.add_argument("--stop-time", type=_nonneg_float, help="override simulation.stop_time [s]")
    r.add_argument("--no-record", action="store_true", help="run without writing a trace")
    r.add_argument("-q", "--quiet", action="store_true", help="no progress bar or summary")
    r.set_defaults(func=cmd_run)

    v = sub.add_parser("validate", help="check diagrams without running them")
    v.add_argument("diagrams", nargs="+", help="diagram YAML files")
    _add_set(v)
    v.add_argument("--schedule", action="store_true",
                   help="also print the execution order and every one-step delay")
    v.set_defaults(func=cmd_validate)

    e = sub.add_parser("explain", help="print the execution order and one-step delays")
    e.add_argument("diagram")
    _add_set(e)
    e.set_defaults(func=cmd_explain)

    b = sub.add_parser("blocks", help="list block types, or describe one")
    b.add_argument("type", nargs="?", help="block type to describe")
    b.set_defaults(func=cmd_blocks)

    s = sub.add_parser("schema", help="print the JSON Schema of the diagram format")
    s.add_argument("-o", "--output", help="write to this file instead of stdout")
    s.set_defaults(func=cmd_schema)

    t = sub.add_parser("trace", help="inspect, export or recover a trace")
    tsub = t.add_subparsers(dest="trace_command", metavar="ACTION", parser_class=_Parser)
    ti = tsub.add_parser("info", help="channels, message counts, time range, metadata")
    ti.add_argument("trace")
    ti.set_defaults(func=cmd_trace_info)
    te = tsub.add_parser("export", help="export signals to CSV")
    te.add_argument("trace")
    te.add_argument("-o", "--output", help="CSV file (default: TRACE with .csv)")
    te.add_argument("--topics", nargs="+", help="only these topics")
    te.set_defaults(func=cmd_trace_export)
    tr = tsub.add_parser("recover", help="rebuild a trace cut short (killed run)")
    tr.add_argument("trace")
    tr.add_argument("-o", "--output", help="recovered file (default: TRACE.recovered.mcap)")
    tr.set_defaults(func=cmd_trace_recover)
    t.set_defaults(func=lambda a: _need(t))

    c = sub.add_parser("compare", help="largest difference per signal between two traces")
    c.add_argument("trace_a")
    c.add_argument("trace_b")
    c.add_argument("--topics", nargs="+", help="only these topics")
    c.add_argument("--tolerance", type=_nonneg_float,
                   help="exit 1 if any absolute difference exceeds this")
    c.set_defaults(func=cmd_compare)

    _register_plugins(sub)
    return p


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


def _register_plugins(sub) -> None:
    try:
        from .fmu.cli import register as register_fmu
    except ImportError:
        register_fmu = None
    if register_fmu is not None:
        register_fmu(sub)
    for ep in sorted(entry_points(group="cosim.commands"), key=lambda e: e.name):
        try:
            ep.load()(sub)
        except Exception as exc:  # a broken plugin must not break the CLI
            print(f"cosim: warning: command plugin {ep.name!r} failed to load: {exc}",
                  file=sys.stderr)


# -- commands ---------------------------------------------------------------------------
def _load_model(path: str, overrides: list[str], stop_time: float | None = None):
    from .diagram import load
    from .elaborate import elaborate
    return elaborate(load(path, _sets(overrides, stop_time)))


def _sets(overrides: list[str], stop_time: float | None) -> list[str]:
    """The ``--set`` overrides, ``--stop-time`` last."""
    sets = list(overrides)
    if stop_time is not None:
        sets.append(f"simulation.stop_time={stop_time!r}")
    return sets


def cmd_run(args) -> int:
    from .runner import run_diagram
    model = _load_model(args.diagram, args.set, args.stop_time)
    out = None if args.no_record else (args.output or str(Path("traces") /
                                                          f"{Path(args.diagram).stem}.mcap"))
    if out is not None:
        _refuse_overwriting_inputs(out, model)
    show = not args.quiet and sys.stderr.isatty()
    summary = run_diagram(model, out, progress=show, handle_signals=True,
                          argv=["cosim", *getattr(args, "argv", [])],
                          overrides=_sets(args.set, args.stop_time))
    if not args.quiet:
        for w in summary.result.warnings:
            print(f"cosim: warning: {w}", file=sys.stderr)
        print(summary.text())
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
            model = elaborate(load(path, args.set))
        except DiagramError as exc:
            bad += 1
            for p in exc.problems:
                print(p if p.where else f"cosim: {p}", file=sys.stderr)
            continue
        print(f"{path}: ok ({len(model.nodes)} blocks, {len(model.wires)} connections, "
              f"{model.n_steps} steps)")
        if args.schedule:
            from .explain import explain
            print(explain(model))
    return EXIT_BAD_INPUT if bad else EXIT_OK


def cmd_explain(args) -> int:
    from .explain import explain
    print(explain(_load_model(args.diagram, args.set)))
    return EXIT_OK


def cmd_blocks(args) -> int:
    from .describe import describe, list_blocks
    if args.type:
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
    from .recording.compare import compare, format_diffs
    diffs = compare(args.trace_a, args.trace_b, args.topics)
    print(format_diffs(diffs, args.tolerance))
    if args.tolerance is not None and any(d.max_abs > args.tolerance for d in diffs):
        return EXIT_FAILED
    return EXIT_OK


# -- entry point ------------------------------------------------------------------------
def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser()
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


def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split("\n"))


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
