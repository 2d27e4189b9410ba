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
    """``address`` (host, port) or None: no server; ``realtime``: pace at this factor."""

    def __init__(self, model: Model, address: tuple[str, int] | None,
                 realtime: float | None = None):
        self.model = model
        self.realtime = realtime
        self.server = None
        self.stream = None
        if address is not None:
            from .server import LiveServer
            self.server = LiveServer(address[0], address[1], f"wmr-cosim {model.spec.name}")
            host = f"[{self.server.host}]" if ":" in self.server.host else self.server.host
            self.url = f"ws://{host}:{self.server.port}"
            print(f"cosim: live on {self.url} (Foxglove: Open connection > Foxglove WebSocket)",
                  file=sys.stderr, flush=True)

    def attach(self, sim: Simulation, every: int) -> None:
        """Add the live stream and the pacer to ``sim`` (after the trace's recorder)."""
        spec = self.model.spec
        if self.server is not None:
            from .stream import LiveStream
            if not spec.record.signals:
                spec.record.signals.append(SignalSpec(None))
            channels = channels_from_record(self.model, sim.schedule.out_buffers)
            self.stream = LiveStream(self.server, channels, int(round(spec.simulation.step * 1e9)),
                                     limited=self.realtime is None)
            sim.add_recorder(self.stream)
        if self.realtime is not None:
            sim.add_recorder(Pacer(spec.simulation.step, every, self.realtime))

    def close(self) -> None:
        if self.server is not None:
            self.server.stop()
