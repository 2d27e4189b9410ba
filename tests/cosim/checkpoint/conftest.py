"""Fixtures: the probe FMU of tests/cosim/fmu/probe built with its model descriptions
declaring canGetAndSetFMUstate/canSerializeFMUstate (the generic wrappers of fmus/common
save its state) and the DC motor FMU (declares neither), built once
per session; ``messages`` reads a trace's message bytes."""
from __future__ import annotations

import shutil
from pathlib import Path
from types import SimpleNamespace

import pytest

from cosim.fmu.build import build

ROOT = Path(__file__).resolve().parents[3]
COMMON = ROOT / "fmus" / "common"
PROBE = ROOT / "tests" / "cosim" / "fmu" / "probe"


@pytest.fixture(scope="session")
def probe(tmp_path_factory) -> SimpleNamespace:
    folder = tmp_path_factory.mktemp("ckpt_probe") / "probe"
    (folder / "sources").mkdir(parents=True)
    caps = {"modelDescription.xml": 'canGetAndSetFMUstate="true" canSerializeFMUstate="true"',
            "modelDescription.fmi3.xml":
                'canGetAndSetFMUState="true" canSerializeFMUState="true"'}
    for name, attrs in caps.items():   # the wrappers implement it; this copy declares it
        text = (PROBE / name).read_text()
        for kind in ("ModelExchange", "CoSimulation"):
            text = text.replace(f'<{kind} modelIdentifier="probe"',
                                f'<{kind} {attrs} modelIdentifier="probe"')
        (folder / name).write_text(text)
    for src in (PROBE / "probe.c", PROBE / "buildDescription.xml", COMMON / "model.h",
                COMMON / "fmi2_wrapper.c", COMMON / "fmi3_wrapper.c"):
        shutil.copyfile(src, folder / "sources" / src.name)
    fmu2, fmu3 = build(folder)
    return SimpleNamespace(fmu2=fmu2, fmu3=fmu3)


@pytest.fixture(scope="session")
def motor(tmp_path_factory) -> SimpleNamespace:
    top = tmp_path_factory.mktemp("ckpt_motor")
    shutil.copytree(ROOT / "fmus" / "dc_motor", top / "dc_motor",
                    ignore=shutil.ignore_patterns("build"))
    shutil.copytree(COMMON, top / "common")
    fmu2, fmu3 = build(top / "dc_motor")
    return SimpleNamespace(fmu2=fmu2, fmu3=fmu3)


@pytest.fixture
def messages():
    return read_messages


def read_messages(trace, t0_ns: int = 0) -> dict[str, list[tuple[int, bytes]]]:
    """Per topic: (log time, message bytes) of every message at or after ``t0_ns``, except
    the /log channel (it names the run)."""
    from mcap.reader import make_reader
    out: dict[str, list] = {}
    with open(trace, "rb") as f:
        for _, ch, m in make_reader(f).iter_messages(log_time_order=True):
            if m.log_time >= t0_ns and ch.topic != "/log":
                out.setdefault(ch.topic, []).append((m.log_time, bytes(m.data)))
    return out
