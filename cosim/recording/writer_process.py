"""The writer process: the trace writer in a child process, fed batches through a pipe.

The writer is forked when the process has a single thread (it then starts at once, modules
already imported), else started as a new interpreter (``python -c "from
cosim.recording.writer_process import writer_main; writer_main()"``). Each batch is one
pickled frame, a little-endian u64 length then the body; the pipe (enlarged to 1 MiB on Linux)
holds a few batches, so the main process blocks on its write when the writer falls behind
(backpressure). End of input ends the file: if the main process dies, the writer finishes the
file with what it got. If the writer dies, the next batch raises :class:`cosim.errors.RunError`.
"""
from __future__ import annotations

import os
import pickle
import signal
import struct
import subprocess
import sys
import tempfile
import threading
from typing import Any, Sequence

import orjson

from ..errors import RunError
from .writer import TraceWriter

FRAME = struct.Struct("<Q")
PIPE_BYTES = 1 << 20       # pipe to the writer process: ~2 batches of 2000 rows x 20 values
SPAWN_CODE = "from cosim.recording.writer_process import writer_main; writer_main()"


class WriterProcess:
    """The trace writer in a child process, with TraceWriter's interface (write_batch,
    finish). ``stream``: the trace file opened for writing (the child gets its descriptor)."""

    def __init__(self, stream, config: dict, path: str):
        self.path = path
        self.failed = False      # writer failure already reported
        self._broken = False     # a frame was cut short: send nothing more
        self.proc: subprocess.Popen | ForkedWriter | None = None
        posix = os.name == "posix"   # elsewhere the writer reopens the (truncated) file by name
        self._stderr = tempfile.TemporaryFile()
        try:
            if posix and threading.active_count() == 1:
                # fork: the writer starts at once with everything imported (a new
                # interpreter takes ~0.25 s, a large part of a short run)
                self.proc = ForkedWriter(stream.fileno(), self._stderr.fileno())
            else:
                env = dict(os.environ)
                env["PYTHONPATH"] = os.pathsep.join(
                    p for p in (_package_root(), env.get("PYTHONPATH")) if p)
                self.proc = subprocess.Popen(
                    [sys.executable, "-c", SPAWN_CODE],
                    stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr,
                    pass_fds=(stream.fileno(),) if posix else (), env=env)
            fd = stream.fileno() if posix else None
        finally:
            stream.close()   # the writer holds its own copy of the descriptor
        _enlarge_pipe(self.proc.stdin)
        self._send(("config", dict(config, fd=fd, path=path)))

    def write_batch(self, flat: Any, sparse: Sequence[tuple]) -> None:
        """Send one batch (see TraceWriter.write_batch); nothing once the writer is lost."""
        if not self.failed:
            self._send(("batch", flat, sparse))

    def add_metadata(self, name: str, data: dict) -> None:
        """A metadata record after the rows sent so far."""
        if not self.failed:
            self._send(("metadata", name, data))

    def error(self) -> RunError:
        """The error to raise for a lost writer (its last ``error:`` line on stderr)."""
        self.failed = True
        code = self.proc.poll() if self.proc else None
        detail = ""
        try:
            self._stderr.seek(0)
            lines = [ln for ln in self._stderr.read().decode("utf-8", "replace").splitlines()
                     if ln.strip()]
            errors = [ln for ln in lines if ln.startswith("error:")]
            detail = (errors or lines or [""])[-1]
        except (OSError, ValueError):
            pass
        if "No space left on device" in detail or "[Errno 28]" in detail:
            return RunError(disk_full_message(self.path))
        why = f" ({detail.removeprefix('error: ')})" if detail else ""
        return RunError(f"the trace writer process for {self.path} stopped (exit code {code}){why}; "
                        f"complete chunks can be read back with `cosim trace recover {self.path}`")

    def _send(self, obj: Any) -> None:
        if self._broken or self.failed:
            return
        if self.proc.poll() is not None:
            raise self.error()
        data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
        pipe = self.proc.stdin
        try:
            self._broken = True          # until the whole frame is out
            pipe.write(FRAME.pack(len(data)))
            pipe.write(data)
            pipe.flush()
            self._broken = False
        except (BrokenPipeError, OSError):
            self.proc.wait()
            raise self.error() from None

    def finish(self) -> dict:
        """End the input and wait: the writer finishes the file and sends its counts."""
        proc = self.proc
        try:
            proc.stdin.close()   # end of input: the writer finishes the file
        except OSError:
            pass
        out = proc.stdout.read()
        code = proc.wait()
        proc.stdout.close()
        try:
            if code != 0 and not self.failed:
                raise self.error()
            return orjson.loads(out) if out else {}
        except orjson.JSONDecodeError:
            return {}
        finally:
            self._stderr.close()


