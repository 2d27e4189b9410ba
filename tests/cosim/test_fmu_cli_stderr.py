"""`cosim fmu build/info` (issue 10): errors go to stderr as ``cosim: error: ...``, exit 2
for bad input; stdout stays empty. A located diagram problem keeps the main command's
``file:line:col: error: ...`` form (as `cosim validate` prints it)."""
from __future__ import annotations

import pytest

from cosim.cli import main


@pytest.mark.parametrize("argv, text", [
    (["fmu", "build", "{tmp}"], "is not an FMU source folder"),
    (["fmu", "info", "{tmp}/none.fmu"], "no such file"),
    (["fmu", "info", "{tmp}/d.yaml", "--block", "nope"], "no fmu block 'nope'"),
])
def test_fmu_errors_go_to_stderr_with_the_prefix(tmp_path, capsys, argv, text):
    (tmp_path / "d.yaml").write_text("name: d\nblocks:\n  c: {type: constant}\n")
    code = main([a.replace("{tmp}", str(tmp_path)) for a in argv])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert err.startswith("cosim: error: ") and text in err and len(err.splitlines()) == 1


def test_fmu_info_of_a_missing_diagram_prints_the_located_problem(tmp_path, capsys):
    assert main(["fmu", "info", str(tmp_path / "none.yaml")]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err == f"{tmp_path / 'none.yaml'}: error: file not found " \
        "(hint: check the path)\n"
