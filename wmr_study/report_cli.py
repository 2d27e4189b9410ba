"""``cosim report``: run the paper's cases (or read their traces) and write the report.

    cosim report                         # every case, 64 s each, the AFC step study, Table 3
                                         # sweeps, the error decomposition, the check sweeps,
                                         # numbers.md
    cosim report --studies none          # the cases and the step study only
    cosim report --cases quick           # a subset, 10 s each (a minute on 2 cores)
    cosim report --cases rac_none,afc_none --stop-time 20 -o reports/two
    cosim report --from-traces reports/paper    # re-read traces/*.mcap, no runs

Registered through the ``cosim.commands`` entry point (``register(subparsers)``). Exit
codes: 0 report written (diverged cases are results, reported as such), 1 some case failed
to run, 2 bad input (unknown case, unwritable folder, missing traces).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from cosim import InputError

from .cases import select


def register(subparsers) -> None:
    p = subparsers.add_parser("report", help="run the paper's controller comparison, write "
                                             "a Markdown report with figures")
    p.add_argument("--cases", default="all", metavar="all|quick|NAMES",
                   help="all (default, with the AFC step study), quick (a subset, 10 s), or "
                        "comma-separated case names like rac_none,afc_harmonic")
    p.add_argument("-o", "--output", default="reports/paper", metavar="DIR",
                   help="report folder: report.md, PNG figures, traces/ (default reports/paper)")
    p.add_argument("--stop-time", type=_positive_float, metavar="S",
                   help="override every case's stop time [s]")
    p.add_argument("--jobs", type=_positive_int, default=2, metavar="N",
                   help="worker processes (default 2)")
    p.add_argument("--roundabout", action="append", default=[], metavar="TRACE",
                   help="a roundabout run's trace: adds its Figure 15 and tracking errors")
    p.add_argument("--studies", default="auto", metavar="auto|none|LIST",
                   help="extra studies: table3 (KF xi, Monte Carlo sweeps), decomposition "
                        "(error sources of RAC-AFC-KF), checks (the amplitude, AFC floor and "
                        "measured-AFC sweeps), numbers (docs/study.md include); auto = all "
                        "with --cases all and fresh runs, none otherwise")
    p.add_argument("--from-traces", metavar="DIR",
                   help="read the cases' traces from DIR (or DIR/traces) instead of running")
    p.set_defaults(func=cmd_report)


def _positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of seconds, got {text!r}") from None
    if not v > 0 or v == float("inf"):
        raise argparse.ArgumentTypeError(f"must be > 0, got {text!r}")
    return v


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {text!r}")
    return v


def _writable(folder: Path) -> None:
    try:
        (folder / "traces").mkdir(parents=True, exist_ok=True)
        probe = folder / ".cosim-report-write-test"
        probe.write_bytes(b"")
        probe.unlink()
    except OSError as exc:
        raise InputError(f"cannot write the report folder {folder}: "
                         f"{exc.strerror or exc}") from None


def cmd_report(args) -> int:
    from .report import write_report
    from .runner import case_jobs, run_jobs
    sel = select(args.cases, args.stop_time)
    out = Path(args.output)
    _writable(out)
    studies = _studies(args.studies, args.cases, bool(args.from_traces))   # before any run
    for trace in args.roundabout:  # before hours of runs, not after
        if not Path(trace).is_file():
            raise InputError(f"--roundabout {trace}: no such trace file (run the roundabout "
                             f"diagram first: cosim run diagrams/roundabout_rac_afc_kf.yaml)")
    if args.from_traces:
        results, steps, note = _from_traces(Path(args.from_traces), sel, args.cases)
    else:
        done = run_jobs(case_jobs(sel.cases, out / "traces", sel.stop_time), args.jobs,
                        progress=_progress)
        results = {c.name: done[c.name] for c in sel.cases}
        steps = None
        if sel.step_study:
            from .step_study import spec, step_study
            print("  step study sweep (afc_step) ...", file=sys.stderr, flush=True)
            steps = step_study(out / "sweeps", args.jobs, spec(args.stop_time))
        note = ""
    rounds = [_roundabout(Path(t), out) for t in args.roundabout]
    extra = _run_studies(studies, out, args.jobs, results)
    path = write_report(out, results, steps, source=note, roundabout=rounds, extra=extra)
    failed = [r for r in results.values() if r.status == "failed"]
    for r in failed:
        print(f"cosim report: {r.name}: {r.status_text()}", file=sys.stderr)
    n_steps = sum(len(p) for p in steps.series.values()) if steps else 0
    print(f"wrote {path} ({len(results)} cases" +
          (f", {n_steps} step-study runs" if n_steps else "") + ")")
    return 1 if failed else 0


STUDIES = ("table3", "decomposition", "checks", "numbers")


def _studies(spec: str, cases: str, from_traces: bool) -> tuple[str, ...]:
    spec = (spec or "auto").strip()
    if spec == "auto":
        return STUDIES if (cases or "all").strip() == "all" and not from_traces else ()
    if spec == "none":
        return ()
    names = tuple(n.strip() for n in spec.split(",") if n.strip())
    bad = [n for n in names if n not in STUDIES]
    if bad:
        raise InputError(f"--studies: unknown study {bad[0]!r}; choose from auto, none, "
                         + ", ".join(STUDIES))
    return names


def _run_studies(studies, out: Path, jobs: int, results) -> dict[str, list[str]]:
    """The extra sections by name (each runs its own sweeps or runs)."""
    extra: dict[str, list[str]] = {}
    if "checks" in studies:
        from .checks import checks
        print("  check sweeps (rac_amplitude, afc_floor, afc_measured) ...", file=sys.stderr,
              flush=True)
        extra.update(checks(out / "sweeps", jobs, results.get("rac_none")))
    if "table3" in studies:
        from .table3 import table3
        print("  table 3 sweeps (kf_xi, kf_xi_noise) ...", file=sys.stderr, flush=True)
        extra["table3"] = table3(out / "sweeps", jobs)
    if "decomposition" in studies:
        from .decomposition import decompose, decomposition_lines
        print("  error decomposition runs ...", file=sys.stderr, flush=True)
        extra["decomposition"] = decomposition_lines(decompose(workers=jobs))
    if "numbers" in studies:
        extra["numbers"] = []
    return extra


def _roundabout(trace: Path, out: Path) -> tuple[str, str, dict]:
    """Figure 15 of a roundabout run's trace, drawn into the report folder."""
    from .figure15 import figure15
    png = out / f"fig15_{trace.stem}.png"
    return trace.stem, png.name, figure15(trace, png)


def _progress(r) -> None:
    print(f"  {r.name}: {r.status_text()} ({r.wall_time:.1f} s)", file=sys.stderr, flush=True)


def _from_traces(folder: Path, sel, spec: str):
    from .results import find_trace, result_from_trace
    if not folder.is_dir():
        raise InputError(f"--from-traces {folder}: no such folder")
    results, missing = {}, []
    for c in sel.cases:
        p = find_trace(folder, c.name)
        if p is None:
            missing.append(c.name)
        else:
            results[c.name] = result_from_trace(p, c)
    explicit = spec.strip() not in ("all", "quick")
    if (missing and explicit) or not results:
        raise InputError(f"--from-traces {folder}: no trace for "
                         + ", ".join(missing[:5]) + (" ..." if len(missing) > 5 else "")
                         + f" (expected {folder}/traces/<case>.mcap)")
    steps = None
    if sel.step_study:
        from .step_study import from_table
        steps = from_table(folder / "sweeps")
    note = f"Read from the traces in `{folder}`."
    if missing:
        note += " No trace for: " + ", ".join(f"`{m}`" for m in missing) + "."
    return results, steps, note
