"""A thin layer over fmpy's FMU2/FMU3 classes for one FMU instance.

It loads the binary through ``fmpy.fmi2.FMU2Slave``/``FMU2Model`` or
``fmpy.fmi3.FMU3Slave``/``FMU3Model``, instantiates with a logger routed to the block,
and exposes the raw ctypes functions (``self.f['fmi2DoStep']`` etc.) that the block calls
per step with preallocated buffers. Set-up calls go through :meth:`FmiInstance.call`,
which turns a status above Warning into :class:`FmiCallError` ("fmi2ExitInitializationMode
returned fmi2Error (message the FMU logged)").

The FMI state machine after a failed call (FMI 2.0 section 2.1.5, FMI 3.0 section 2.3.1),
as :meth:`FmiInstance.free` follows it:

- Discard: terminate and free are allowed (a controlled shutdown);
- Error: only fmiFreeInstance (or fmiReset) is allowed: no terminate;
- Fatal: no call at all, to this or any other instance of the same loaded binary (not
  even free); the component and the callbacks it holds are leaked on purpose (kept
  alive, so a late logger call cannot hit freed memory) and the library is unloaded.

Reuse (a sweep worker's runs, :func:`reusing`): when it is on, :meth:`FmiInstance.free` of
an instance that terminated cleanly calls fmiReset instead of fmiFreeInstance and parks the
loaded library with its component; the next FmiInstance of the same unpacked FMU, kind and
instance name takes it (no library load, no fmiInstantiate): after fmiReset the component
is in the Instantiated state with its start values, as the FMI standard defines. ``loads``
counts library loads and ``reuses`` parked components taken.

Logging: the FMU's logger messages go to the block's log (the trace's /log) with their
status and category, one line each. The FMU is instantiated with logging on (``log``:
``warnings``, the default, records messages of status Warning or worse; ``debug`` records
all, ``off`` instantiates with logging off): many FMUs (pythonfmu's among them) log
nothing, not even the reason for an Error or Fatal, while logging is off.
"""
from __future__ import annotations

import atexit
import contextlib
import ctypes
import itertools
import os
import pathlib
from collections import deque
from ctypes import byref, c_bool, c_double, c_float, c_int, c_uint
from typing import Any, Callable

from ..errors import FmiCallError
from .model import FmuSpec

STATUS2 = ("fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending")
STATUS3 = ("fmi3OK", "fmi3Warning", "fmi3Discard", "fmi3Error", "fmi3Fatal")
_LEVELS = ("debug", "warning", "warning", "error", "error", "info")

# Loaded binaries (extraction folder + model identifier) -> live instances, and those an
# instance returned Fatal for: no FMI call may reach any of their instances again.
_loaded: dict[str, int] = {}
_fatal: set[str] = set()
_leaked: list[Any] = []          # callbacks of components never freed (after Fatal)
_pool: dict[tuple, list] = {}    # reuse key -> parked (fmpy object, component, env, keep, log)
_reuse = False
counts = {"loads": 0, "reuses": 0}


@contextlib.contextmanager
def reusing():
    """Within: instances that terminate cleanly are reset (fmiReset) and parked instead of
    freed, and new instances take parked ones. Parked ones stay for the next ``reusing``."""
    global _reuse
    before, _reuse = _reuse, True
    try:
        yield
    finally:
        _reuse = before


def free_parked() -> None:
    """Free every parked component and unload its library (at exit, or when reuse ends)."""
    for key, parked in list(_pool.items()):
        del _pool[key]
        for fmu, c, env, keep, _ in parked:
            lib = key[0]
            if lib not in _fatal:
                fmu._functions[f"{key[1]}FreeInstance"](c)
            else:
                _leaked.extend(keep)
            _sinks.pop(env, None)
            try:
                fmu.freeLibrary()
            finally:
                _loaded[lib] -= 1
                if not _loaded[lib]:
                    del _loaded[lib]
                    _fatal.discard(lib)


atexit.register(free_parked)

# FMU type -> (ctype, getter suffix); setter/getter names are prefix + Get/Set + suffix
TYPES2 = {"Real": (c_double, "Real"), "Integer": (c_int, "Integer"),
          "Enumeration": (c_int, "Integer"), "Boolean": (c_int, "Boolean"),
          "String": (ctypes.c_char_p, "String")}
