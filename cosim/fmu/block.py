"""The ``fmu`` block type: an FMU (FMI 2.0 or 3.0) as a block of the diagram."""
from __future__ import annotations

import math
import os
from ctypes import byref, c_bool, c_double, c_int, c_size_t, c_uint, c_void_p
from pathlib import Path

from ..diagram import resolve_relative
from ..block import BASE, CONTINUOUS, RESERVED_NAMES, REQUIRED, Block, Param
from ..errors import BlockError, DiagramError, InputError, ParameterError, Problem
from . import kernel as fmu_kernel, kernel_data, limits, unpack
from .api import FmiCallError, FmiInstance, state_refusal
from .events import ModelExchangeEvents
from .build import BuildError, ensure_built, is_source_folder
from .model import FmuSpec, inspect_fmu
from .ports import REAL_TYPES, OutOfRange, input_converter, start_values, map_ports, port_hint, resolve_starts

_live: dict[tuple[str, str], int] = {}
ISOLATE_ENV = "COSIM_FMU_ISOLATION"
"""Environment variable (set by ``cosim run --isolate-fmus``): the default of ``isolate:``."""


def resolve_path(path: str) -> Path:
    """An absolute path as is; a relative one from the folder of the YAML file that names it
    (as ``extends`` is), else (``--set``, text) from the current directory. A missing file
    is a ParameterError naming the path as written and the path it resolved to."""
    p = resolve_relative(path)
    if not p.exists():
        raise ParameterError(f"FMU {Path(path).name!r}: no such file or folder: {str(path)!r} "
                             f"(resolved to {p})", "path",
                             hint="a relative path is read from the folder of the YAML file "
                                  "that names it")
    return p




