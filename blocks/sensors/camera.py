"""Camera localisation: a noisy measurement of the whole pose."""
from __future__ import annotations

import math

from cosim.block import BASE, Block, Param, Port

from .noise import Noise, noise_params
from blocks.robot.params import POSE, POSE_UNITS


class CameraPose(Block):
    """Camera-based pose measurement: pose + bias + noise, per element.

    White Gaussian noise of std noise_std [x m, y m, phi rad] is drawn from ctx.rng one
    sample ahead. wrap_heading reports phi in (-pi, pi] as an absolute heading sensor
    would; pose_measurement and kalman_pose handle a wrapped heading either way.
    """

    type_name = "camera_pose"
    inputs = (Port("pose", size=3, unit=POSE_UNITS,
                   doc="true pose x [m], y [m], phi [rad]", elements=POSE),)
    outputs = (Port("pose_measured", size=3, unit=POSE_UNITS,
                    doc="measured x [m], y [m], phi [rad]",
                    elements=POSE),)
    params = noise_params(3, "", std=[0.02, 0.02, 0.01], what="x [m], y [m], phi [rad]") + (
        Param("wrap_heading", kind="bool", default=False,
              doc="report phi wrapped to (-pi, pi]"),
    )
    sample_time = BASE

    def initialize(self, ctx) -> None:
        self._noise = Noise(ctx.rng, self.noise_std, self.bias)

    def output(self, t: float) -> None:
        n, p = self._noise.values, self.pose
        self.pose_measured[0] = p[0] + n[0]
        self.pose_measured[1] = p[1] + n[1]
        phi = p[2] + n[2]
        if self.wrap_heading and not -math.pi < phi <= math.pi:
            phi = math.pi - (math.pi - phi) % (2.0 * math.pi)
        self.pose_measured[2] = phi

    def update(self, t: float) -> None:
        self._noise.draw()