TYPES3 = {"Float64": (c_double, "Float64"), "Float32": (c_float, "Float32"),
          "Int8": (ctypes.c_int8, "Int8"), "UInt8": (ctypes.c_uint8, "UInt8"),
          "Int16": (ctypes.c_int16, "Int16"), "UInt16": (ctypes.c_uint16, "UInt16"),
          "Int32": (ctypes.c_int32, "Int32"), "UInt32": (ctypes.c_uint32, "UInt32"),
          "Int64": (ctypes.c_int64, "Int64"), "UInt64": (ctypes.c_uint64, "UInt64"),
          "Enumeration": (ctypes.c_int64, "Int64"), "Boolean": (c_bool, "Boolean"),
          "String": (ctypes.c_char_p, "String")}


# FMI 2.0 loggers are variadic: fmpy's native proxy formats the message and calls ONE
# global Python logger, so instances are told apart by their componentEnvironment.
_sinks: dict[int, Callable] = {}
_env_ids = itertools.count(1)


def _fmi2_route(env, instance_name, status, category, message):
    _route(env, status, category, message)


def _route(env, status, category, message):
    sink = _sinks.get(env or 0)
    if sink is not None:
        sink(status, category, message)


_fmi2_logger = None


def _fmi2_logger_ptr():
    global _fmi2_logger
    if _fmi2_logger is None:
        from fmpy.fmi2 import fmi2CallbackLoggerTYPE
        _fmi2_logger = fmi2CallbackLoggerTYPE(_fmi2_route)
    return _fmi2_logger


class FmiTerminate(FmiCallError):
    """The FMU asked to end the simulation (terminateSimulation): a normal end of the run."""


