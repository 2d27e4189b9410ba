"""The cases of the study: controller x disturbance -> diagram, labels.

A case is one diagram of ``diagrams/paper/`` (``<controller>_<disturbance>.yaml``). The step
study is the sweep ``diagrams/sweeps/afc_step.yaml`` (:mod:`.step_study`).
"""
from __future__ import annotations

from dataclasses import dataclass
from importlib.resources import files
from pathlib import Path

from cosim import InputError

CONTROLLERS: dict[str, str] = {
    "rac": "RAC",
    "afc": "AFC",
    "rac_afc": "RAC-AFC",
    "rac_afc_kf": "RAC-AFC-KF",
    "rac_afc_delayed": "RAC-AFC (delayed AFC)",
    "rac_afc_measured": "RAC-AFC (measured AFC: K_t i, eq 30 filtered)",
}
DISTURBANCES: dict[str, str] = {
    "none": "no disturbance",
    "constant": "constant 0.1 N m",
    "harmonic": "1e4 sin t, 1e4 cos t N m",
    "harmonic2": "1e4 cos t, 1e4 sin(t + pi/2) N m",
    "harmonic_paper_scale": "0.24 sin t, 0.24 cos t N m (paper scale)",
}

QUICK_STOP_TIME = 10.0
"""Stop time of ``--cases quick`` unless ``--stop-time`` says otherwise [s]."""
def diagram_dir() -> Path:
    """The paper's diagrams as shipped with the package (``cosim/data/diagrams/paper``, read
    through :mod:`importlib.resources`; in a source checkout that folder links to
    ``diagrams/``). A wheel installs them as plain files, so a ``Path`` is returned."""
    return Path(str(files("cosim") / "data" / "diagrams" / "paper"))


@dataclass(frozen=True)
class Case:
    controller: str
    disturbance: str

    @property
    def name(self) -> str:
        return f"{self.controller}_{self.disturbance}"

    @property
    def controller_label(self) -> str:
        return CONTROLLERS[self.controller]

    @property
    def disturbance_label(self) -> str:
        return DISTURBANCES[self.disturbance]

    @property
    def label(self) -> str:
        return f"{self.controller_label}, {self.disturbance_label}"

    def diagram(self, folder: Path | None = None) -> Path:
        return (folder or diagram_dir()) / f"{self.name}.yaml"


ALL: tuple[Case, ...] = tuple(
    [Case(c, d) for c in CONTROLLERS
     for d in ("none", "constant", "harmonic", "harmonic_paper_scale")]
    + [Case("rac_afc", "harmonic2")])
BY_NAME: dict[str, Case] = {c.name: c for c in ALL}
QUICK_NAMES = ("rac_none", "rac_harmonic", "afc_none", "rac_afc_none", "rac_afc_harmonic",
               "rac_afc_delayed_none")


@dataclass(frozen=True)
class Selection:
    cases: tuple[Case, ...]
    stop_time: float | None      # None: each diagram's own stop time
    step_study: bool             # also run the AFC step-size sweep


def select(spec: str, stop_time: float | None = None) -> Selection:
    """``all``, ``quick`` or comma-separated case names; InputError naming a bad name."""
    spec = (spec or "all").strip()
    if spec == "all":
        return Selection(ALL, stop_time, True)
    if spec == "quick":
        return Selection(tuple(BY_NAME[n] for n in QUICK_NAMES),
                         QUICK_STOP_TIME if stop_time is None else stop_time, False)
    names = [n.strip() for n in spec.replace(" ", ",").split(",") if n.strip()]
    unknown = [n for n in names if n not in BY_NAME]
    if unknown or not names:
        raise InputError(f"unknown case {(unknown[0] if unknown else spec)!r}; cases: all, quick, "
                         + ", ".join(BY_NAME))
    seen: dict[str, Case] = {}
    for n in names:
        seen.setdefault(n, BY_NAME[n])
    return Selection(tuple(seen.values()), stop_time, False)
