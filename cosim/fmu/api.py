"""A thin layer over fmpy's FMU2/FMU3 classes for one FMU instance.

It loads the binary through ``fmpy.fmi2.FMU2Slave``/``FMU2Model`` or
``fmpy.fmi3.FMU3Slave``/``FMU3Model``, instantiates with a logger routed to the block,
and exposes the raw ctypes functions (``self.f['fmi2DoStep']`` etc.) that the block calls
per step with preallocated buffers. Set-up calls go through :meth:`FmiInstance.call`,
which turns a status above Warning into :class:`FmiCallError` ("fmi2ExitInitializationMode
returned fmi2Error (message the FMU logged)").
"""
from __future__ import annotations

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
        self.messages: deque[str] = deque(maxlen=8)
        self.c = None
        self.fatal = False
        self.initialized = False
        self._env = next(_env_ids)
        self._keep: list[Any] = []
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
        self.instance_name = instance_name

    # ---- messages -------------------------------------------------------------------
    def _sink(self, status: int, category, message) -> None:
        text = message.decode("utf-8", "replace") if isinstance(message, bytes) else str(message)
        if status >= 1:
            self.messages.append(text)
        if self.log is not None:
            self.log(_LEVELS[status] if 0 <= status < len(_LEVELS) else "error", f"FMU: {text}")

    def last_message(self) -> str:
        return self.messages[-1] if self.messages else ""

    def status_name(self, status: int) -> str:
        return self.names[status] if 0 <= status < len(self.names) else f"status {status}"

    def error(self, call: str, status: int) -> FmiCallError:
        if status == 4:
            self.fatal = True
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
    def instantiate(self, debug_logging: bool = False) -> None:
        name = self.instance_name.encode()
        token = (self.spec.md.guid or "").encode()
        folder = pathlib.Path(self.fmu.unzipDirectory)
        if self.fmi3:
            from fmpy.fmi3 import fmi3IntermediateUpdateCallback, fmi3LogMessageCallback

            logger = fmi3LogMessageCallback(lambda env, st, cat, msg: self._sink(st, cat, msg))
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

    def set_values(self, values: list[tuple[Any, list]]) -> None:
        """Set typed values: [(ModelVariable, [v...])] grouped into one call per type."""
        by_type: dict[str, list] = {}
        for var, vals in values:
            by_type.setdefault(var.type, []).append((var.valueReference, vals))
        for vtype, items in by_type.items():
            ctype, suffix = self.types[vtype]
            vrs = (c_uint * len(items))(*[vr for vr, _ in items])
            flat = [x for _, vals in items for x in vals]
            if ctype is ctypes.c_char_p:
                flat = [x.encode() for x in flat]
            buf = (ctype * len(flat))(*flat)
            name = f"{self.p}Set{suffix}"
            args = (self.c, vrs, len(items), buf) + ((len(flat),) if self.fmi3 else ())
            self.call(name, *args)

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
                    raise FmiCallError("fmi3UpdateDiscreteStates", "terminateSimulation=true",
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
                    raise FmiCallError("fmi2NewDiscreteStates", "terminateSimulation=true",
                                       self.last_message())
                if not info.newDiscreteStatesNeeded:
                    return changed, (info.nextEventTime if info.nextEventTimeDefined else None)
        raise FmiCallError(f"{self.p}{'UpdateDiscreteStates' if self.fmi3 else 'NewDiscreteStates'}",
                           f"newDiscreteStatesNeeded after {max_iterations} iterations")

    def free(self) -> None:
        """fmiTerminate (unless never initialized or fatal), fmiFreeInstance, unload. Idempotent."""
        if self.c:
            try:
                if self.initialized and not self.fatal:
                    self.f[f"{self.p}Terminate"](self.c)
            finally:
                self.f[f"{self.p}FreeInstance"](self.c)
                self.c = None
        if getattr(self, "fmu", None) is not None:
            try:
                self.fmu.freeLibrary()
            finally:
                self.fmu = None
        _sinks.pop(self._env, None)