class FmiInstance:
    """One loaded and instantiated FMU (FMI 2.0 or 3.0, co-simulation or model exchange)."""

    def __init__(self, spec: FmuSpec, unzipdir: pathlib.Path, instance_name: str,
                 log: Callable[[str, str], None] | None = None):
        from fmpy.fmi2 import FMU2Model, FMU2Slave
        from fmpy.fmi3 import FMU3Model, FMU3Slave

        self.spec = spec
        self.fmi3 = spec.fmi3
        self.p = "fmi3" if spec.fmi3 else "fmi2"
        self.names = STATUS3 if spec.fmi3 else STATUS2
        self.types = TYPES3 if spec.fmi3 else TYPES2
        self.cs = spec.kind == "cs"
        self.log = log
        self.messages: deque[tuple[int, str]] = deque(maxlen=8)
        self._last = {1: "", 3: ""}        # last message of status >= Warning / >= Error
        self._keep_ok = True               # record messages of status OK (log: debug)
        self.c = None
        self.state = "ok"                  # ok | discard | error | fatal (see module doc)
        self.initialized = False
        self._env = next(_env_ids)
        self._keep: list[Any] = []
        self.key = f"{pathlib.Path(unzipdir).resolve()}/{spec.model_identifier}"
        self._pool_key = (self.key, self.p, self.cs, instance_name)
        self._parked = None
        self.instance_name = instance_name
        parked = _pool.get(self._pool_key) if _reuse else None
        while parked:
            item = parked.pop()
            if self.key in _fatal:            # never call it again (module doc)
                _leaked.extend(item[3])
                continue
            self._parked = item
            self.fmu = item[0]
            self.f = self.fmu._functions
            counts["reuses"] += 1
            return
        cls = {(False, True): FMU2Slave, (False, False): FMU2Model,
               (True, True): FMU3Slave, (True, False): FMU3Model}[(spec.fmi3, self.cs)]
        cwd = os.getcwd()                   # fmpy chdirs to the binary and, if loading
        try:                                # fails, does not change back
            self.fmu = cls(guid=spec.md.guid, modelIdentifier=spec.model_identifier,
                           unzipDirectory=str(unzipdir), instanceName=instance_name)
        except AttributeError as e:         # fmpy looks up every FMI function by name
            missing = str(e).split(":")[-1].strip()
            raise FmiCallError("loading", "", text=f"the binary lacks an FMI function "
                               f"({missing}); fmpy.{cls.__name__} needs all of them") from e
        except Exception as e:  # noqa: BLE001 - fmpy raises plain Exception
            raise FmiCallError("loading", "", text=f"fmpy.{cls.__name__} cannot load the "
                               f"binary: {e}") from e
        finally:
            os.chdir(cwd)
        self.f = self.fmu._functions
        _loaded[self.key] = _loaded.get(self.key, 0) + 1
        counts["loads"] += 1

    @property
    def fatal(self) -> bool:
        """True once this instance, or another of the same loaded binary, returned Fatal."""
        return self.state == "fatal" or self.key in _fatal

    # ---- messages -------------------------------------------------------------------
    def _sink(self, status: int, category, message) -> None:
        text = " ".join(_text(message).split())
        if len(text) > 500:
            text = text[:497] + "..."
        cat = _text(category).strip()
        if status < 1 and not self._keep_ok:
            return
        self.messages.append((status, text))
        if status >= 1:
            self._last[1] = text
        if status >= 3:
            self._last[3] = text
        if self.log is not None:
            level = _LEVELS[status] if 0 <= status < len(_LEVELS) else "error"
            self.log(level, f"FMU {self.status_name(status)}{f' [{cat}]' if cat else ''}: {text}")

    def last_message(self) -> str:
        """The FMU's last error-level message (status Error or Fatal), else its last warning."""
        return self._last[3] or self._last[1]

    def status_name(self, status: int) -> str:
        return self.names[status] if 0 <= status < len(self.names) else f"status {status}"

    def mark(self, status: int) -> None:
        """Record a call's status in the state machine (Discard < Error < Fatal)."""
        if status >= 4:
            self.state = "fatal"
            _fatal.add(self.key)
        elif status == 3 and self.state != "fatal":
            self.state = "error"
        elif status == 2 and self.state == "ok":
            self.state = "discard"

    def error(self, call: str, status: int) -> FmiCallError:
        self.mark(status)
        return FmiCallError(call, self.status_name(status), self.last_message(), status)

    def raw(self, name: str):
        """An unprototyped pointer to the FMU's C function ``name`` (returns the int status).

        Unlike fmpy's prototyped ``self.f[name]`` (kept for set-up calls), it does no
        argument conversion: callers pass ctypes objects only (c_void_p component,
        c_size_t counts, c_double/c_bool scalars, arrays, byref(...)). Per-step calls use it.
        """
        fn = self.fmu.dll[name]
        fn.restype = c_int
        return fn

    def call(self, name: str, *args) -> int:
        status = self.f[name](*args)
        if status > 1:
            raise self.error(name, status)
        return status

    # ---- life cycle -------------------------------------------------------------------
    def instantiate(self, log: str = "warnings") -> None:
        """fmiInstantiate with the logger routed to the block; ``log``: warnings | debug | off."""
        debug_logging = log != "off"
        self._keep_ok = log == "debug"
        self._log_mode = log
        parked, self._parked = self._parked, None
        if parked is not None:
            _, c, env, keep, mode = parked
            if mode == log:                   # the reset component, logger and all
                self.c, self._env, self._keep = c, env, keep
                _sinks[env] = self._sink
                return
            self.f[f"{self.p}FreeInstance"](c)      # other logging: a new component
            _sinks.pop(env, None)
        name = self.instance_name.encode()
        token = (self.spec.md.guid or "").encode()
        folder = pathlib.Path(self.fmu.unzipDirectory)
        if self.fmi3:
            from fmpy.fmi3 import fmi3IntermediateUpdateCallback, fmi3LogMessageCallback

            logger = fmi3LogMessageCallback(
                lambda env, st, cat, msg, e=self._env: _route(e, st, cat, msg))
            _sinks[self._env] = self._sink
            self._keep.append(logger)
            resources = (str(folder / "resources") + "/").encode()
            if self.cs:
                none = (c_uint * 0)()
                upd = fmi3IntermediateUpdateCallback()
                self._keep += [none, upd]
                self.c = self.f["fmi3InstantiateCoSimulation"](
                    name, token, resources, False, debug_logging, False, False, none, 0,
                    None, logger, upd)
                call = "fmi3InstantiateCoSimulation"
            else:
                self.c = self.f["fmi3InstantiateModelExchange"](
                    name, token, resources, False, debug_logging, None, logger)
                call = "fmi3InstantiateModelExchange"
        else:
            from fmpy import calloc, free
            from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                                   fmi2CallbackFunctions)
            from fmpy.logging import addLoggerProxy

            cb = fmi2CallbackFunctions()
            cb.logger = _fmi2_logger_ptr()
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            cb.componentEnvironment = self._env
            addLoggerProxy(byref(cb))
            _sinks[self._env] = self._sink
            self._keep.append(cb)
            resources = (folder / "resources").as_uri().encode()
            self.c = self.f["fmi2Instantiate"](name, 1 if self.cs else 0, token, resources,
                                               byref(cb), 0, 1 if debug_logging else 0)
            call = "fmi2Instantiate"
        if not self.c:
            raise FmiCallError(call, "NULL", self.last_message())

    def set_values(self, values: list[tuple[Any, list]], per_variable: bool = False) -> None:
        """Set typed values: [(ModelVariable, [v...])] grouped into one call per type, or
        one call per variable (``per_variable``)."""
        by_type: dict[str, list] = {}
        for var, vals in values:
            by_type.setdefault(var.type, []).append((var.valueReference, vals))
        calls = [(t, [it]) for t, items in by_type.items() for it in items] if per_variable \
            else list(by_type.items())
        for vtype, items in calls:
            ctype, suffix = self.types[vtype]
            vrs = (c_uint * len(items))(*[vr for vr, _ in items])
            flat = [x for _, vals in items for x in vals]
            if ctype is ctypes.c_char_p:
                flat = [x.encode() for x in flat]
            buf = (ctype * len(flat))(*flat)
            name = f"{self.p}Set{suffix}"
            args = (self.c, vrs, len(items), buf) + ((len(flat),) if self.fmi3 else ())
            try:
                self.call(name, *args)
            except FmiCallError as e:
                e.multi = len(items) > 1        # for the per-variable retry (block.py)
                raise

    def enter_initialization(self, start_time: float) -> None:
        if self.fmi3:
            self.call("fmi3EnterInitializationMode", self.c, False, 0.0, start_time, False, 0.0)
        else:
            self.call("fmi2SetupExperiment", self.c, 0, 0.0, start_time, 0, 0.0)
            self.call("fmi2EnterInitializationMode", self.c)

    def exit_initialization(self) -> None:
        self.call(f"{self.p}ExitInitializationMode", self.c)
        self.initialized = True

    def update_discrete_states(self, max_iterations: int = 100) -> tuple[bool, float | None]:
        """Event iteration (FMU in event mode): -> (continuous states changed, next time event)."""
        changed = False
        if self.fmi3:
            flags = [c_bool() for _ in range(5)]
            nxt = c_double()
            for _ in range(max_iterations):
                self.call("fmi3UpdateDiscreteStates", self.c, *[byref(b) for b in flags],
                          byref(nxt))
                need, term, _, values, defined = (b.value for b in flags)
                changed |= values
                if term:
                    raise FmiTerminate("fmi3UpdateDiscreteStates", "terminateSimulation=true",
                                       self.last_message())
                if not need:
                    return changed, (nxt.value if defined else None)
        else:
            from fmpy.fmi2 import fmi2EventInfo

            info = fmi2EventInfo()
            for _ in range(max_iterations):
                self.call("fmi2NewDiscreteStates", self.c, byref(info))
                changed |= bool(info.valuesOfContinuousStatesChanged)
                if info.terminateSimulation:
                    raise FmiTerminate("fmi2NewDiscreteStates", "terminateSimulation=true",
                                       self.last_message())
                if not info.newDiscreteStatesNeeded:
                    return changed, (info.nextEventTime if info.nextEventTimeDefined else None)
        raise FmiCallError(f"{self.p}{'UpdateDiscreteStates' if self.fmi3 else 'NewDiscreteStates'}",
                           f"newDiscreteStatesNeeded after {max_iterations} iterations")

    def free(self) -> None:
        """End the instance as the state machine allows (module doc), unload. Idempotent."""
        c, self.c = self.c, None
        parked, self._parked = getattr(self, "_parked", None), None
        if parked is not None and not self.fatal:    # taken from the pool, never used
            self.f[f"{self.p}FreeInstance"](parked[1])
            _sinks.pop(parked[2], None)
        if c and not self.fatal:
            try:
                if self.initialized and self.state in ("ok", "discard"):
                    self.mark(self.f[f"{self.p}Terminate"](c))
            finally:
                if not self.fatal and not self._park(c):
                    self.f[f"{self.p}FreeInstance"](c)
        if c and self.fatal:
            _leaked.extend(self._keep)
        self._keep = []
        if getattr(self, "_parked_now", False):
            self.fmu = None                  # the pool owns the library now
            return
        fmu, self.fmu = getattr(self, "fmu", None), None
        if fmu is not None:
            try:
                fmu.freeLibrary()
            finally:
                _loaded[self.key] -= 1
                if not _loaded[self.key]:
                    del _loaded[self.key]
                    _fatal.discard(self.key)
        _sinks.pop(self._env, None)


    # ---- FMU state (checkpoints, cosim.state) ------------------------------------------
    def state_refusal(self) -> str | None:
        """Why this FMU's state cannot be saved to a file (None: it can)."""
        return state_refusal(self.spec)

    def save_state(self) -> bytes:
        """Get{FMUstate} then serialize it: the FMU's complete state as bytes."""
        p, w = self.p, "FMUState" if self.fmi3 else "FMUstate"
        cv, s, n = ctypes.c_void_p(self.c), ctypes.c_void_p(), ctypes.c_size_t()
        self._state_call(f"{p}Get{w}", cv, byref(s))
        try:
            self._state_call(f"{p}Serialized{w}Size", cv, s, byref(n))
            buf = ctypes.create_string_buffer(n.value)
            self._state_call(f"{p}Serialize{w}", cv, s, buf, n)
        finally:
            self.raw(f"{p}Free{w}")(cv, byref(s))
        return buf.raw

    def load_state(self, data: bytes) -> None:
        """Deserialize ``data`` (from :meth:`save_state`) and set it as the FMU's state."""
        p, w = self.p, "FMUState" if self.fmi3 else "FMUstate"
        cv, s = ctypes.c_void_p(self.c), ctypes.c_void_p()
        self._state_call(f"{p}{'Deserialize' if self.fmi3 else 'DeSerialize'}{w}", cv,
                         ctypes.c_char_p(bytes(data)), ctypes.c_size_t(len(data)), byref(s))
        try:
            self._state_call(f"{p}Set{w}", cv, s)
        finally:
            self.raw(f"{p}Free{w}")(cv, byref(s))

    def _state_call(self, name: str, *args) -> None:
        status = self.raw(name)(*args)
        if status > 1:
            raise self.error(name, status)

    def _park(self, c) -> bool:
        """With reuse on: fmiReset a cleanly terminated component and park it (True)."""
        if not _reuse or self.state != "ok" or not self.initialized or \
                self.spec.interface.canBeInstantiatedOnlyOncePerProcess:
            return False
        if self.f[f"{self.p}Reset"](c) > 1:
            return False
        _pool.setdefault(self._pool_key, []).append(
            (self.fmu, c, self._env, self._keep, self._log_mode))
        _sinks.pop(self._env, None)
        self._keep = []
        self._parked_now = True
        return True


def state_refusal(spec: FmuSpec) -> str | None:
    """Why an FMU's state cannot go into a checkpoint file (None: it can)."""
    iface = spec.interface
    missing = [a for a in ("canGetAndSetFMUstate", "canSerializeFMUstate")
               if not getattr(iface, a, False)]
    if not missing:
        return None
    names = [a.replace("FMUstate", "FMUState") for a in missing] if spec.fmi3 else missing
    return f"{spec.label} does not declare {' and '.join(names)} (its state cannot be saved)"


def _text(value) -> str:
    if value is None:
        return ""
    return value.decode("utf-8", "replace") if isinstance(value, bytes) else str(value)
