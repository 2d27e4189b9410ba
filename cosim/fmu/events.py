"""Model exchange: events located inside the step and handled before the step's outputs.

The engine integrates the FMU's continuous states (self.x) with its fixed-step Runge-Kutta
solver from t_prev to t = t_prev + h. The block finds which method that is from the stage
times of the ``derivatives`` calls in the step (euler, rk4, bs3 each have their own nodes
c), and so tells the **major** ``output(t)`` (the first after the step's last stage) from
the solver-stage ones. There, before any output is read, the block

1. sets t, x(t) and reads the event indicators z(t);
2. if some z changed sign since t_prev (a state event), or a time event falls inside
   (t_prev, t), re-runs the step itself from (t_prev, x_prev) as one step of the same
   method with the step size s - t_prev (continuous inputs interpolated linearly between
   their values at t_prev and t), and finds the earliest crossing time s by the Illinois
   method (regula falsi with halving, bisection fallback) until the bracket is within
   ``event_tolerance`` seconds; it steps to the bracket's end past the crossing, runs
   one event iteration there (enterEventMode, discrete inputs, newDiscreteStates /
   updateDiscreteStates until settled, enterContinuousTimeMode, new x), continues with one
   step of the method to t (looking for further events on the way) and writes the result
   to self.x;
3. calls completedIntegratorStep (if the FMU needs it), which may request a step event;
4. on a step event, a time event at t (t >= nextEventTime) or a changed discrete input,
   runs one event iteration at t;

then sets the inputs and reads the outputs, which therefore show the effect of an event or
a discrete input in the same step, as in co-simulation. ``update(t)`` only records the step's
start point; if no major output at t was seen (a caller that steps the block by hand without
``derivatives``, or an unknown method), it handles the events at t as above (with the
crossing located on the linear interpolation of the states, handled at t).
"""
from __future__ import annotations

from ..errors import BlockError
from ..solvers import METHODS, make_stepper
from .api import FmiCallError, FmiTerminate

MAX_EVENTS_PER_STEP = 100


def _crossed(zp: float, zc: float) -> bool:
    return zp * zc < 0.0 or (zc == 0.0 and zp != 0.0)


