"""``isolate: process``: the FMU runs in a child process (``python -m cosim.fmu.host``).

The child hosts an ordinary :class:`~cosim.fmu.block.FmuBlock` (same parameters, same
``api.py`` code); the parent block becomes a proxy. They share one memory-mapped file
(unlinked at once, so nothing is left behind) holding, as float64: the time, the input
elements, the output elements, the states x and the derivatives dx; two control lines
(cosim.fmu.handshake: a sequence counter per side, read in a short spin before a blocking
wait on a pipe); and a text area for the set-up, log lines and error messages (pickled,
rare). Commands: ``o`` output(t), ``u`` update(t), ``d`` derivatives(t), ``q``
terminate; the child answers ``k`` (done), ``l`` (done, log lines in the text area), ``e``
(a BlockError, message in the text area), ``s`` (the FMU ended the simulation). No pickle
and no system call per step while both sides keep up.

Co-simulation: update(t) (doStep) is sent without waiting; its answer is collected before
the next command, so doStep overlaps the rest of the diagram. A failure is still reported
with the doStep's own time.

The parent never waits in foreign code: it spins on the answer counter, then polls the
pipe. A child that dies (EOF on the pipe) or stays silent longer than ``timeout`` (wall
seconds per command) ends the run with one BlockError naming the block, the FMI call and
the simulated time. After a first 50 ms slice of waiting the parent wraps the
SIGINT/SIGTERM handlers: a signal then kills the stuck child and ends the run. The child has PR_SET_PDEATHSIG (dies with the
parent) and its own session (a terminal Ctrl-C goes to the parent only). The parent owns
the unzip folder (cosim.fmu.unpack), so a child crash cannot leave it behind.
"""
from __future__ import annotations

import mmap
import os
import pickle
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time
from ctypes import c_double

from ..errors import BlockError, DiagramError, ParameterError, Problem
from .handshake import LINE, Endpoint, PeerGone

TEXT = 1 << 16          # bytes of the text area (set-up, log lines, errors)
SLICE = 0.05            # s: first wait before the signal handlers are wrapped
CLOSE_WAIT = 5.0        # s: how long terminate waits for the child to free the FMU
O, U, D, Q, I = (ord(c) for c in "oudqi")     # commands (I: the set-up, no command sent)
K, L, E, S = (ord(c) for c in "kles")         # answers


def _ctrl(n: int) -> int:
    """Offset of the parent's control line after ``n`` float64 (the child's follows)."""
    return (8 * n + LINE - 1) // LINE * LINE


def _layout(block) -> tuple[list, list, int]:
    ins, outs, off = [], [], 1
    for m in block._in_maps:
        ins.append((m.name, off, off + m.size))
        off += m.size
    for m in block._out_maps:
        outs.append((m.name, off, off + m.size))
        off += m.size
    return ins, outs, off


def _signame(rc: int | None) -> str:
    if rc is None:
        return "still running"
    if rc < 0:
        try:
            return signal.Signals(-rc).name
        except ValueError:
            return f"signal {-rc}"
    return f"exit code {rc}"


