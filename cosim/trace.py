"""Compatibility for tests/study/test_report.py: the trace tools live in
:mod:`cosim.recording.tools` (info, export_csv) and :mod:`cosim.recording.recover`. Remove once
it imports ``cosim.recording.tools``.
"""
from .recording.tools import export_csv

__all__ = ["export_csv"]
