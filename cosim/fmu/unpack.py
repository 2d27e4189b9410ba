"""Extraction of FMU archives: one shared read-only unzip folder per FMU file and process.

Instances of the same FMU share the folder (each loads the binary and instantiates its
own component); an FMU with ``canBeInstantiatedOnlyOncePerProcess`` gets a private copy
per instance. The folder is removed when its last user releases it (and at exit).

Folders are named ``cosim-fmu-<pid>-<stem>-*`` after the process that made them; the first
extraction of a process removes those whose process is gone (a run killed by SIGKILL or
a crash of in-process FMU code): :func:`clean_stale`.
"""
from __future__ import annotations

import atexit
import os
import re
import shutil
import tempfile
import threading
import zipfile
from pathlib import Path

from ..errors import ParameterError
from .model import unsafe_entry

_lock = threading.Lock()
_shared: dict[tuple, list] = {}          # key -> [folder, users]
_private: set[Path] = set()


def _key(fmu: Path) -> tuple:
    st = fmu.stat()
    return (str(fmu.resolve()), st.st_size, st.st_mtime_ns)


def _extract(fmu: Path) -> Path:
    import fmpy

    with zipfile.ZipFile(fmu) as zf:
        for name in zf.namelist():
            if unsafe_entry(name):       # checked before; the file may have changed since
                raise ParameterError(f"FMU '{fmu.name}': refused: archive entry {name!r} "
                                     "would be extracted outside the extraction folder "
                                     "(zip-slip)", "path")
    clean_stale()
    folder = Path(tempfile.mkdtemp(prefix=f"cosim-fmu-{os.getpid()}-{fmu.stem}-"))
    try:
        fmpy.extract(str(fmu), str(folder))
    except Exception as e:  # noqa: BLE001
        shutil.rmtree(folder, ignore_errors=True)
        raise ParameterError(f"FMU '{fmu.name}': fmpy.extract failed: {e}", "path") from e
    return folder


_STALE = re.compile(r"^cosim-fmu-([0-9]+)-")
_cleaned = False


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def clean_stale(force: bool = False) -> list[Path]:
    """Remove the unzip folders of processes that no longer run (once per process)."""
    global _cleaned
    if _cleaned and not force:
        return []
    _cleaned = True
    removed = []
    for p in Path(tempfile.gettempdir()).glob("cosim-fmu-*"):
        m = _STALE.match(p.name)
        if m and p.is_dir() and int(m[1]) != os.getpid() and not _alive(int(m[1])):
            shutil.rmtree(p, ignore_errors=True)
            removed.append(p)
    return removed


def acquire(fmu: Path, private: bool = False) -> Path:
    """A folder holding the extracted FMU; pair every call with :func:`release`."""
    fmu = Path(fmu)
    if private:
        folder = _extract(fmu)
        with _lock:
            _private.add(folder)
        return folder
    key = _key(fmu)
    with _lock:
        entry = _shared.get(key)
        if entry is not None and entry[0].is_dir():
            entry[1] += 1
            return entry[0]
        folder = _extract(fmu)
        _shared[key] = [folder, 1]
        return folder


def release(folder: Path | None) -> None:
    if folder is None:
        return
    with _lock:
        if folder in _private:
            _private.discard(folder)
            shutil.rmtree(folder, ignore_errors=True)
            return
        for key, entry in list(_shared.items()):
            if entry[0] == folder:
                entry[1] -= 1
                if entry[1] <= 0:
                    del _shared[key]
                    shutil.rmtree(folder, ignore_errors=True)
                return


def users(fmu: Path) -> int:
    """Instances currently sharing the unzip folder of ``fmu`` (for tests)."""
    with _lock:
        entry = _shared.get(_key(Path(fmu)))
        return entry[1] if entry else 0


@atexit.register
def _cleanup() -> None:
    for folder, _ in list(_shared.values()):
        shutil.rmtree(folder, ignore_errors=True)
    for folder in list(_private):
        shutil.rmtree(folder, ignore_errors=True)
