"""A run's live view: the server (bound before the run, so a busy port is bad input), the
stream and the pacer added to the simulation as recorders, the server closed at the end."""
from __future__ import annotations

import sys

from ..diagram import SignalSpec
from ..master import Simulation
from ..model import Model
from ..recording.channels import channels_from_record
from .pacing import Pacer


class LiveSession:
    """``address`` (host, port) or None: no server; ``realtime``: pace at this factor.
    The channels are made and the server started here, before the run (a busy port is bad
    input before any trace exists); :meth:`attach` adds the recorders."""

    def __init__(self, model: Model, sim: Simulation, every: int,
                 address: tuple[str, int] | None, realtime: float | None = None):
        spec = model.spec
        self.sim = sim
        self.server = self.stream = None
        self.pacer = None if realtime is None else Pacer(spec.simulation.step, every, realtime)
        if address is None:
            return
        from .server import LiveServer
        from .stream import LiveStream
        if not spec.record.signals:
            spec.record.signals.append(SignalSpec(None))
        self.server = LiveServer(f"wmr-cosim {spec.name}")
        self.stream = LiveStream(self.server, channels_from_record(model, sim.schedule.out_buffers),
                                 int(round(spec.simulation.step * 1e9)), limited=realtime is None)
        self.server.start(*address)
        host = f"[{self.server.host}]" if ":" in self.server.host else self.server.host
        self.url = f"ws://{host}:{self.server.port}"
        print(f"cosim: live on {self.url} (Foxglove: Open connection > Foxglove WebSocket)",
              file=sys.stderr, flush=True)

    def attach(self) -> None:
        """Add the live stream and the pacer to the simulation (after the trace's recorder)."""
        for r in (self.stream, self.pacer):
            if r is not None:
                self.sim.add_recorder(r)

    def close(self) -> None:
        if self.server is not None:
            self.server.stop()