def disk_full_message(path: str) -> str:
    """What a full disk leaves: the file as far as it was written, and how to read it."""
    try:
        size = f"{os.path.getsize(path) / 1e6:.2f} MB"
    except OSError:
        size = "size unknown"
    return (f"the disk is full: {path} keeps the chunks written before ({size}, no summary); "
            f"free space, or read them back into a folder with space: `cosim trace recover "
            f"{path} -o <folder>/{os.path.basename(path).removesuffix('.mcap')}.recovered.mcap`")


def _enlarge_pipe(pipe) -> None:
    """Let the pipe to the writer hold a few batches (Linux: up to /proc/sys/fs/pipe-max-size)."""
    try:
        import fcntl
        fcntl.fcntl(pipe.fileno(), fcntl.F_SETPIPE_SZ, PIPE_BYTES)
    except (ImportError, AttributeError, OSError):
        pass


def _package_root() -> str:
    return os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _read_exact(stream, n: int) -> bytes | None:
    data = stream.read(n)
    return data if len(data) == n else None


class ForkedWriter:
    """The writer in a forked child, with the part of subprocess.Popen's interface the
    WriterProcess uses (stdin, stdout, poll, wait). Only used while the process has one thread."""

    def __init__(self, trace_fd: int, stderr_fd: int):
        in_r, in_w = os.pipe()
        out_r, out_w = os.pipe()
        pid = os.fork()
        if pid == 0:  # child: keep only its own descriptors, then run the writer
            try:
                keep = sorted({0, 1, 2, in_r, out_w, trace_fd, stderr_fd})
                os.dup2(stderr_fd, 2)
                low = 3
                for fd in keep:
                    if fd >= low:
                        os.closerange(low, fd)
                        low = fd + 1
                os.closerange(low, _max_fd())
                # errors go to the descriptor the parent reads (not a replaced sys.stderr)
                sys.stderr = open(2, "w", closefd=False)
                writer_main(os.fdopen(in_r, "rb"), os.fdopen(out_w, "wb"))
            finally:
                os._exit(70)
        os.close(in_r)
        os.close(out_w)
        self.pid = pid
        self.stdin = os.fdopen(in_w, "wb")
        self.stdout = os.fdopen(out_r, "rb")
        self.returncode: int | None = None

    def _reap(self, flags: int) -> int | None:
        if self.returncode is None:
            pid, status = os.waitpid(self.pid, flags)
            if pid:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def poll(self) -> int | None:
        return self._reap(os.WNOHANG)

    def wait(self) -> int:
        return self._reap(0)


def _max_fd() -> int:
    try:
        return min(os.sysconf("SC_OPEN_MAX"), 65536)
    except (ValueError, OSError):
        return 4096


def writer_main(stdin=None, stdout=None) -> None:
    """Entry point of the writer process: frames on stdin, stats JSON on stdout.

    One thread: frames wait in the pipe (enlarged to 1 MiB by the main process on Linux)
    while a batch is encoded; a reader thread would fight the encoder for the GIL and leave
    the main process blocked on its writes.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)   # Ctrl-C is the main process's business
    signal.signal(signal.SIGTERM, signal.SIG_DFL)  # not the main process's stop handler
    stdin = stdin or sys.stdin.buffer
    stdout = stdout or sys.stdout.buffer

    def next_frame():
        head = _read_exact(stdin, FRAME.size)
        body = _read_exact(stdin, FRAME.unpack(head)[0]) if head else None
        return pickle.loads(body) if body is not None else None   # None: end of input

    first = next_frame()
    if first is None:
        os._exit(0)
    config = first[1]
    status, core = 0, None
    try:
        stream = open(config["path"], "wb") if config["fd"] is None else os.fdopen(config["fd"], "wb")
        core = TraceWriter(stream, config)
        while (item := next_frame()) is not None:
            if item[0] == "metadata":
                core.add_metadata(item[1], item[2])
            else:
                core.write_batch(item[1], item[2])
    except BaseException as exc:   # report, then keep what was written
        status = 1
        print(f"error: {exc}", file=sys.stderr)
        import traceback
        traceback.print_exc(file=sys.stderr)
    stats = {}
    if core is not None:
        try:
            stats = core.finish()
        except BaseException as exc:
            status = 1
            print(f"error: finishing the trace failed: {exc}", file=sys.stderr)
    try:
        stdout.write(orjson.dumps(stats))
        stdout.flush()
    except OSError:
        pass
    sys.stderr.flush()
    os._exit(status)