class Host:
    """Parent side: starts the child, and gives the proxy's output/update/derivatives."""

    def __init__(self, block, ctx, unzip, timeout: float, spin: float) -> None:
        self.block = block
        self.label = f"block '{block.name}': {block._label}"
        self.log = ctx.log
        self.timeout = float(timeout) if timeout and timeout > 0 else None
        spec = block._spec
        p = "fmi3" if spec.fmi3 else "fmi2"
        self.me = spec.kind == "me"
        self.calls = {O: f"{p}Set*/{p}Get* (output)", U:
                      (f"{p}CompletedIntegratorStep/event handling (update)" if self.me
                       else f"{p}DoStep"),
                      D: "fmi3GetContinuousStateDerivatives" if spec.fmi3 else
                      "fmi2GetDerivatives", Q: f"{p}Terminate/{p}FreeInstance",
                      I: "instantiation/initialization"}
        ins, outs, n = _layout(block)
        nx = block.state_count() if self.me else 0
        self.xa, self.da = n, n + nx
        n += 2 * nx
        ctl = _ctrl(n)
        self.tofs = ctl + 2 * LINE
        size = self.tofs + TEXT
        fd, path = tempfile.mkstemp(prefix="cosim-fmu-shm-",
                                    dir="/dev/shm" if os.path.isdir("/dev/shm") else None)
        os.unlink(path)
        try:
            os.ftruncate(fd, size)
            self.mm = mmap.mmap(fd, size)
        except BaseException:
            os.close(fd)
            raise
        self.buf = (c_double * n).from_buffer(self.mm)
        self.nx = nx
        self.proc = None
        self.pending = None
        self.stopping = None
        self.stop = ctx.stop
        self.dead = False
        r1, w1 = os.pipe()
        r2, w2 = os.pipe()
        cfg = {"name": block.name, "params": {pr.name: getattr(block, pr.name)
                                              for pr in type(block).params},
               "unzip": str(unzip), "step": ctx.step, "period": ctx.period,
               "stop_time": ctx.stop_time, "extra": dict(ctx.extra or {}),
               "inputs0": {name: list(getattr(block, name)) for name, _, _ in ins},
               "ins": ins, "outs": outs, "nx": nx, "n": n, "tofs": self.tofs,
               "spin": spin}
        cfg["params"]["isolate"] = "none"
        cfg["params"]["timeout"] = 0.0
        self._put(cfg)
        self.ch = Endpoint(self.mm, ctl, ctl + LINE, r2, w1, spin)
        try:
            env = dict(os.environ)
            root = str(__import__("pathlib").Path(__file__).resolve().parents[2])
            env["PYTHONPATH"] = root + os.pathsep + env.get("PYTHONPATH", "")
            self.proc = subprocess.Popen(
                [sys.executable, "-m", "cosim.fmu.host", str(r1), str(w2), str(fd),
                 str(os.getpid())], pass_fds=(r1, w2, fd), stdin=subprocess.DEVNULL,
                start_new_session=True, env=env)
        finally:
            os.close(r1)
            os.close(w2)
            os.close(fd)
        self.wfd, self.rfd = w1, r2
        self.inl = tuple((getattr(block, name), a, b) for name, a, b in ins)
        self.outl = tuple((getattr(block, name), a, b) for name, a, b in outs)
        self.t_init = float((ctx.extra or {}).get("start_time", 0.0))
        try:
            reply = self._wait(I, self.t_init, startup=True)
        except BlockError as e:
            self.close()
            raise DiagramError(Problem(str(e), block=block.name)) from e
        if reply == E:
            info = self._get()
            self.close()
            if info.get("kind") == "param":
                raise ParameterError(info["message"], info.get("param") or "path",
                                     hint=info.get("hint"))
            raise DiagramError(Problem(info["message"], block=block.name, hint=info.get("hint")))
        self._read_outputs()
        if nx:
            block.x[:] = self.buf[self.xa:self.da]

    # ---- text area (set-up, logs, errors) ----------------------------------------------
    def _put(self, obj) -> None:
        data = pickle.dumps(obj)
        if len(data) > TEXT - 4:
            raise ParameterError(f"{self.label}: the parameters are too large for the FMU "
                                 f"process ({len(data)} bytes pickled, at most {TEXT - 4})",
                                 "start")
        self.mm[self.tofs:self.tofs + 4] = struct.pack("<I", len(data))
        self.mm[self.tofs + 4:self.tofs + 4 + len(data)] = data

    def _get(self):
        (n,) = struct.unpack("<I", self.mm[self.tofs:self.tofs + 4])
        return pickle.loads(self.mm[self.tofs + 4:self.tofs + 4 + n])

    # ---- the handshake -------------------------------------------------------------------
    def _wait(self, cmd: int, t: float, startup: bool = False) -> int:
        """The child's answer to ``cmd``; raises BlockError if it dies or times out."""
        first = SLICE if self.timeout is None else min(SLICE, self.timeout)
        if startup:
            first = max(first, 120.0 if self.timeout is None else self.timeout + 60.0)
        try:
            r = self.ch.wait(first)
            if r is None:
                r = self._slow(cmd, t, first)
        except PeerGone:
            r = None
        if r == K or r == E and startup:
            return r
        if r == L:
            self._relay(self._get())
            return K
        if r == E:
            info = self._get()
            self._relay(info.get("log", ()))
            raise BlockError(f"block '{self.block.name}': {info['message']}")
        if r == S:                      # the FMU ended the simulation (a normal end)
            self.stopping = self._get()
            self._relay(self.stopping.get("log", ()))
            return K
        return self._died(cmd, t)

    def _relay(self, lines) -> None:
        if self.log is not None:
            for level, msg in lines:
                self.log(level, msg)

    def _slow(self, cmd: int, t: float, waited: float) -> int:
        hit: list[int] = []
        restore = {}
        if threading.current_thread() is threading.main_thread():
            for s in (signal.SIGINT, signal.SIGTERM):
                old = signal.getsignal(s)

                def handler(signum, frame, old=old):
                    hit.append(signum)
                    if callable(old):
                        old(signum, frame)
                    elif old == signal.SIG_DFL and signum == signal.SIGINT:
                        raise KeyboardInterrupt
                restore[s] = old
                signal.signal(s, handler)
        try:
            deadline = None if self.timeout is None else time.monotonic() + self.timeout - waited
            while True:
                if hit:
                    self.kill()
                    raise BlockError(f"{self.label}: stopped by {signal.Signals(hit[0]).name} "
                                     f"while the FMU was in {self.calls[cmd]} at t={t:.9g} s "
                                     "(FMU process killed)")
                left = SLICE if deadline is None else min(SLICE, deadline - time.monotonic())
                if left <= 0:
                    self.kill()
                    raise BlockError(f"{self.label}: {self.calls[cmd]} did not return within "
                                     f"timeout={self.timeout:g} s at t={t:.9g} s (FMU process "
                                     "killed)")
                r = self.ch.wait(left)
                if r is not None:
                    return r
        except PeerGone:
            raise
        except BaseException:
            self.kill()
            raise
        finally:
            for s, old in restore.items():
                signal.signal(s, old)

    def _died(self, cmd: int, t: float):
        self.dead = True
        try:
            rc = self.proc.wait(timeout=5.0)
        except subprocess.TimeoutExpired:
            self.kill()
            rc = self.proc.returncode
        raise BlockError(f"{self.label}: the FMU process died ({_signame(rc)}) in "
                         f"{self.calls[cmd]} at t={t:.9g} s")

    def _finish_pending(self) -> None:
        t = self.pending
        self.pending = None
        self._wait(U, t)

    def _write_inputs(self, t: float) -> None:
        buf = self.buf
        buf[0] = t
        for lst, a, b in self.inl:
            buf[a:b] = lst

    def _read_outputs(self) -> None:
        buf = self.buf
        for lst, a, b in self.outl:
            lst[:] = buf[a:b]

    # ---- the proxy's per-step methods ------------------------------------------------------
    def _send(self, cmd: int, t: float) -> None:
        """Collect a pending doStep, write t, the inputs and x, send ``cmd``."""
        if self.pending is not None:
            self._finish_pending()
        self._write_inputs(t)
        if self.nx:
            self.buf[self.xa:self.da] = self.block.x
        self.ch.post(cmd)

    def output(self, t: float) -> None:
        self._send(O, t)
        self._wait(O, t)
        self._read_outputs()
        if self.me:                       # the major output handles events: new states
            self.block.x[:] = self.buf[self.xa:self.da]
        if self.stopping is not None:
            self._stop(t)

    def _stop(self, t: float) -> None:
        info, self.stopping = self.stopping, None
        if self.stop is None:
            raise BlockError(info["message"])
        self.stop(info["message"], max(t, info["t_end"]))

    def update(self, t: float) -> None:
        self._send(U, t)
        if not self.me:
            self.pending = t
            return
        self._wait(U, t)
        self._read_outputs()
        self.block.x[:] = self.buf[self.xa:self.da]
        if self.stopping is not None:
            self._stop(t)

    def derivatives(self, t: float):
        self._send(D, t)
        self._wait(D, t)
        return self.buf[self.da:self.da + self.nx]

    # ---- the end --------------------------------------------------------------------------
    def kill(self) -> None:
        self.dead = True
        if self.proc is not None and self.proc.poll() is None:
            try:
                self.proc.kill()
            except OSError:
                pass
            try:
                self.proc.wait(timeout=5.0)
            except subprocess.TimeoutExpired:
                pass

    def close(self) -> None:
        """Terminate and free the FMU in the child (if it is alive), end the child."""
        try:
            if self.proc is not None and not self.dead and self.proc.poll() is None:
                if self.pending is not None:          # a doStep still running: bounded
                    self.pending = None
                    try:
                        if self.ch.wait(CLOSE_WAIT) is None:
                            self.dead = True
                    except PeerGone:
                        self.dead = True
                if not self.dead:
                    self.ch.post(Q)
                    try:
                        if self.ch.wait(CLOSE_WAIT) == L:
                            self._relay(self._get())
                    except PeerGone:
                        pass
                try:
                    self.proc.wait(timeout=CLOSE_WAIT)
                except subprocess.TimeoutExpired:
                    pass
        finally:
            self.kill()
            for fd in (getattr(self, "wfd", None), getattr(self, "rfd", None)):
                if fd is not None:
                    try:
                        os.close(fd)
                    except OSError:
                        pass
            self.wfd = self.rfd = None
            buf, self.buf = getattr(self, "buf", None), None
            del buf
            if getattr(self, "ch", None) is not None:
                self.ch.release()
            try:
                self.mm.close()
            except (BufferError, AttributeError):
                pass


