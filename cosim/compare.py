"""Compatibility for importers outside cosim/recording (blocks/roundabout/figure15.py,
tests/fmu): ``cosim compare`` lives in :mod:`cosim.recording.compare`. Remove once they use
``cosim.recording.compare`` and ``cosim.recording.read_signals``.
"""
from __future__ import annotations

import os

import numpy as np

from .recording import read_signals as _read_signals
from .recording.compare import FieldDiff, compare, format_diffs

__all__ = ["FieldDiff", "compare", "format_diffs", "read_signals"]


def read_signals(path: str | os.PathLike, topics=None) -> dict[str, tuple[np.ndarray, dict]]:
    """topic -> (log times in ns, {field: values}); old form of cosim.recording.read_signals."""
    return {t: (s.t_ns, s.fields) for t, s in _read_signals(path, topics).items()}
