"""Every FMU fault gives one clear error naming the FMU and the call, and frees the FMU."""
from __future__ import annotations

import pytest

from cosim.errors import BlockError, DiagramError, ParameterError
from cosim.fmu import unpack
from cosim.fmu.block import FmuBlock
from cosim.testing import harness

from fmu_helpers import rewrite_fmu, write_fmu

PROBE_XML = ('<?xml version="1.0"?><fmiModelDescription fmiVersion="2.0" modelName="p" '
             'guid="{1}"><CoSimulation modelIdentifier="p"/><ModelVariables/>'
             '<ModelStructure/></fmiModelDescription>')


def setup_error(path, **params) -> ParameterError:
    with pytest.raises(ParameterError) as e:
        harness(FmuBlock, {"path": str(path), **params})
    return e.value


# ---- set-up problems: ParameterError(param, hint) naming the FMU ---------------------------
def test_missing_file(tmp_path):
    e = setup_error(tmp_path / "nope.fmu")
    assert str(e).startswith("FMU 'nope.fmu': no such file") and e.param == "path"
    assert "YAML file" in e.hint and "resolved to" in str(e)


def test_not_a_zip(tmp_path):
    (tmp_path / "junk.fmu").write_text("this is not a zip archive")
    e = setup_error(tmp_path / "junk.fmu")
    assert "FMU 'junk.fmu': is not an FMU: not a ZIP archive" in str(e)


@pytest.mark.parametrize("entry", ["../evil.txt", "/tmp/evil.txt", "sub\\..\\..\\evil.txt",
                                   "resources/../../evil.txt"])
def test_zip_slip_is_refused_before_extracting(tmp_path, entry):
    fmu = write_fmu(tmp_path / "slip.fmu",
                    {"modelDescription.xml": PROBE_XML, entry: "gotcha"})
    e = setup_error(fmu)
    assert "zip-slip" in str(e) and repr(entry) in str(e) and "nothing was extracted" in str(e)
    assert not (tmp_path.parent / "evil.txt").exists()
    with pytest.raises(ParameterError, match="zip-slip"):
        unpack.acquire(fmu)                      # the extractor re-checks on its own


def test_no_model_description(tmp_path):
    e = setup_error(write_fmu(tmp_path / "empty.fmu", {"binaries/readme.txt": "x"}))
    assert "the archive has no modelDescription.xml" in str(e)


def test_model_description_does_not_parse(tmp_path):
    e = setup_error(write_fmu(tmp_path / "bad.fmu", {"modelDescription.xml": "<fmiModel"}))
    assert "FMU 'bad.fmu': modelDescription.xml does not parse (fmpy.read_model_description:" \
        in str(e)


def test_no_binary_for_this_platform(tmp_path, probe):
    import zipfile
    with zipfile.ZipFile(probe.fmu2) as zf:
        xml = zf.read("modelDescription.xml")
    fmu = write_fmu(tmp_path / "win.fmu", {"modelDescription.xml": xml,
                                           "binaries/win64/probe.dll": b"MZ"})
    e = setup_error(fmu)
    assert "has no binary for this platform (binaries/linux64/probe.so missing; " \
           "binaries for: win64)" in str(e)


def test_fmi_1_is_not_supported(tmp_path):
    xml = ('<?xml version="1.0"?><fmiModelDescription fmiVersion="1.0" modelName="m" '
           'modelIdentifier="m" guid="{1}" numberOfContinuousStates="0" '
           'numberOfEventIndicators="0"><ModelVariables/></fmiModelDescription>')
    e = setup_error(write_fmu(tmp_path / "old.fmu", {"modelDescription.xml": xml}))
    assert "FMI 1.0 is not supported (FMI 2.0 and 3.0 are)" in str(e) and e.param == "fmi_version"


def test_fmi_version_the_fmu_lacks(motor):
    e = setup_error(motor.fmu2, fmi_version=3)
    assert "is an FMI 2.0 FMU, but fmi_version=3.0 was requested" in str(e)


def test_kind_the_fmu_lacks(tmp_path, probe):
    cs_only = rewrite_fmu(probe.fmu2, tmp_path / "cs_only.fmu",
                          a=('<ModelExchange modelIdentifier="probe">', '<!--'),
                          b=('</ModelExchange>', '-->'))
    e = setup_error(cs_only, kind="me")
    assert "FMU 'cs_only.fmu': has no model exchange interface (kind=me); it offers " \
           "co-simulation" in str(e)
    assert e.param == "kind" and e.hint == "use kind: cs"