# ---- the child ----------------------------------------------------------------------------
class _ChildStop(Exception):
    def __init__(self, message: str, t_end: float):
        super().__init__(message)
        self.message, self.t_end = message, t_end


def _child_stop(message: str, t_end: float) -> None:
    raise _ChildStop(message, t_end)


def _child(rfd: int, wfd: int, mfd: int, ppid: int) -> None:
    try:
        import ctypes
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL)          # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    if os.getppid() != ppid:
        return
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    mm = mmap.mmap(mfd, 0)
    (n,) = struct.unpack("<I", mm[-TEXT:-TEXT + 4])
    cfg = pickle.loads(mm[-TEXT + 4:-TEXT + 4 + n])
    tofs = cfg["tofs"]
    buf = (c_double * cfg["n"]).from_buffer(mm)
    ctl = _ctrl(cfg["n"])
    ch = Endpoint(mm, ctl + LINE, ctl, rfd, wfd, cfg["spin"])
    post = ch.post
    pending: list = []

    def put(obj) -> None:
        data = pickle.dumps(obj)
        if len(data) > TEXT - 4:
            data = pickle.dumps({"message": str(obj)[:TEXT // 2]} if isinstance(obj, dict)
                                else [("warning", "log lines dropped (too long)")])
        mm[tofs:tofs + 4] = struct.pack("<I", len(data))
        mm[tofs + 4:tofs + 4 + len(data)] = data

    from ..instance import bind, create, make_context
    from .block import FmuBlock
    block = None
    try:
        block = create(FmuBlock, cfg["name"], cfg["params"])
        ins = {name: list(cfg["inputs0"][name]) for name, a, b in cfg["ins"]}
        outs = {name: [0.0] * (b - a) for name, a, b in cfg["outs"]}
        bind(block, ins, outs, n_states=cfg["nx"] if cfg["nx"] else None)
        block._given_unzip = cfg["unzip"]
        ctx = make_context(cfg["step"], cfg["period"], cfg["stop_time"], 0, cfg["name"],
                           log=lambda level, msg: pending.append((level, msg)),
                           publish=lambda *a, **k: None, stop=_child_stop)
        ctx.extra.update(cfg["extra"])
        block.initialize(ctx)
    except ParameterError as e:
        put({"kind": "param", "message": str(e), "param": e.param, "hint": e.hint})
        post(E)
        return
    except DiagramError as e:
        p = e.problems[0] if getattr(e, "problems", None) else None
        put({"kind": "diagram", "message": p.message if p else str(e),
             "hint": p.hint if p else None})
        post(E)
        return
    except Exception as e:  # noqa: BLE001
        put({"kind": "diagram", "message": f"{type(e).__name__}: {e}"})
        post(E)
        return
    nx = cfg["nx"]
    xa, da = cfg["n"] - 2 * nx, cfg["n"] - nx
    inl = [(getattr(block, name), a, b) for name, a, b in cfg["ins"]]
    outl = [(getattr(block, name), a, b) for name, a, b in cfg["outs"]]
    x = block.x
    fixes: list | None = None
    for lst, a, b in outl:
        buf[a:b] = lst
    if nx:
        buf[xa:da] = x
    output, update, derivatives = block.output, block.update, block.derivatives
    wait = ch.wait
    reply = L if pending else K
    if pending:
        put(pending[:])
        pending.clear()
    post(reply)
    while True:
        try:
            cmd = wait(3600.0)
        except PeerGone:
            break
        if cmd is None:
            continue
        if cmd == Q:
            try:
                block.terminate()
            except Exception as e:  # noqa: BLE001
                pending.append(("warning", f"{cfg['name']}: terminate: {e}"))
            if pending:
                put(pending[:])
            post(L if pending else K)
            break
        t = buf[0]
        for lst, a, b in inl:
            lst[:] = buf[a:b]
        if fixes:
            for lst, k, v in fixes:
                lst[k] = v
        try:
            if cmd == D:
                x[:] = buf[xa:da]
                buf[da:da + nx] = derivatives(t)
            else:
                if nx:
                    x[:] = buf[xa:da]
                if cmd == O:
                    output(t)
                else:
                    update(t)
                for lst, a, b in outl:
                    buf[a:b] = lst
                if nx:
                    buf[xa:da] = x
            if fixes is None:
                fixes = [(getattr(block, name), k, getattr(block, name)[k])
                         for name, idle in getattr(block, "_undriven", {}).items()
                         for k in idle]
            if pending:
                put(pending[:])
                pending.clear()
                post(L)
            else:
                post(K)
        except _ChildStop as e:
            for lst, a, b in outl:
                buf[a:b] = lst
            if nx:
                buf[xa:da] = x
            put({"message": e.message, "t_end": e.t_end, "log": pending[:]})
            pending.clear()
            post(S)
        except Exception as e:  # noqa: BLE001
            msg = str(e) if isinstance(e, BlockError) else f"{type(e).__name__}: {e}"
            put({"message": msg, "log": pending[:]})
            pending.clear()
            post(E)
    try:
        block.terminate()
    except Exception:  # noqa: BLE001
        pass


if __name__ == "__main__":
    _child(*(int(a) for a in sys.argv[1:5]))
    sys.stdout.flush()
    os._exit(0)