class ModelExchangeEvents:
    """Mixin of FmuBlock: the model-exchange part of the life cycle (see module doc)."""

    def _me_start(self, t0: float) -> None:
        """After exitInitializationMode: event iteration, continuous-time mode, x0, z0."""
        fmi = self._fmi
        _, self._next_event = fmi.update_discrete_states()
        fmi.call(f"{fmi.p}EnterContinuousTimeMode", fmi.c)
        self._read_states_and_indicators()
        self._t_prev = t0
        self._done_t = None          # time of the last major point handled
        self._in_step = False        # between update(t_prev) and the major output(t)
        self._stage_c: list[float] = []
        self._tab = None             # the engine's method, once recognised
        self._u_prev: list[list] = []
        self._cont: list = []

    def _read_states_and_indicators(self) -> None:
        fmi = self._fmi
        if self._nx:
            fmi.call(f"{fmi.p}GetContinuousStates", fmi.c, self._xbuf, self._nx)
            self.x[:] = self._xbuf[:]
        if self._nz:
            fmi.call(f"{fmi.p}GetEventIndicators", fmi.c, self._zbuf, self._nz)
            self._z_prev[:] = self._zbuf[:]
        self._x_prev[:] = self.x

    def _set_point(self, t: float, x) -> None:
        self._tv.value = t
        self._set_time(self._cv, self._tv)
        self._xbuf[:] = x
        st = self._set_states(self._cv, self._xbuf, self._nxv)
        if st > 1:
            raise self._fail(self._fmi.p + "SetContinuousStates", st, t)

    def _indicators(self, t: float) -> list:
        st = self._get_z(self._cv, self._zbuf, self._nzv)
        if st > 1:
            raise self._fail(self._fmi.p + "GetEventIndicators", st, t)
        return self._zbuf[:]

    # ---- which output call is the major one --------------------------------------------
    def _stage_seen(self, t: float) -> None:
        """derivatives(t) inside the step: remember its node c = (t - t_prev) / h."""
        if self._in_step:
            self._stage_c.append((t - self._t_prev) / self._ctx.step)

    def _is_major(self, t: float) -> bool:
        if not self._in_step:
            return self._done_t is None or t != self._done_t
        c = self._stage_c
        if not c:
            return t > self._t_prev           # stepped by hand: x is already at t
        if abs((t - self._t_prev) / self._ctx.step - 1.0) > 1e-9:
            return False                      # a stage inside the step
        for tab in METHODS.values():
            if len(tab.c) == len(c) and all(abs(a - b) < 1e-9 for a, b in zip(tab.c, c)):
                self._tab = tab
                return True
        return False

    # ---- the major point ---------------------------------------------------------------
    def _me_major(self, t: float) -> None:
        """The step (t_prev, t] is done: events inside it, then those at t (module doc)."""
        self._in_step = False
        self._stage_c = []
        self._done_t = t
        self._updates += 1
        p = self._fmi.p
        reasons: list[str] = []
        t0 = self._t_prev
        if t > t0:
            if self._tab is not None and self._u_prev is not None:
                self._inside(t0, t)
            elif self._nz:
                self._set_point(t, self.x)
                self._push(self._push_der, t)
                zc = self._indicators(t)
                crossed = [k for k in range(self._nz) if _crossed(self._z_prev[k], zc[k])]
                if crossed:
                    reasons.append(self._locate_linear(t, crossed))
        self._set_point(t, self.x)
        self._push(self._push_der, t)
        if t > t0 and self._needs_cis:
            st = self._cis(self._cv, *self._cis_args)
            if st > 1:
                raise self._fail(p + "CompletedIntegratorStep", st, t)
            enter, term = self._cis_flags
            if term.value:
                self._end_run(t, f"{p}CompletedIntegratorStep set terminateSimulation")
                return
            if enter.value:
                reasons.append("step event")
        nxt = self._next_event
        if nxt is not None and t >= nxt - 1e-9 * max(1.0, abs(nxt)):
            reasons.append(f"time event at t={nxt:.9g} s")
        if self._disc_changed():
            reasons.append("discrete input changed")
        if reasons:
            self._event(t, reasons)
        else:
            if self._nz:
                self._z_prev[:] = self._indicators(t)
            self._x_prev[:] = self.x

    def _disc_changed(self) -> bool:
        return bool(self._disc) and any(getattr(self, m.name) != last
                                        for m, last in zip(self._disc, self._disc_last))

    def _me_update(self, t: float) -> None:
        """update(t): the start of the next step (and the events at t if output(t) did not
        see them, see the module doc)."""
        if self._ended:
            return
        if self._done_t != t:
            self._me_major(t)
            self._pull(t)
        elif self._disc_changed():              # changed after output(t) (a later driver)
            self._set_point(t, self.x)
            self._event(t, ["discrete input changed"])
        self._t_prev = t
        self._x_prev[:] = self.x
        self._u_prev = [list(getattr(self, m.name)) for m in self._cont]
        self._in_step = True
        self._stage_c = []

    # ---- events inside the step ----------------------------------------------------------
    def _rk(self, ts: float, xs: list, s: float, t0: float, t1: float) -> list:
        """One step of the engine's method from (ts, xs) to s; continuous inputs linear
        between their values at t0 (self._u_prev) and t1 (the port lists)."""
        x = list(xs)
        if s > ts:
            make_stepper(self._tab, [x], [lambda tj: self._f(tj, x, t0, t1)],
                         lambda tj: None)(ts, s - ts)
        return x

    def _f(self, t: float, x: list, t0: float, t1: float) -> list:
        self._set_point(t, x)
        if self._cont:
            w = (t - t0) / (t1 - t0)
            saved = []
            for m, u0 in zip(self._cont, self._u_prev):
                lst = getattr(self, m.name)
                saved.append((lst, lst[:]))
                lst[:] = [a + w * (b - a) for a, b in zip(u0, lst)]
            try:
                self._push(self._push_der, t)
            finally:
                for lst, old in saved:
                    lst[:] = old
        else:
            self._push(self._push_der, t)
        st = self._get_der(self._cv, self._dxbuf, self._nxv)
        if st > 1:
            raise self._fail(self._der_name, st, t)
        return self._dxbuf[:]

    def _z_at(self, ts: float, xs: list, s: float, t0: float, t1: float) -> list:
        x = self._rk(ts, xs, s, t0, t1)
        self._set_point(s, x)
        return self._indicators(s)

    def _inside(self, t0: float, t: float) -> None:
        """Locate and handle the state and time events of (t0, t); self.x ends at t."""
        tol = self.event_tolerance
        ts, xs, zs = t0, list(self._x_prev), list(self._z_prev)
        x_end = list(self.x)                     # the engine's step: used if nothing happens
        for _ in range(MAX_EVENTS_PER_STEP):
            te, why = None, []
            if self._nz:
                self._set_point(t, x_end)
                zc = self._indicators(t)
                crossed = [k for k in range(self._nz) if _crossed(zs[k], zc[k])]
                if crossed:
                    te, which = t, []
                    for k in crossed:
                        tk = self._illinois(k, ts, xs, zs[k], t, zc[k], t0, t, tol)
                        if tk < te - tol:
                            te, which = tk, [k]
                        elif tk <= te + tol:
                            te, which = min(te, tk), which + [k]
                    why.append(f"state event at t={te:.9g} s")
                    if self._ctx.log:
                        self._ctx.log("info", f"{self._label}: state event: event indicator "
                                      f"{', '.join(map(str, which))} crossed zero at "
                                      f"t={te:.9g} s (located in the step [{t0:.9g}, {t:.9g}] s "
                                      f"to {tol:.3g} s; handled there)")
            nxt = self._next_event
            if nxt is not None and ts < nxt < t - 1e-9 * max(1.0, abs(nxt)) \
                    and (te is None or nxt < te):
                te, why = nxt, [f"time event at t={nxt:.9g} s"]
            if te is None or te >= t:
                self.x[:] = x_end
                return
            xe = self._rk(ts, xs, te, t0, t)
            self._set_point(te, xe)
            self._event(te, why)                 # new x, z in self.x, self._z_prev
            ts, xs, zs = te, list(self.x), list(self._z_prev)
            x_end = self._rk(ts, xs, t, t0, t)
        raise BlockError(f"{self._label}: more than {MAX_EVENTS_PER_STEP} events in the step "
                         f"[{t0:.9g}, {t:.9g}] s (chattering?)")

    def _illinois(self, k: int, a: float, xs: list, fa: float, b: float, fb: float,
                  t0: float, t1: float, tol: float) -> float:
        """Crossing time of indicator k on (a, b]: the bracket's end past the crossing once
        the bracket is within tol (Illinois, with bisection when it stalls)."""
        ts, sa = a, fa
        side = 0
        for _ in range(200):
            if b - a <= tol:
                break
            width = b - a
            c = (a * fb - b * fa) / (fb - fa) if fb != fa else 0.5 * (a + b)
            if not a < c < b:
                c = 0.5 * (a + b)
            fc = self._z_at(ts, xs, c, t0, t1)[k]
            if _crossed(sa, fc):                 # the crossing is in (a, c]
                b, fb = c, fc
                if side == -1:
                    fa *= 0.5
                side = -1
            else:
                a, fa = c, fc
                if side == 1:
                    fb *= 0.5
                side = 1
            if b - a > 0.5 * width:              # stalled: one bisection step
                m = 0.5 * (a + b)
                fm = self._z_at(ts, xs, m, t0, t1)[k]
                if _crossed(sa, fm):
                    b, fb = m, fm
                else:
                    a, fa = m, fm
                side = 0
        return b

    def _locate_linear(self, t: float, crossed: list[int]) -> str:
        """Without the engine's method: bisection on the linear interpolation of the states;
        the event is handled at t (end of the step)."""
        t0, x0, x1 = self._t_prev, list(self._x_prev), list(self.x)
        lo, hi, zlo = t0, t, list(self._z_prev)
        for _ in range(200):
            if hi - lo <= self.event_tolerance:
                break
            mid = 0.5 * (lo + hi)
            s = (mid - t0) / (t - t0)
            self._set_point(mid, [a + s * (b - a) for a, b in zip(x0, x1)])
            zm = self._indicators(mid)
            if any(_crossed(zlo[k], zm[k]) for k in crossed):
                hi = mid
            else:
                lo, zlo = mid, zm
        self._set_point(t, x1)
        which = ", ".join(str(k) for k in crossed)
        if self._ctx.log:
            self._ctx.log("info", f"{self._label}: state event: event indicator {which} crossed "
                          f"zero at t={hi:.9g} s (located in the step [{t0:.9g}, {t:.9g}] s; "
                          f"handled at t={t:.9g} s)")
        return f"state event at t={hi:.9g} s"

    def _event(self, t: float, reasons: list[str]) -> None:
        fmi, p = self._fmi, self._fmi.p
        try:
            fmi.call(f"{p}EnterEventMode", fmi.c)
            if self._disc:
                self._push(self._push_disc, t)
                self._disc_last = [list(getattr(self, m.name)) for m in self._disc]
            _, self._next_event = fmi.update_discrete_states()
            fmi.call(f"{p}EnterContinuousTimeMode", fmi.c)
            self._read_states_and_indicators()
        except FmiTerminate as e:
            self._pull(t)
            self._end_run(t, f"{e.call} set terminateSimulation")
        except FmiCallError as e:
            raise BlockError(f"{self._label}: {e} at t={t:.9g} s") from e
        self._pull(t)
        if self._ctx.log:
            self._ctx.log("debug", f"{self._label}: event at t={t:.9g} s: {'; '.join(reasons)}")