def test_unknown_start_variable_suggests_names(motor):
    e = setup_error(motor.fmu2, start={"kT": 0.3})
    assert "start.kT: the FMU has no variable 'kT'" in str(e) and e.param == "start"
    assert e.hint == "did you mean 'kt'?"
    e = setup_error(motor.fmu2, start={"comand": [1, 2]})
    assert "'command'" in e.hint


def test_bad_start_values(motor):
    assert "must be an integer (Integer), got 0.5" in str(setup_error(motor.fmu2, start={"mode": 0.5}))
    assert "needs 2 values, got 3" in str(setup_error(motor.fmu2, start={"i": [1, 2, 3]}))
    e = setup_error(motor.fmu2, start={"tau[1]": 1.0})
    assert "computed by the FMU and has no settable start value" in str(e)


def test_unknown_port_in_renaming_and_feedthrough(motor):
    e = setup_error(motor.fmu2, ports={"torque": "tua"})
    assert "ports.torque: the FMU has no input or output 'tua'" in str(e)
    assert e.hint == "did you mean 'tau'?"
    e = setup_error(motor.fmu2, ports={"c1": "command[1]"})
    assert "element of vector 'command'" in e.hint
    e = setup_error(motor.fmu2, ports={"k": "kt"})
    assert "causality=parameter" in e.hint
    e = setup_error(motor.fmu2, feedthrough={"comand": False})
    assert "feedthrough.comand: no such input port" in str(e) and "'command'" in e.hint


def test_port_name_colliding_with_the_block(tmp_path, probe):
    fmu = rewrite_fmu(probe.fmu2, tmp_path / "clash.fmu", a=('name="y"', 'name="path"'))
    b = harness(FmuBlock, {"path": str(fmu)})             # mapped automatically, with a note
    assert "path_fmu" in [p.name for p in b.port_specs()[1]]
    from cosim.fmu.cli import describe
    assert "FMU variable 'path' is port 'path_fmu'" in describe(b)
    b.terminate()
    b = harness(FmuBlock, {"path": str(fmu), "ports": {"y_out": "path"}})
    assert "y_out" in [p.name for p in b.port_specs()[1]]
    b.terminate()


def test_vector_with_a_gap_falls_back_to_scalar_ports(tmp_path, motor):
    fmu = rewrite_fmu(motor.fmu2, tmp_path / "gap.fmu", a=('name="omega[2]"', 'name="omega[3]"'))
    b = harness(FmuBlock, {"path": str(fmu)}, inputs={"command": [1.0, 2.0]})
    assert [(p.name, p.size) for p in b.port_specs()[0]] == \
        [("command", 2), ("omega_1", 1), ("omega_3", 1)]
    from cosim.fmu.cli import describe
    assert "'omega' stays 2 scalar ports (omega_1, omega_3): its indices [1, 3] are not one " \
           "contiguous range, each once" in describe(b)
    b.terminate()


def test_schema_problems_are_warnings(tmp_path, probe):
    fmu = rewrite_fmu(probe.fmu2, tmp_path / "lax.fmu",
                      a=('modelName="probe"', 'modelName="probe" vendorFlavour="1"'))
    b = harness(FmuBlock, {"path": str(fmu)}, inputs={"u": [1.0]})
    warned = [m for lvl, m in b._logged if lvl == "warning"]
    assert any("breaks the FMI schema" in m for m in warned)
    b.output(0.0)
    assert b.y == [2.0]
    b.terminate()


# ---- instantiation / initialization: DiagramError naming block, FMU and call ------------
def diagram_error(path, **params) -> DiagramError:
    with pytest.raises(DiagramError) as e:
        harness(FmuBlock, {"path": str(path), **params}, name="motor7")
    return e.value


def test_initialization_error_names_block_fmu_and_call(probe):
    e = diagram_error(probe.fmu2, start={"init_fail": 1})
    (p,) = e.problems
    assert p.block == "motor7"
    assert "FMU 'probe.fmu': fmi2ExitInitializationMode returned fmi2Error (FMU says: " \
           "fmi2ExitInitializationMode: probe: initialization failure requested)" in p.message
    assert "params.start" in p.hint
    assert unpack.users(probe.fmu2) == 0                 # freed and released