class FmuBlock(ModelExchangeEvents, Block):
    """A Functional Mock-up Unit (FMI 2.0/3.0; co-simulation or model exchange) as a block.

    Ports come from the model description (causality input/output), one port per scalar,
    per FMI 3.0 array, or per vector ``name[i]`` over a contiguous index range (naming
    rule, e.g. 0- or 1-based); units from
    the variables; input feedthrough and each output's ``depends`` (the inputs it reads at
    the same time) from ModelStructure dependencies. Co-simulation
    (kind cs): discrete block (base step or ``period``); output(t) sets the inputs and gets
    the outputs, update(t) calls doStep(t, period). Model exchange (kind me): continuous
    block with the FMU's continuous states, integrated by the engine's solver;
    derivatives(t) returns getDerivatives; the major output(t) (told from the solver-stage
    ones, see events.py) calls completedIntegratorStep and handles, before reading the
    outputs, time events, state events (sign change of an event indicator, located inside
    the step by the Illinois method on a re-run of the step with the engine's method, to
    ``event_tolerance``, and handled there) and changed discrete inputs. Input elements
    no connection drives are never written (the FMU keeps its start values; a ``start:``
    for them is written in initialization mode).
    After Discard/Error/Fatal only the calls FMI allows are made (see api.py). See
    docs/fmu.md.

    Inputs:
    Outputs:
    """

    type_name = "fmu"
    kernel = fmu_kernel.KERNEL
    sample_time = BASE
    initial_inputs = True    # the engine evaluates the drivers' outputs before initialize
    params = (
        Param("path", kind="str", default=REQUIRED,
              doc="a .fmu file, or an FMU source folder (built into <folder>/build/ if stale)"),
        Param("kind", kind="choice", default="auto", choices=("auto", "cs", "me"),
              doc="cs = co-simulation, me = model exchange; auto = cs if the FMU has it"),
        Param("fmi_version", kind="any", default="auto", doc="auto | 2 | 3: FMI version to use (or expect)"),
        Param("start", kind="any", default={}, doc="start values by FMU variable name, e.g. {kt: 0.3, mode: 1}"),
        Param("ports", kind="any", default={}, doc="block port -> FMU variable/vector name(s), e.g. {tau: motorR.tau}"),
        Param("feedthrough", kind="any", default={}, doc="override dependencies per input port, e.g. {command: false}"),
        Param("elements", kind="any", default={}, doc="element names of vector ports, e.g. {tau: [right, left]}"),
        Param("optional", kind="any", default=[], doc="inputs that may stay unconnected (keep their start value); true = all"),
        Param("instance_name", kind="str", default="", doc="FMI instance name (default: the block name)"),
        Param("period", kind="float", default=0.0, unit="s", low=0.0,
              doc="co-simulation communication step (0 = the base step)"),
        Param("log", kind="choice", default="warnings", choices=("warnings", "debug", "off"),
              doc="FMU logging into /log: warnings = messages of status warning or worse, "
                  "debug = all, off = instantiate with logging off"),
        Param("isolate", kind="choice", default="auto", choices=("auto", "none", "process"),
              doc="process = run the FMU in a child process (survives crashes; needed for "
                  "timeout); auto = the diagram's simulation.fmu_isolation or "
                  "cosim run --isolate-fmus, else none"),
        Param("timeout", kind="float", default=0.0, unit="s", low=0.0,
              doc="wall seconds per FMI call before the run fails (0 = none); implies "
                  "isolate: process"),
        Param("spin", kind="float", default=5e-5, unit="s", low=0.0,
              doc="isolate: process: how long each side spins on the shared-memory counter "
                  "before a blocking wait (0 = block at once)"),
        Param("limits", kind="choice", default="auto", choices=("auto", *limits.MODES),
              doc="inputs and start values outside the model description's min/max: warn "
                  "(once per element), fail, off; auto = the diagram's simulation.fmu_limits, "
                  "else warn"),
        Param("set_mode", kind="choice", default="multi", choices=("multi", "per_variable"),
              doc="multi = one fmiSet call per type; per_variable = one value reference "
                  "per call (for FMUs that mishandle multi-value calls)"),
        Param("event_tolerance", kind="float", default=1e-9, unit="s", low=0.0,
              doc="model exchange: width of the time bracket to which a state event is "
                  "located inside the step (Illinois method)"),
    )

    # ---- before the run ---------------------------------------------------------------
    def check(self) -> None:
        for pname in ("start", "ports", "feedthrough", "elements"):
            if not isinstance(getattr(self, pname), dict):
                raise ParameterError(f"expects a mapping, got {getattr(self, pname)!r}", pname)
        version = str(self.fmi_version).strip()
        version = {"2": "2.0", "2.0": "2.0", "3": "3.0", "3.0": "3.0"}.get(version, version)
        if version not in ("auto", "2.0", "3.0"):
            raise ParameterError(f"expects auto, 2 or 3, got {self.fmi_version!r}", "fmi_version")
        self._version = version
        spec = inspect_fmu(self._fmu_file(), self.kind, version)
        if spec.kind == "me" and self.period > 0:
            raise ParameterError("applies to co-simulation only (model exchange runs at every "
                                 "solver stage)", "period")
        self._rename_notes: list[str] = []
        ins, outs = map_ports(spec, self.ports, self.feedthrough, self._is_reserved,
                              self.elements, self.optional, self._rename_notes)
        self._spec: FmuSpec = spec
        self._in_maps, self._out_maps = ins, outs
        starts = resolve_starts(spec, self.start)
        self._starts = [(v, vals) for v, vals in starts if v.causality != "input"]
        self._input_starts = [(v, vals) for v, vals in starts if v.causality == "input"]
        self._start_problems = limits.start_problems(spec.label, starts)
        for hard, msg in self._start_problems:
            if hard or self.limits == "fail":
                raise ParameterError(msg, "start", hint="use one of the enumeration's items"
                                     if hard else "set a value inside the range, or limits: warn")
        self._inputs = tuple(m.port() for m in ins)
        self._outputs = tuple(m.port() for m in outs)
        if spec.kind == "cs":
            self.sample_time = self.period if self.period > 0 else BASE
            self.n_states = 0
        else:
            self.sample_time = CONTINUOUS
            self.n_states = int(spec.md.numberOfContinuousStates)

    @property
    def fmi(self) -> tuple[str, str]:
        """(kind, FMI version) of the checked FMU, e.g. ``("cs", "2.0")`` (for pictures)."""
        return self._spec.kind, str(self._spec.md.fmiVersion)

    def _fmu_file(self) -> Path:
        path = resolve_path(self.path)
        if path.is_dir() and is_source_folder(path):
            try:
                return ensure_built(path, None if self._version == "auto" else self._version)
            except BuildError as e:
                raise ParameterError(f"FMU source folder '{path.name}': {e}", "path") from e
        return path

    def _is_reserved(self, name: str) -> bool:
        return (name in RESERVED_NAMES or name.startswith("_") or hasattr(FmuBlock, name)
                or name in _PARAM_NAMES or name in ("name", "x", "ctx"))

    def port_specs(self):
        if not hasattr(self, "_inputs"):
            return self.inputs, self.outputs
        return self._inputs, self._outputs

    def state_names(self) -> list[str]:
        """Names of the FMU's continuous states (FMI 3.0 arrays expanded as name[k])."""
        if not hasattr(self, "_spec"):
            return []
        names = []
        for unknown in self._spec.md.derivatives:
            state = unknown.variable.derivative
            n = int(math.prod(state.shape)) if state.shape else 1
            names += [state.name] if n == 1 else [f"{state.name}[{k + 1}]" for k in range(n)]
        return names

    def structure(self) -> dict:
        """What an exporter needs (SSP): the .fmu file, its kind, each port's FMU variables
        in element order as (name, type) and the start values set (name, type, value)."""
        ports = {m.name: [(v.name, v.type) for v in m.variables]
                 for m in self._in_maps + self._out_maps}
        arrays = [m.name for m in self._in_maps + self._out_maps if m.size != len(m.variables)]
        starts = [(v.name, v.type, vals[0] if len(vals) == 1 else list(vals))
                  for v, vals in self._starts + self._input_starts]
        params = [(v.name, v.type) for v in self._spec.md.modelVariables
                  if v.causality == "parameter"]
        return {"file": self._spec.path, "kind": self._spec.kind, "ports": ports,
                "inputs": [m.name for m in self._in_maps], "arrays": arrays,
                "starts": starts, "parameters": params}

    def hint_for_port(self, name: str, want_input: bool) -> str | None:
        """Help text when a diagram uses a port this FMU block does not have.

        ``want_input``: the diagram connects INTO ``name``; else it reads FROM it.
        """
        if not hasattr(self, "_spec"):
            return None
        return port_hint(self._spec, self._in_maps, self._out_maps, name, want_input)

    # ---- life cycle -------------------------------------------------------------------
    def initialize(self, ctx) -> None:
        spec = self._spec
        self._ctx = ctx
        self._fmi = None
        self._unzip = None
        self._label = spec.label
        if spec.schema_problems:
            ctx.warn(f"{spec.label}: modelDescription.xml breaks the FMI schema "
                     f"({len(spec.schema_problems)} problems; first: {spec.schema_problems[0]})")
        name = self.instance_name or self.name
        self._live_key = (str(spec.path.resolve()), name)
        if _live.get(self._live_key):
            ctx.warn(f"{spec.label}: another live instance is also named {name!r}")
        _live[self._live_key] = _live.get(self._live_key, 0) + 1
        if self._isolated(ctx):
            self._start_host(ctx)
            return
        self._check_starts(ctx)
        given = getattr(self, "_given_unzip", None)
        try:
            self._unzip = Path(given) if given else unpack.acquire(
                spec.path, private=bool(spec.interface.canBeInstantiatedOnlyOncePerProcess))
            fmi = self._fmi = FmiInstance(spec, self._unzip, name, ctx.log)
            fmi.instantiate(self.log)
            per = self.set_mode == "per_variable"
            fmi.set_values(self._starts, per)
            t0 = self._t0 = float(ctx.extra.get("start_time", 0.0)) if ctx.extra else 0.0
            fmi.enter_initialization(t0)
            fmi.set_values(self._input_starts, per)
            fmi.set_values(self._initial_inputs(), per)
            self._prepare(ctx)
            fmi.exit_initialization()
            if spec.kind == "me":
                self._me_start(t0)
            self._pull(t0)
            self._fresh = True
            self._offer_kernel()
        except FmiCallError as e:
            hint = self._setup_hint(e)
            if getattr(e, "multi", False) and self.set_mode == "multi":
                hint = self._per_variable_hint() or hint
            self.terminate()
            raise DiagramError(Problem(f"{spec.label}: {e}", block=self.name,
                                       hint=hint)) from e
        except BlockError as e:            # a value exchange failed while initializing
            self.terminate()
            raise DiagramError(Problem(str(e), block=self.name)) from e
        except ParameterError:
            self.terminate()
            raise

    # ---- the accelerated mode (kernel.py) ------------------------------------------------
    def _offer_kernel(self) -> None:
        """The kernel form, if this instance has one: the interpreted methods stay."""
        self._kernel_why = kernel_data.refusal(self)
        if self._kernel_why is None:
            p, z, self._kernel_arrays = kernel_data.kernel_args(self, self._fmi)
            self.use_kernel(p, z, interpreted=False)

    def kernel_refusal(self) -> str | None:
        return getattr(self, "_kernel_why", None) or kernel_data.refusal(self)

    def kernel_check(self):
        data = self.kernel_data()
        return kernel_data.check(self, data[1]) if data else None

    def _check_starts(self, ctx) -> None:
        mode = self.limits if self.limits != "auto" else \
            (ctx.extra or {}).get("fmu_limits") or "warn"
        self._limit_mode = mode
        self._lim = ()
        for _, msg in self._start_problems:      # the hard ones failed in check()
            if mode == "fail":
                raise DiagramError(Problem(msg, block=self.name, hint="set a value inside "
                                           "the range, or simulation.fmu_limits: warn"))
            if mode == "warn":
                ctx.warn(msg)

    def _initial_inputs(self) -> list:
        """(variable, values) of the inputs whose elements are all driven (not NaN, see
        ports.UNDRIVEN) and valid for their type: the drivers' outputs at t0."""
        out = []
        for m in self._in_maps:
            lst, off = getattr(self, m.name, None), 0
            conv = input_converter(m.vtype, self._spec.fmi3) if m.vtype not in REAL_TYPES \
                else float
            for v, n in zip(m.variables, m.sizes):
                vals = list(lst[off:off + n]) if lst is not None else []
                off += n
                if len(vals) == n and all(x == x for x in vals):
                    b = limits.bounds(v)
                    if b is not None and not all(limits.inside(x, *b) for x in vals) and \
                            (b[2] is not None or self._limit_mode == "fail"):
                        continue                 # reported at the first evaluation
                    try:
                        out.append((v, [conv(x) for x in vals]))
                    except OutOfRange:
                        pass                     # reported at the first evaluation
        return out

    def _isolated(self, ctx) -> bool:
        mode = self.isolate
        if mode == "auto":
            mode = (ctx.extra or {}).get("fmu_isolation") or os.environ.get(ISOLATE_ENV) or "none"
        return mode == "process" or self.timeout > 0

    def _start_host(self, ctx) -> None:
        """isolate: process: the FMU runs in a child process (cosim.fmu.host); this block
        becomes its proxy (output/update/derivatives bound to the host's)."""
        from .host import Host

        spec = self._spec
        self._unzip = unpack.acquire(spec.path, private=True)
        try:
            host = self._host = Host(self, ctx, self._unzip, self.timeout, self.spin)
        except BaseException:
            self.terminate()
            raise
        self.output, self.update = host.output, host.update
        if spec.kind == "me":
            self.derivatives = host.derivatives

    def _per_variable_hint(self, inputs: list | None = None) -> str | None:
        """Once, after a multi-value fmiSet call failed at initialization: would the same
        set-up, one value reference per call, succeed? Tried in a fresh process (after
        Error or Fatal no further call may reach this FMU here)."""
        if getattr(self, "_probed", False):
            return None
        self._probed = True
        from .retry import per_variable_works

        ok = per_variable_works(self._spec, self.instance_name or self.name, self._starts,
                                self._input_starts, inputs or [], getattr(self, "_t0", 0.0))
        return ("the FMU accepted the same values written one value reference per call: "
                "add set_mode: per_variable to the block's params") if ok else None

    def _setup_hint(self, e: FmiCallError) -> str | None:
        if e.call == "loading":
            return "the binary may be built for another platform or need missing libraries"
        said = (e.fmu_message or "").lower()
        if "no module named" in said:
            return ("the FMU runs Python code that imports a module this Python lacks: "
                    "install it (pip install <module>)")
        if "Instantiate" in e.call and (not said or "guid" in said or "token" in said):
            return "the GUID/instantiationToken may not match the binary"
        if "Initialization" in e.call:
            return "check params.start (parameter values the FMU rejects)"
        return None

    def _prepare(self, ctx) -> None:
        """Value references, ctypes buffers and raw C functions for the per-step calls.

        Everything the per-step path passes is a ctypes object built here once: the
        component as c_void_p, (c_uint * n) value references, (c_double * n) buffers,
        c_size_t counts, and one c_double whose .value carries the time. The input calls
        are built at the first evaluation (:meth:`_bind_inputs`).
        """
        fmi = self._fmi
        p = fmi.p
        self._cv = c_void_p(fmi.c)
        self._tv = c_double(0.0)
        self._me = self._spec.kind == "me"
        self._pull_x = self._exchange(self._parts(self._out_maps), get=True)
        self._push_out = self._push_der = self._push_disc = ()
        self._nft = ()
        self._ended = False
        self._disc, self._disc_last = [], []
        self._undriven: dict[str, list[int]] = {}
        if not self._me:
            self._do_step = fmi.raw(f"{p}DoStep")
            self._hv = c_double(ctx.period)
            if fmi.fmi3:
                self._flags3 = [c_bool() for _ in range(3)] + [c_double()]
                self._step_args = (c_bool(True),) + tuple(byref(b) for b in self._flags3)
            else:
                self._step_args = (c_int(1),)
        else:
            nx = self._nx = self.state_count()
            nz = self._nz = int(self._spec.md.numberOfEventIndicators)
            self._nxv, self._nzv = c_size_t(nx), c_size_t(nz)
            self._xbuf = (c_double * nx)()
            self._dxbuf = (c_double * nx)()
            self._zbuf = (c_double * nz)()
            self._set_time = fmi.raw(f"{p}SetTime")
            self._set_states = fmi.raw(f"{p}SetContinuousStates")
            self._der_name = "fmi3GetContinuousStateDerivatives" if fmi.fmi3 else "fmi2GetDerivatives"
            self._get_der = fmi.raw(self._der_name)
            self._get_z = fmi.raw(f"{p}GetEventIndicators")
            self._cis = fmi.raw(f"{p}CompletedIntegratorStep")
            flag = c_bool if fmi.fmi3 else c_int
            self._cis_flags = (flag(), flag())
            self._cis_args = (flag(1), byref(self._cis_flags[0]), byref(self._cis_flags[1]))
            iface = self._spec.md.modelExchange
            self._needs_cis = bool(getattr(iface, "needsCompletedIntegratorStep", True))
            self._t_prev = None
            self._x_prev = [0.0] * nx
            self._z_prev = [0.0] * nz
            self._next_event = None
            self._updates = 0

    def _input_fill(self, m, given: dict) -> list[float]:
        """The start values of input port ``m``'s elements (``given``: id(variable) -> the
        values of params.start)."""
        return [float(x) for v in m.variables for x in (given.get(id(v)) or start_values(v))]

    def _bind_inputs(self) -> None:
        """First evaluation: input elements still NaN (ports.UNDRIVEN) are driven by no
        connection. They get their start values in the port list and are never written;
        the per-step set calls cover the FMU variables holding a driven element."""
        self._fresh = False
        given = {id(v): vals for v, vals in self._input_starts}
        driven: dict[str, list[bool]] = {}
        for m in self._in_maps:
            lst = getattr(self, m.name)
            fill = self._input_fill(m, given)
            idle = [k for k, x in enumerate(lst) if x != x]
            for k in idle:
                lst[k] = fill[k]
            if idle:
                self._undriven[m.name] = idle
            driven[m.name] = [k not in idle for k in range(m.size)]
        self._lim = limits.input_entries(self._in_maps, {m.name: getattr(self, m.name)
                                                         for m in self._in_maps},
                                         driven, self._limit_mode)
        per = self.set_mode == "per_variable"
        ins = [m for m in self._in_maps if any(driven[m.name])]
        if not self._me:
            self._push_out = self._exchange(self._parts(ins, driven), False, per)
            self._nft = tuple((getattr(self, m.name), list(getattr(self, m.name)))
                              for m in ins if not m.feedthrough)
        else:
            cont = [m for m in ins if not m.discrete]
            self._push_out = self._exchange(self._parts([m for m in cont if m.feedthrough],
                                                        driven), False, per)
            self._push_der = self._exchange(self._parts(cont, driven), False, per)
            self._cont = cont
            self._disc = [m for m in ins if m.discrete]
            self._push_disc = self._exchange(self._parts(self._disc, driven), False, per)
            self._disc_last = [list(getattr(self, m.name)) for m in self._disc]

    def _parts(self, maps, driven: dict | None = None) -> list[tuple]:
        """(type, value reference, port list, offset, count) per FMU variable of ``maps``
        (only those holding a driven element, if ``driven`` is given)."""
        out = []
        for m in maps:
            lst, off = getattr(self, m.name), 0
            for v, n in zip(m.variables, m.sizes):
                if driven is None or any(driven[m.name][off:off + n]):
                    out.append((m.vtype, v.valueReference, lst, off, n))
                off += n
        return out

    def _exchange(self, parts, get: bool, per_variable: bool = False) -> tuple:
        """Per call: (raw function, args, buffer, ((list, a, b, offset), ...), convert, name).

        One call per type (or per variable with ``per_variable``); a segment copies
        list[offset:offset + b - a] to buffer[a:b], offset -1 meaning the whole list."""
        fmi = self._fmi
        by_type: dict[str, list] = {}
        for part in parts:
            by_type.setdefault(part[0], []).append(part)
        calls = [[q] for ps in by_type.values() for q in ps] if per_variable \
            else list(by_type.values())
        out = []
        for ps in calls:
            vtype = ps[0][0]
            ctype, suffix = fmi.types[vtype]
            vrs = [q[1] for q in ps]
            n = sum(q[4] for q in ps)
            segs: list[list] = []
            b = 0
            for _, _, lst, off, k in ps:
                if segs and segs[-1][0] is lst and segs[-1][3] + segs[-1][2] - segs[-1][1] == off:
                    segs[-1][2] += k
                else:
                    segs.append([lst, b, b + k, off])
                b += k
            segs_t = tuple((lst, a, e, -1 if off == 0 and e - a == len(lst) else off)
                           for lst, a, e, off in segs)
            buf = (ctype * n)()
            name = f"{fmi.p}{'Get' if get else 'Set'}{suffix}"
            args = (self._cv, (c_uint * len(vrs))(*vrs), c_size_t(len(vrs)), buf)
            if fmi.fmi3:
                args += (c_size_t(n),)
            conv = None if vtype in REAL_TYPES else (float if get else
                                                     input_converter(vtype, fmi.fmi3))
            out.append((fmi.raw(name), args, buf, segs_t, conv, name))
        return tuple(out)

    def _fail(self, call: str, status: int, t: float, args: tuple = ()) -> BlockError:
        fmi = self._fmi
        e = fmi.error(call, status)
        tail = f" (FMU says: {e.fmu_message})" if e.fmu_message else ""
        if args and self.set_mode == "multi" and t == self._t0 and "Set" in call \
                and args[2].value > 1 and len(args[1]) == len(args[3]):
            hint = self._per_variable_hint([(call, list(args[1]), list(args[3]))])
            tail += f" (hint: {hint})" if hint else ""
        return BlockError(f"{self._label}: {call} returned {e.status_name} at t={t:.9g} s{tail}")

    def _push(self, exchanges, t: float) -> None:
        for fn, args, buf, segs, conv, name in exchanges:
            for lst, a, b, off in segs:
                if conv is None and off < 0:
                    buf[a:b] = lst
                else:
                    o = off if off > 0 else 0
                    try:
                        for k in range(b - a):
                            x = lst[o + k]
                            buf[a + k] = x if conv is None else conv(x)
                    except OutOfRange as e:
                        raise self._range_error(e, lst, o + k, t) from None
            st = fn(*args)
            if st > 1:
                raise self._fail(name, st, t, args)

    def _check_limits(self, t: float) -> None:
        """The bounded driven input elements (precomputed in _bind_inputs) against min/max."""
        for e in self._lim:
            x = e[0][e[1]]
            if not e[2] <= x <= e[3] or e[4] is not None and round(x) not in e[4]:
                self._limit_hit(e, t)

    def _limit_hit(self, e: tuple, t: float) -> None:
        msg = limits.input_message(self._label, e, t)
        if e[5] or self._limit_mode == "fail":
            raise BlockError(msg, port=e[6].name)
        self._ctx.warn(msg + " (warned once per element)")
        self._lim = tuple(x for x in self._lim if x is not e)

    def _range_error(self, e: OutOfRange, lst: list, k: int, t: float) -> BlockError:
        port = next((m for m in self._in_maps if getattr(self, m.name) is lst), None)
        where = f"input '{port.name}'" if port else "an input"
        if port is not None and port.size > 1:
            where += f" element {k}"
        var = f" (FMU variable {port.variables[0].name if port.size == 1 else port.label})" \
            if port else ""
        return BlockError(f"{self._label}: {where}{var} got {e.value!r} at t={t:.9g} s, "
                          f"outside the range of {e.vtype} ({e.allowed})", port=port and port.name)

    def _pull(self, t: float) -> None:
        for fn, args, buf, segs, conv, name in self._pull_x:
            st = fn(*args)
            if st > 1:
                raise self._fail(name, st, t)
            if conv is None:
                for lst, a, b, _ in segs:
                    lst[:] = buf[a:b]
            else:
                for lst, a, b, _ in segs:
                    lst[:] = [float(v) for v in buf[a:b]]

    # ---- per step: co-simulation and model exchange ------------------------------------
    def output(self, t: float) -> None:
        """CS: set the driven inputs, get the outputs. ME: also set time and states first."""
        if self._fresh:
            self._bind_inputs()
        if self._ended:
            if not self._me:
                self._pull(t)
            return
        if self._lim:
            self._check_limits(t)
        if self._me:
            if self._is_major(t):
                self._me_major(t)                # events of the step and at t (events.py)
                if self._ended:
                    return
            elif not self._in_step and self._disc_changed():
                self._set_point(t, self.x)       # same major point, a discrete input changed
                self._event(t, ["discrete input changed"])
            self._tv.value = t
            self._set_time(self._cv, self._tv)
            xb = self._xbuf
            xb[:] = self.x
            st = self._set_states(self._cv, xb, self._nxv)
            if st > 1:
                raise self._fail(self._fmi.p + "SetContinuousStates", st, t)
        self._push(self._push_out, t)
        for lst, seen in self._nft:
            seen[:] = lst
        self._pull(t)

    def update(self, t: float) -> None:
        """CS: doStep(t, period), after re-setting the inputs if a non-feedthrough one
        changed since output(t). ME: end-of-step event handling (see _me_update)."""
        if self._fresh:
            self._bind_inputs()
        if self._me:
            self._me_update(t)
            return
        if self._ended:
            return
        for lst, seen in self._nft:
            if lst != seen:
                if self._lim:
                    self._check_limits(t)
                self._push(self._push_out, t)
                break
        self._tv.value = t
        st = self._do_step(self._cv, self._tv, self._hv, *self._step_args)
        if st > 1:
            if st == 2 and not self._fmi.fmi3 and self._terminated2():
                self._fmi.mark(st)
                self._end_run(t, "fmi2DoStep returned fmi2Discard with fmi2Terminated")
            raise self._fail(self._fmi.p + "DoStep", st, t)
        if self._fmi.fmi3 and self._flags3[1].value:
            self._end_run(t, "fmi3DoStep set terminateSimulation")

    def _terminated2(self) -> bool:
        value = c_int(0)
        st = self._fmi.raw("fmi2GetBooleanStatus")(self._cv, c_int(3), byref(value))  # fmi2Terminated
        return st <= 1 and bool(value.value)

    def _end_run(self, t: float, what: str) -> None:
        """The FMU asked to end the simulation in update(t): a normal end. The run stops
        after the outputs at t + h (held: the FMU is not stepped any more)."""
        self._ended = True
        h = self._hv.value if not self._me else self._ctx.step
        msg = f"{self._label}: the FMU ended the simulation ({what}) at t={t:.9g} s{self._said()}"
        if self._ctx.stop is None:
            raise BlockError(msg)
        self._ctx.stop(msg, t + h)

    def derivatives(self, t: float):
        """ME: set time, states (self.x) and inputs; return getDerivatives."""
        if self._fresh:
            self._bind_inputs()
        if self._ended:
            return [0.0] * self._nx
        if self._in_step:
            self._stage_seen(t)
        cv = self._cv
        self._tv.value = t
        self._set_time(cv, self._tv)
        xb = self._xbuf
        xb[:] = self.x
        st = self._set_states(cv, xb, self._nxv)
        if st > 1:
            raise self._fail(self._fmi.p + "SetContinuousStates", st, t)
        self._push(self._push_der, t)
        st = self._get_der(cv, self._dxbuf, self._nxv)
        if st > 1:
            raise self._fail(self._der_name, st, t)
        return self._dxbuf[:]

    def _said(self) -> str:
        msg = self._fmi.last_message()
        return f" (FMU says: {msg})" if msg else ""

    # ---- the end ----------------------------------------------------------------------
    # ---- checkpoints (cosim.state) ------------------------------------------------------
    _SAVED = ("_ended", "_t_prev", "_x_prev", "_z_prev", "_next_event", "_updates", "_disc_last")

    def state_refusal(self) -> str | None:
        """Why a checkpoint cannot hold this block's state (None: it can)."""
        if self.isolate == "process" or self.timeout > 0:
            return (f"{self._spec.label} runs in a separate process (isolate: process or a "
                    f"timeout): checkpoints need it in-process (isolate: none)")
        return state_refusal(self._spec)

    def get_state(self) -> dict:
        """The FMU's serialized state and the event bookkeeping of this block."""
        if getattr(self, "_host", None) is not None:
            raise InputError(f"block '{self.name}': {self._spec.label} runs in a separate "
                             f"process: checkpoints need it in-process (hint: isolate: none)")
        return {"fmu": self._fmi.save_state(),
                **{a: getattr(self, a) for a in self._SAVED if hasattr(self, a)}}

    def set_state(self, state: dict) -> None:
        self._fmi.load_state(state["fmu"])
        for a in self._SAVED:
            if a in state:
                cur = getattr(self, a, None)
                if isinstance(cur, list):
                    cur[:] = state[a]
                else:
                    setattr(self, a, state[a])

    def terminate(self) -> None:
        fmi, self._fmi = getattr(self, "_fmi", None), None
        host, self._host = getattr(self, "_host", None), None
        try:
            if host is not None:
                host.close()
            if fmi is not None:
                if fmi.c and self._spec.kind == "me" and getattr(self, "_updates", 1) == 0 \
                        and (self._nz or self._disc or self._next_event is not None):
                    self._ctx.warn(f"{self._label}: update() was never called, so events of "
                                   "this model-exchange FMU were not handled")
                fmi.free()
        finally:
            if not getattr(self, "_given_unzip", None):
                unpack.release(getattr(self, "_unzip", None))
            self._unzip = None
            key = getattr(self, "_live_key", None)
            if key and _live.get(key):
                _live[key] -= 1
                if not _live[key]:
                    del _live[key]
                self._live_key = None


_PARAM_NAMES = frozenset(p.name for p in FmuBlock.params)
