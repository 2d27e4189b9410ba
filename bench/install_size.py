"""Install size, time and package count of the wheel (default and ``[all]``), and the
start-up time of ``cosim --help`` against ``python -c pass``.

Builds the wheel (``pip wheel --no-deps . -w DIR``), installs it into a fresh venv per
variant (``python3 -m venv V && V/bin/pip install <wheel>[extra]``), measures the
site-packages folder (``du``), the wall time of the install and the packages ``pip list``
reports (pip itself not counted), then times ``cosim --help`` (median of 10) in the default
venv with ``python -c pass`` as the baseline in the same run. Prints a Markdown paragraph
for the README.

    python bench/install_size.py [--repeat 10] [--keep DIR]
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _run(*cmd: str, **kw) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, check=True, capture_output=True, text=True, **kw)


def _du_mb(path: str) -> float:
    out = _run("du", "-sk", path).stdout.split()[0]
    return int(out) / 1024


def install(wheel: str, extra: str, root: str) -> dict:
    venv = os.path.join(root, f"venv-{extra or 'default'}")
    _run("python3", "-m", "venv", venv)
    site = glob.glob(os.path.join(venv, "lib", "python*", "site-packages"))[0]
    base_mb = _du_mb(site)                       # pip (and setuptools) of the fresh venv
    base_n = len(json.loads(_run(f"{venv}/bin/pip", "list", "--format=json").stdout))
    spec = f"{wheel}[{extra}]" if extra else wheel
    t0 = time.perf_counter()
    _run(f"{venv}/bin/pip", "install", "--quiet", spec)
    seconds = time.perf_counter() - t0
    pkgs = json.loads(_run(f"{venv}/bin/pip", "list", "--format=json").stdout)
    return {"extra": extra or "default", "venv": venv, "seconds": seconds,
            "mb": _du_mb(site) - base_mb, "site_mb": _du_mb(site),
            "packages": len(pkgs) - base_n, "largest": largest(venv, site)}


def largest(venv: str, site: str, n: int = 5) -> list[tuple[str, float, str]]:
    """The n largest folders of site-packages: (name, MB, the packages requiring it)."""
    sizes = []
    for entry in os.scandir(site):
        if entry.is_dir() and not entry.name.endswith((".dist-info", "__pycache__")):
            sizes.append((entry.name, _du_mb(entry.path)))
    out = []
    for name, mb in sorted(sizes, key=lambda x: -x[1])[:n]:
        show = subprocess.run([f"{venv}/bin/pip", "show", name.split(".")[0]],
                              capture_output=True, text=True).stdout
        req = next((ln.split(":", 1)[1].strip() for ln in show.splitlines()
                    if ln.startswith("Required-by:")), "")
        out.append((name, mb, req))
    return out


def startup(venv: str, repeat: int) -> tuple[float, float]:
    def median(cmd: list[str]) -> float:
        ts = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, cwd=tempfile.gettempdir())
            ts.append(time.perf_counter() - t0)
        return statistics.median(ts)
    py = os.path.join(venv, "bin", "python")
    base = median([py, "-c", "pass"])
    cosim = median([os.path.join(venv, "bin", "cosim"), "--help"])
    return base, cosim


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=10)
    ap.add_argument("--keep", help="work folder to keep (default: a temporary one, removed)")
    a = ap.parse_args(argv)
    root = a.keep or tempfile.mkdtemp(prefix="cosim-install-")
    os.makedirs(root, exist_ok=True)
    try:
        wh = os.path.join(root, "wh")
        _run("python3", "-m", "pip", "wheel", "--quiet", "--no-deps", REPO, "-w", wh)
        wheel = glob.glob(os.path.join(wh, "wmr_cosim-*.whl"))[0]
        rows = [install(wheel, "", root), install(wheel, "all", root)]
        base, cosim = startup(rows[0]["venv"], a.repeat)
    finally:
        if not a.keep:
            shutil.rmtree(root, ignore_errors=True)
    d, al = rows
    print(f"Measured with `python bench/install_size.py` ({os.path.basename(wheel)}, "
          f"Python {sys.version_info.major}.{sys.version_info.minor}, fresh venvs, "
          f"wheels from the local package index; the install time includes resolving and "
          f"unpacking, the second install reuses pip's cache):")
    print()
    print("| install | packages | size (site-packages) | install time |")
    print("|---|---|---|---|")
    for r in rows:
        name = "`pip install wmr-cosim`" if r["extra"] == "default" else \
            f"`pip install 'wmr-cosim[{r['extra']}]'`"
        print(f"| {name} | {r['packages']} | {r['mb']:.0f} MB | {r['seconds']:.0f} s |")
    print()
    print("Largest folders of the default install: " + ", ".join(
        f"{name} {mb:.0f} MB" + (f" (required by {req})" if req else "")
        for name, mb, req in d["largest"]) + ".")
    print()
    print(f"`cosim --help` starts in {cosim:.2f} s (median of {a.repeat}); "
          f"`python -c pass` takes {base:.2f} s in the same run, so the command's own "
          f"start-up is {cosim - base:.2f} s.")
    return 0


if __name__ == "__main__":
    sys.exit(main())
