"""Shared runs for the study's tests: the quick report, written once per session."""
import pytest

from cosim.cli import main


@pytest.fixture(scope="session")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "paper"
    code = main(["report", "--cases", "quick", "-o", str(out), "--jobs", "2"])
    return code, out
