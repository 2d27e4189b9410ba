"""The block library. ``BLOCK_TABLE`` is the one explicit table of built-in block types.

Each subpackage lists its types in a ``TABLE`` of ``type name -> "module:Class"``; classes
are imported only when a diagram uses them. The engine finds this table through the
``cosim.blocks`` entry-point group (see pyproject.toml), the same way it finds third-party
block libraries: ``cosim`` never imports ``blocks`` directly.
"""
from __future__ import annotations

from .continuous import TABLE as _continuous
from .control import TABLE as _control
from .discrete import TABLE as _discrete
from .disturbance import TABLE as _disturbance
from .estimation import TABLE as _estimation
from .math import TABLE as _math
from .robot import TABLE as _robot
from .roundabout import TABLE as _roundabout
from .routing import TABLE as _routing
from .sensors import TABLE as _sensors
from .sources import TABLE as _sources
from .trajectory import TABLE as _trajectory

BLOCK_TABLE: dict[str, str] = {}
for _t in (_sources, _math, _routing, _discrete, _continuous, _robot, _control,
           _estimation, _sensors, _disturbance, _trajectory, _roundabout):
    for _name, _target in _t.items():
        if _name in BLOCK_TABLE:
            raise RuntimeError(f"block type {_name!r} registered twice")
        BLOCK_TABLE[_name] = _target
