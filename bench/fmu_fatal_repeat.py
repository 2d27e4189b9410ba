"""Repeated runs of a diagram whose FMU returns Fatal: crashes and resident memory.

The probe FMU (tests/cosim/fmu/probe, C; built into a temp folder) is told to return fmi2Fatal
from fmi2DoStep at t = 0.05 s (``--exporter pythonfmu``: the pythonfmu FMU of
tests/cosim/fmu/pyfmu/boom.py, whose do_step raises). A child process runs the diagram N times
with ``cosim.run`` (each run: load, check, initialize, step until the Fatal, the one-line
error, a finished trace) and reports after each run its outcome and resident memory; a
child that dies (a crash) is counted and replaced for the remaining runs. Prints a
Markdown table; ``--write-docs`` puts it into docs/fmu.md between the bench markers.

    .venv/bin/python bench/fmu_fatal_repeat.py [--runs 100] [--exporter c|pythonfmu] [--write-docs]
"""
from __future__ import annotations

import argparse
import json
import platform
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs" / "fmu.md"
MARK = "<!-- bench/fmu_fatal_repeat.py -->"

CHILD = r"""
import json, sys, cosim
from cosim.errors import RunError
diagram, trace, first, last = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
def rss_kib():
    with open("/proc/self/status") as f:
        return next(int(l.split()[1]) for l in f if l.startswith("VmRSS:"))
for k in range(first, last + 1):
    try:
        cosim.run(diagram, trace)
        outcome = "completed"
    except RunError as e:
        outcome = str(e)
    print(json.dumps({"run": k, "outcome": outcome, "rss_kib": rss_kib()}), flush=True)
"""


def build_fmu(exporter: str, tmp: Path) -> tuple[Path, str]:
    """The FMU and the params that make it fail."""
    if exporter == "pythonfmu":
        subprocess.run([sys.executable, "-m", "pythonfmu", "build", "-f",
                        str(ROOT / "tests/cosim/fmu/pyfmu/boom.py"), "-d", str(tmp)], check=True,
                       capture_output=True)
        return tmp / "boom.fmu", "optional: true"
    from cosim.fmu.build import build

    folder = tmp / "probe"
    (folder / "sources").mkdir(parents=True)
    probe, common = ROOT / "tests/cosim/fmu/probe", ROOT / "fmus/common"
    for name in ("modelDescription.xml", "modelDescription.fmi3.xml"):
        shutil.copyfile(probe / name, folder / name)
    for name in ("probe.c", "buildDescription.xml"):
        shutil.copyfile(probe / name, folder / "sources" / name)
    for name in ("model.h", "fmi2_wrapper.c", "fmi3_wrapper.c"):
        shutil.copyfile(common / name, folder / "sources" / name)
    return build(folder, fmi_version="2.0")[0], \
        "optional: true, start: {fail_at: 0.05, fail_status: 4}"


def measure(runs: int, exporter: str) -> dict:
    with tempfile.TemporaryDirectory(prefix="fatal-repeat-") as t:
        tmp = Path(t)
        fmu, params = build_fmu(exporter, tmp)
        diagram = tmp / "fatal.yaml"
        diagram.write_text(
            "name: fatal-repeat\nsimulation: {step: 0.01, stop_time: 1.0}\nblocks:\n"
            "  src: {type: constant, params: {value: 1.0}}\n"
            f"  fmu: {{type: fmu, params: {{path: '{fmu}', {params}}}}}\n"
            "connections:\n  - src.y -> fmu.u\n")
        rows, crashes, k = {}, [], 1
        while k <= runs:
            proc = subprocess.run([sys.executable, "-c", CHILD, str(diagram),
                                   str(tmp / "t.mcap"), str(k), str(runs)],
                                  capture_output=True, text=True, cwd=ROOT)
            for line in proc.stdout.splitlines():
                row = json.loads(line)
                rows[row["run"]] = row
            done = max(rows, default=k - 1)
            if proc.returncode < 0:                 # killed by a signal: a crash
                crashes.append((done + 1, proc.returncode))
                k = done + 2
            elif proc.returncode != 0:
                raise SystemExit(f"the child failed:\n{proc.stderr[-2000:]}")
            else:
                k = done + 1
        outcomes = {r["outcome"] for r in rows.values()}
    return {"runs": runs, "exporter": exporter, "crashes": crashes, "rows": rows,
            "outcomes": sorted(outcomes)}


def table(res: dict) -> str:
    rows = res["rows"]
    rss = " / ".join(f"{rows[n]['rss_kib'] / 1024:.1f}" if n in rows else "-"
                     for n in (1, 10, res["runs"]))
    what = {"c": "probe FMU (C), fmi2DoStep returns fmi2Fatal at t=0.05 s",
            "pythonfmu": "pythonfmu FMU, do_step raises (fmi2Fatal) at t=0.25 s"}[res["exporter"]]
    lines = [f"| FMU | runs | crashes | RSS after runs 1 / 10 / {res['runs']} (MiB) |",
             "|---|---|---|---|",
             f"| {what} | {res['runs']} | {len(res['crashes'])} | {rss} |"]
    lines.append("")
    lines.append("Every run's error: " + "; ".join(f"`{o}`" for o in res["outcomes"]))
    lines.append(f"(Python {platform.python_version()}, {platform.machine()}, "
                 "one process for all runs.)")
    return "\n".join(lines)


def write_docs(text: str, exporter: str) -> None:
    doc = DOCS.read_text()
    start, end = f"{MARK[:-4]} {exporter} -->", f"<!-- end {exporter} -->"
    if start not in doc:
        raise SystemExit(f"{DOCS}: marker {start} missing")
    a = doc.index(start) + len(start)
    b = doc.index(end)
    DOCS.write_text(doc[:a] + "\n" + text + "\n" + doc[b:])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--exporter", choices=["c", "pythonfmu"], default="c")
    ap.add_argument("--write-docs", action="store_true")
    args = ap.parse_args()
    res = measure(args.runs, args.exporter)
    text = table(res)
    print(text)
    for run, code in res["crashes"]:
        print(f"crash: run {run} ended with exit code {code}")
    if args.write_docs:
        write_docs(text, args.exporter)


if __name__ == "__main__":
    main()