def test_wrong_guid(tmp_path, probe):
    fmu = rewrite_fmu(probe.fmu2, tmp_path / "guid.fmu", a=('guid="{0b5e', 'guid="{ffff'))
    e = diagram_error(fmu)
    assert "fmi2Instantiate returned NULL (FMU says: fmi2Instantiate: wrong GUID" in str(e)
    assert unpack.users(fmu) == 0


def test_binary_that_does_not_load(tmp_path, probe):
    import zipfile
    with zipfile.ZipFile(probe.fmu2) as zf:
        xml = zf.read("modelDescription.xml")
    fmu = write_fmu(tmp_path / "garbage.fmu", {"modelDescription.xml": xml,
                                               "binaries/linux64/probe.so": b"not an ELF"})
    e = diagram_error(fmu)
    assert "FMU 'garbage.fmu': fmpy.FMU2Slave cannot load the binary: Failed to load shared " \
           "library" in str(e)
    assert "another platform" in e.problems[0].hint and unpack.users(fmu) == 0


def test_fmi3_initialization_error(probe):
    e = diagram_error(probe.fmu3, start={"init_fail": 1}, kind="me")
    assert "fmi3ExitInitializationMode returned fmi3Error" in str(e)


# ---- runtime: BlockError naming the FMI call and time; the FMU is freed -----------------
@pytest.mark.parametrize("which,status,call,name", [
    ("fmu2", 3, "fmi2DoStep", "fmi2Error"), ("fmu2", 4, "fmi2DoStep", "fmi2Fatal"),
    ("fmu3", 3, "fmi3DoStep", "fmi3Error"), ("fmu3", 4, "fmi3DoStep", "fmi3Fatal")])
def test_error_during_a_step(probe, which, status, call, name):
    fmu = getattr(probe, which)
    b = harness(FmuBlock, {"path": str(fmu), "start": {"fail_at": 0.0105, "fail_status": status}},
                inputs={"u": [1.0]})
    with pytest.raises(BlockError) as e:
        for n in range(100):
            b.output(n * 1e-3)
            b.update(n * 1e-3)
    assert str(e.value) == (f"FMU '{fmu.name}': {call} returned {name} at t=0.011 s (FMU says: "
                            f"{call}: probe: failure requested at t=0.011)")
    assert b._fmi.fatal == (status == 4)
    b.terminate()                                  # terminate (not after fatal) + free
    assert b._fmi is None and unpack.users(fmu) == 0


@pytest.mark.parametrize("which,call", [("fmu2", "fmi2GetDerivatives"),
                                        ("fmu3", "fmi3GetContinuousStateDerivatives")])
def test_error_in_model_exchange_derivatives(probe, which, call):
    b = harness(FmuBlock, {"path": str(getattr(probe, which)), "kind": "me",
                           "start": {"fail_at": 0.5}}, inputs={"u": [1.0]})
    b.derivatives(0.25)
    with pytest.raises(BlockError, match=f"{call} returned fmi[23]Error at t=0.5 s"):
        b.derivatives(0.5)
    b.terminate()
    assert unpack.users(getattr(probe, which)) == 0


def test_duplicate_instance_names_are_warned(motor):
    a = harness(FmuBlock, {"path": str(motor.fmu2), "instance_name": "m"}, name="a")
    b = harness(FmuBlock, {"path": str(motor.fmu2), "instance_name": "m"}, name="b")
    assert any("another live instance is also named 'm'" in m for _, m in b._logged)
    a.terminate()
    b.terminate()


def test_bad_param_shapes(motor):
    assert setup_error(motor.fmu2, start=[1, 2]).param == "start"
    assert setup_error(motor.fmu2, fmi_version="4").param == "fmi_version"
    assert "co-simulation only" in str(setup_error(motor.fmu2, kind="me", period=0.01))


def test_clocked_fmu_is_refused_naming_the_feature(tmp_path, probe):
    fmu = rewrite_fmu(probe.fmu3, tmp_path / "clocked.fmu",
                      a=("</ModelVariables>", '<Clock name="clk" valueReference="99" '
                         'causality="input" intervalVariability="triggered"/></ModelVariables>'))
    e = setup_error(fmu)
    assert "has clocks (clk), which are not supported" in str(e)


def test_input_named_like_a_block_attribute_is_mapped_automatically(tmp_path, probe):
    fmu = rewrite_fmu(probe.fmu2, tmp_path / "ctx.fmu", a=('name="u"', 'name="ctx"'))
    b = harness(FmuBlock, {"path": str(fmu), "optional": True})
    assert "ctx_fmu" in [p.name for p in b.port_specs()[0]]
    b.terminate()
