"""``cosim fmu export DIAGRAM -o controller.fmu``: an FMI 2.0 co-simulation FMU whose inputs
are the diagram's inports (``pose_ref[1]`` ...), outputs its outports and parameters its
numeric parameters (``robot.m``, ``gains.kp[1]``); each doStep advances the diagram.

Route: Python-hosted through pythonfmu (the FMU runs the diagram with this package, so the
importing side needs Python with wmr-cosim installed). The accelerated mode compiles with
numba, not to C, so there is no standalone C code to wrap yet (docs/subsystems.md)."""
from __future__ import annotations

import copy
import json
import re
import shutil
import tempfile
from pathlib import Path

from ..diagram import parse
from ..elaborate import elaborate
from ..errors import DiagramError, Problem
from .host import HOST_FILE, registry
from .interface import build

SCRIPT = '''\
"""{description} (exported by wmr-cosim from {source})."""
from xml.etree.ElementTree import SubElement

from pythonfmu import Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu.default_experiment import DefaultExperiment

from cosim.export.host import Host


class {cls}(Fmi2Slave):
    author = "wmr-cosim"
    description = {description!r}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._host = h = Host(self.resources)
        for name, kind in h.info_parameters():
            var = Integer if kind == "Integer" else Real
            self.register_variable(var(name, causality=Fmi2Causality.parameter,
                                       variability=Fmi2Variability.fixed,
                                       getter=lambda n=name: h.get_param(n),
                                       setter=lambda v, n=name: h.set_param(n, v)))
        for name in h.inputs:
            self.register_variable(Real(name, causality=Fmi2Causality.input,
                                        getter=lambda n=name: h.get_input(n),
                                        setter=lambda v, n=name: h.set_input(n, v)))
        for name in h.outputs:
            self.register_variable(Real(name, causality=Fmi2Causality.output,
                                        getter=lambda n=name: h.get_output(n)))

        self.default_experiment = DefaultExperiment(start_time=0.0, step_size=h.step)

    def to_xml(self, *args, **kwargs):
        """pythonfmu's description, plus the InitialUnknowns FMI 2.0 wants for outputs."""
        root = super().to_xml(*args, **kwargs)
        outputs = root.find("ModelStructure/Outputs")
        if outputs is not None:
            initial = SubElement(root.find("ModelStructure"), "InitialUnknowns")
            for unknown in outputs:
                SubElement(initial, "Unknown", attrib=dict(unknown.attrib))
        return root

    def exit_initialization_mode(self):
        self._host.start()

    def do_step(self, current_time, step_size):
        self._host.do_step(current_time, step_size)
        return True

    def terminate(self):
        self._host.finish()
'''


def exported_interface(diagram: str | Path) -> dict:
    """The interface and host diagram, checked by elaborating it; outport sizes filled in."""
    info = build(diagram, registry())
    model = elaborate(parse(copy.deepcopy(info["diagram"]), {}, str(diagram)), registry())
    for o, v in info["outports"].items():
        v["size"] = model.nodes[v["block"]].out_sizes[v["port"]]
    return info


def export_fmu(diagram: str | Path, out: str | Path, force: bool = False) -> Path:
    """Build the FMU ``out`` for ``diagram`` (refused if ``out`` exists, unless ``force``)."""
    out = Path(out)
    if out.exists() and not force:
        raise DiagramError(Problem(f"{out} exists", hint="give another -o or add --force"))
    try:
        from pythonfmu.builder import FmuBuilder
    except ImportError:
        raise DiagramError(Problem("cosim fmu export needs pythonfmu",
                                   hint="pip install 'pythonfmu>=0.7'")) from None
    info = exported_interface(diagram)
    cls = re.sub(r"\W", "_", out.stem)
    if not re.match(r"[A-Za-z_]", cls):
        cls = "fmu_" + cls
    with tempfile.TemporaryDirectory(prefix="cosim-fmu-") as tmp:
        work = Path(tmp)
        script = work / f"{cls}.py"
        script.write_text(SCRIPT.format(cls=cls, description=info["description"].strip()
                                        or f"diagram {info['name']}",
                                        source=Path(diagram).name), encoding="utf-8")
        (work / HOST_FILE).write_text(json.dumps(info, indent=1),
                                      encoding="utf-8")
        built = FmuBuilder.build_FMU(script, dest=work / "out", project_files=[work / HOST_FILE])
        out.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, out)
    return out
