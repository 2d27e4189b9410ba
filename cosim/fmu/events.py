"""Model exchange at the end of each accepted step: events and completedIntegratorStep.

The engine integrates the FMU's continuous states (self.x) with its fixed-step solver and
calls ``update(t)`` once per major step; there the block

1. sets t, x(t) and the inputs, and reads the event indicators z(t);
2. if some z changed sign since the previous major step (a state event), locates the
   crossing by bisection on the linear interpolation of the states between the two steps
   (the FMU evaluates z at the interpolated points) and logs it (level info);
3. calls completedIntegratorStep (if the FMU needs it), which may request an event;
4. on a state, step or time event (t >= nextEventTime) or a changed discrete input, runs one
   event iteration: enterEventMode, set the discrete inputs, newDiscreteStates /
   updateDiscreteStates until settled, enterContinuousTimeMode, and re-reads x (if the FMU
   changed it), z and the outputs.

Events are handled at the end of the step in which they occur (at most one step late); the
located time is reported, the engine's state is not rewound.
"""
from __future__ import annotations

from ..errors import BlockError
from .api import FmiCallError, FmiTerminate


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

    def _indicators(self, t: float) -> None:
        st = self._get_z(self._cv, self._zbuf, self._nzv)
        if st > 1:
            raise self._fail(self._fmi.p + "GetEventIndicators", st, t)

    def _me_update(self, t: float) -> None:
        """End of the accepted step (t_prev, t]: locate state events, completedIntegratorStep,
        then one event iteration for state, step and time events and changed discrete inputs."""
        if self._ended:
            return
        p = self._fmi.p
        self._updates += 1
        self._set_point(t, self.x)
        self._push(self._push_der, t)
        reasons = []
        if self._nz:
            self._indicators(t)
            if self._t_prev is not None:
                zp, zc = self._z_prev, self._zbuf[:]
                crossed = [k for k in range(self._nz) if _crossed(zp[k], zc[k])]
                if crossed:
                    reasons.append(self._locate(t, crossed))
        if self._t_prev is not None and self._needs_cis:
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
        if self._disc and any(getattr(self, m.name) != last
                              for m, last in zip(self._disc, self._disc_last)):
            reasons.append("discrete input changed")
        if reasons:
            self._event(t, reasons)
        elif self._nz:
            self._z_prev[:] = self._zbuf[:]
        self._t_prev = t
        self._x_prev[:] = self.x

    def _locate(self, t: float, crossed: list[int]) -> str:
        """Bisection for the crossing time on the linear interpolation of the states."""
        t0, x0, x1 = self._t_prev, list(self._x_prev), list(self.x)
        lo, hi, zlo = t0, t, list(self._z_prev)
        for _ in range(60):
            if hi - lo <= 1e-12 * max(1.0, abs(t)):
                break
            mid = 0.5 * (lo + hi)
            s = (mid - t0) / (t - t0)
            self._set_point(mid, [a + s * (b - a) for a, b in zip(x0, x1)])
            self._indicators(mid)
            zm = self._zbuf[:]
            if any(_crossed(zlo[k], zm[k]) for k in crossed):
                hi = mid
            else:
                lo, zlo = mid, zm
        self._set_point(t, x1)
        self._indicators(t)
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
