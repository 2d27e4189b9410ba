"""SSP 1.0: export a diagram of FMUs, validate the .ssd against the official schema, import
it back (same trace), run a package directly, and refuse bad packages in one line."""
from __future__ import annotations

import io
import re
import zipfile
from pathlib import Path

import numpy as np
import pytest
import yaml

from cosim.cli import main
from cosim.recording import read_signals
from cosim.ssp.model import SSD_NAME, validate

ROOT = Path(__file__).resolve().parents[3]
ALL_FMU = ROOT / "diagrams" / "fmu" / "robot_all_fmu.yaml"


@pytest.fixture(scope="module")
def package(tmp_path_factory):
    out = tmp_path_factory.mktemp("ssp") / "robot.ssp"
    assert main(["ssp", "export", str(ALL_FMU), "-o", str(out)]) == 0
    return out


def _ssd(package: Path) -> bytes:
    with zipfile.ZipFile(package) as z:
        return z.read(SSD_NAME)


def _with_ssd(package: Path, out: Path, ssd: bytes, drop: str | None = None) -> Path:
    with zipfile.ZipFile(package) as src, zipfile.ZipFile(out, "w") as dst:
        for name in src.namelist():
            if name != drop:
                dst.writestr(name, ssd if name == SSD_NAME else src.read(name))
    return out


def test_export_is_valid_ssp_and_deterministic(package, tmp_path):
    ssd = _ssd(package)
    assert validate(ssd, SSD_NAME) == []
    with zipfile.ZipFile(package) as z:
        assert sorted(z.namelist()) == [SSD_NAME, "resources/motor.fmu", "resources/plant.fmu"]
    text = ssd.decode()
    for bit in ('startElement="motor" startConnector="tau[1]" endElement="plant" '
                'endConnector="torque[1]"', '<ssv:Parameter name="kt">',
                '<ssv:Real value="0.3"/>', '<ssv:Integer value="4"/>', 'stopTime="2.0"'):
        assert bit in text, bit
    assert text.count("<ssd:Connection ") == 4          # two 2-element ports, each way
    again = tmp_path / "again.ssp"
    assert main(["ssp", "export", str(ALL_FMU), "-o", str(again)]) == 0
    assert again.read_bytes() == package.read_bytes()   # byte for byte


def test_schema_rejects_what_ssp_forbids():
    bad = _ssd_text().replace('kind="input"', 'kind="sideways"', 1).encode()
    problems = validate(bad, SSD_NAME)
    assert problems and "sideways" in problems[0].message and problems[0].where.line > 1


def _ssd_text() -> str:
    from cosim.ssp.model import Component, Connector, System, to_ssd
    return to_ssd(System("s", [Component("a", "resources/a.fmu",
                                         connectors=[Connector("u", "input", "Real")])])).decode()


def test_import_round_trip_gives_the_same_trace(package, tmp_path, capsys):
    out = tmp_path / "imported.yaml"
    assert main(["ssp", "import", str(package), "-o", str(out)]) == 0
    data = yaml.safe_load(out.read_text())
    assert data["connections"] == ["motor.tau -> plant.torque", "plant.wheel_speed -> motor.omega"]
    assert data["blocks"]["motor"]["params"]["start"] == {"kt": 0.3, "command[1]": 2.0,
                                                         "command[2]": 1.5}
    assert data["blocks"]["plant"]["params"]["start"] == {"m": 35.0, "n_substeps": 4}
    assert (tmp_path / "imported_fmus" / "motor.fmu").is_file()
    traces = {}
    for key, diagram in (("flat", ALL_FMU), ("imported", out), ("ssp", package)):
        traces[key] = tmp_path / f"{key}.mcap"
        assert main(["run", str(diagram), "-o", str(traces[key]), "--quiet",
                     "--set", "record.signals=all"]) == 0
    sig = {k: read_signals(str(v), None) for k, v in traces.items()}
    assert set(sig["flat"]) == set(sig["imported"]) == set(sig["ssp"])
    for topic, s in sig["flat"].items():
        for other in ("imported", "ssp"):
            for f, col in s.fields.items():
                assert np.array_equal(col, sig[other][topic][f]), (other, topic, f)
    assert sig["flat"]["/plant/pose"]["x"][-1] > 0.1            # it moved
    # refuses to overwrite what it wrote
    assert main(["ssp", "import", str(package), "-o", str(out)]) == 2
    assert "exists" in capsys.readouterr().err


def _bad(tmp_path, package, case) -> Path:
    text = _ssd(package).decode()
    p = tmp_path / "bad.ssp"
    if case == "missing fmu":
        return _with_ssd(package, p, text.encode(), drop="resources/plant.fmu")
    if case == "malformed ssd":
        return _with_ssd(package, p, text.replace("</ssd:Elements>", "").encode())
    if case == "unknown connector type":
        return _with_ssd(package, p, text.replace("<ssc:Real/>", "<ssc:Binary/>", 1).encode())
    if case == "not a zip":
        p.write_bytes(b"not a zip")
        return p
    if case == "no ssd":
        with zipfile.ZipFile(p, "w") as z:
            z.writestr("other.txt", "x")
        return p
    if case == "unknown connector in connection":
        return _with_ssd(package, p, text.replace('endConnector="torque[1]"',
                                                  'endConnector="torq[1]"').encode())
    raise AssertionError(case)


@pytest.mark.parametrize("case,pattern", [
    ("missing fmu", r"bad.ssp!SystemStructure.ssd:\d+:\d+: error: component 'plant': FMU "
                    r"'resources/plant.fmu' is not in the package"),
    ("malformed ssd", r"bad.ssp!SystemStructure.ssd:\d+:\d+: error: malformed XML"),
    ("unknown connector type", r"bad.ssp!SystemStructure.ssd:\d+:\d+: error: component 'motor': "
                               r"connector 'command\[1\]' has type 'Binary'"),
    ("not a zip", r"bad.ssp: error: .*not an SSP package"),
    ("no ssd", r"bad.ssp: error: the package has no SystemStructure.ssd"),
    ("unknown connector in connection", r"SystemStructure.ssd:\d+:\d+: error: connection "
                                        r"plant.torq\[1\]: 'plant' has no input or output"),
])
def test_bad_packages_one_line_exit_2(tmp_path, package, capsys, case, pattern):
    bad = _bad(tmp_path, package, case)
    for argv in (["ssp", "import", str(bad), "-o", str(tmp_path / "d.yaml")],
                 ["run", str(bad), "-o", str(tmp_path / "t.mcap"), "--quiet"]):
        code = main(argv)
        err = capsys.readouterr().err
        assert code == 2, err
        assert "Traceback" not in err
        assert len(err.strip().splitlines()) == 1, err
        assert re.search(pattern, err), err


def test_python_blocks_are_refused_naming_them(tmp_path, capsys):
    code = main(["ssp", "export", str(ROOT / "diagrams" / "demo.yaml"), "-o",
                 str(tmp_path / "x.ssp")])
    err = capsys.readouterr().err
    assert code == 2
    assert re.search(r"demo.yaml:\d+:\d+: error: block 'ref': cannot export as SSP: 5 blocks "
                     r"are not an FMU: ref \(step\), err \(sum\), pd \(transfer_fn\), sat "
                     r"\(saturation\), plant \(transfer_fn\)", err), err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x.ssp").exists()
