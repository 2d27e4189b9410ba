"""The compile cache: one generated module file per diagram structure, compiled by numba
with ``cache=True`` (its machine code kept in the ``__pycache__`` beside it).

The file's name is a hash of the generated source (the structure: sizes, schedule, solver),
of the source files of every kernel and kernel helper it calls, and of the numba version;
parameters are runtime arrays, so a parameter change finds the same file. The directory is
``$COSIM_ACCEL_CACHE`` or ``~/.cache/cosim/accel``; writers race safely (write to a temporary
file, then rename), so the workers of a sweep share it.
"""
from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import sys
from pathlib import Path

GENERATOR_VERSION = "4"


def cache_dir() -> Path:
    d = os.environ.get("COSIM_ACCEL_CACHE")
    return Path(d) if d else Path.home() / ".cache" / "cosim" / "accel"


def _file_text(fn) -> str:
    try:
        return Path(inspect.getsourcefile(fn)).read_text(encoding="utf-8")
    except (TypeError, OSError):
        return fn.__qualname__


def structure_key(source: str, kernels: list, helpers: list) -> str:
    import numba
    h = hashlib.sha256()
    for part in (GENERATOR_VERSION, numba.__version__, source):
        h.update(part.encode())
    for text in sorted({_file_text(f) for f in list(kernels) + list(helpers)}):
        h.update(text.encode())
    return h.hexdigest()[:24]


def load_module(source: str, key: str, kernels: list):
    """Write (once) and import the generated module ``key``; ``KERNELS`` is set before its
    body runs. Returns (module, cached): cached if the file existed already."""
    d = cache_dir()
    d.mkdir(parents=True, exist_ok=True)
    path = d / f"cosim_accel_{key}.py"
    cached = path.exists()
    if not cached:
        tmp = d / f".{path.name}.{os.getpid()}.tmp"
        tmp.write_text(source, encoding="utf-8")
        os.replace(tmp, path)
    name = f"cosim_accel_{key}"
    if name in sys.modules:
        return sys.modules[name], True
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    mod.KERNELS = list(kernels)
    sys.modules[name] = mod
    spec.loader.exec_module(mod)
    return mod, cached
