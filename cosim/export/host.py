"""Run time of an exported FMU: the diagram (``host.json``: flat, self-contained) stepped by
the FMU's doStep, its inports written by fmi2SetReal and its outports read by fmi2GetReal.

Outputs follow the inputs at once (as the diagram's feedthrough does): a get after a set
computes the outputs at the current step again (outputs only, nothing advances); doStep
then moves the diagram ``H / step`` base steps with the inputs held."""
from __future__ import annotations

import copy
import json
from pathlib import Path

from ..block import CONTINUOUS, Block, Param, Port
from ..diagram import parse
from ..elaborate import elaborate
from ..errors import CosimError
from ..master import Simulation
from ..registry import default_registry
from .interface import INPORT_TYPE

HOST_FILE = "host.json"


class Inport(Block):
    """An exported diagram's inport: y = the value the FMU's importer set (held)."""

    type_name = INPORT_TYPE
    params = (Param("size", kind="int", default=1, low=1, doc="elements"),)
    outputs = (Port("y", size="size", doc="the input"),)
    sample_time = CONTINUOUS

    def check(self) -> None:
        self.value = [0.0] * self.size

    def port_specs(self):
        return (), (Port("y", size=self.size, doc="the input"),)

    def output(self, t: float) -> None:
        self.y[:] = self.value


def registry():
    return default_registry().extended({INPORT_TYPE: Inport})


class Host:
    """The exported diagram inside an FMU: variables by name, then start, do_step, finish."""

    def __init__(self, resources: str | Path):
        self.info = json.loads((Path(resources) / HOST_FILE).read_text(encoding="utf-8"))
        self.params = {n: p["value"] for n, p in self.info["parameters"].items()}
        self.inputs = {f"{p}[{i + 1}]": (p, i) for p, v in self.info["inports"].items()
                       for i in range(v["size"])}
        self.held = {p: [0.0] * v["size"] for p, v in self.info["inports"].items()}
        self.outputs = {}
        for o, v in self.info["outports"].items():
            n = len(v["indices"]) if v["indices"] is not None else v["size"]
            for i in range(n):
                self.outputs[f"{o}[{i + 1}]"] = (o, i)
        self.step = float(self.info["diagram"]["simulation"]["step"])
        self.sim: Simulation | None = None
        self.k = 0
        self.dirty = True

    # -- variables ----------------------------------------------------------------------
    def info_parameters(self) -> list[tuple[str, str]]:
        """(FMU name, Real or Integer) of each parameter."""
        return [(n, p["type"]) for n, p in self.info["parameters"].items()]

    def get_param(self, name):
        return self.params[name]

    def set_param(self, name, value) -> None:
        self.params[name] = value

    def get_input(self, name) -> float:
        p, i = self.inputs[name]
        return self.held[p][i]

    def set_input(self, name, value: float) -> None:
        p, i = self.inputs[name]
        self.held[p][i] = float(value)
        self.dirty = True

    def get_output(self, name) -> float:
        if self.sim is None:
            return 0.0
        if self.dirty:
            self._write_inputs()
            self.sim.steps(self.k, self.k + 1, self.k)   # outputs at step k only
            self.dirty = False
        o, i = self.outputs[name]
        buf, idx = self._out[o]
        return buf[idx[i]]

    # -- life cycle ---------------------------------------------------------------------
    def start(self) -> None:
        """Build the diagram with the parameters set, initialize it (at exit of the FMU's
        initialization mode)."""
        data = copy.deepcopy(self.info["diagram"])
        for name, p in self.info["parameters"].items():
            for target in p["targets"]:
                node = data["blocks"]
                for key in target[:-1]:
                    node = node[key]
                node[target[-1]] = self.params[name]
        model = elaborate(parse(data, {}, f"<{self.info['name']}>"), registry())
        self.sim = Simulation(model)
        self.h = self.sim.h
        self._in = {p: model.nodes[v["block"]].block for p, v in self.info["inports"].items()}
        self._out = {}
        for o, v in self.info["outports"].items():
            buf = self.sim.buffer(v["block"], v["port"])
            self._out[o] = (buf, v["indices"] if v["indices"] is not None else
                            list(range(len(buf))))
        self.sim.start()
        self.k = 0
        self.dirty = True

    def _write_inputs(self) -> None:
        for p, block in self._in.items():
            block.value[:] = self.held[p]

    def do_step(self, t: float, step: float) -> None:
        n = round(step / self.h)
        if n < 1 or abs(n * self.h - step) > 1e-9 * max(step, self.h):
            raise CosimError(f"communication step {step:g} s is not a whole number of the "
                             f"diagram's steps of {self.h:g} s")
        self._write_inputs()
        self.sim.steps(self.k, self.k + n, self.k + n)
        self.k += n
        self.dirty = True

    def finish(self) -> None:
        if self.sim is not None:
            self.sim.terminate()
