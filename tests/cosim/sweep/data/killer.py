"""A test-only block: SIGKILLs its own process at time ``at`` when ``when == kill``
(a worker that dies mid-run, for the sweep tests)."""
import os
import signal

from cosim.block import BASE, Block, Param, Port


class Killer(Block):
    """y = u; kills its own process (SIGKILL) at t >= at when when == kill."""

    type_name = "sweep_test_killer"
    inputs = (Port("u", size=1, doc="passed through"),)
    outputs = (Port("y", size=1, doc="u"),)
    params = (
        Param("when", kind="float", default=0.0, doc="the value that kills"),
        Param("kill", kind="float", default=-1.0, doc="kill when this equals when"),
        Param("at", kind="float", default=0.5, unit="s", doc="time of the kill"),
    )
    sample_time = BASE

    def output(self, t):
        self.y[0] = self.u[0]

    def update(self, t):
        if self.kill == self.when and t >= self.at:
            os.kill(os.getpid(), signal.SIGKILL)
