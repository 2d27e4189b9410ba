"""Camera localisation: a noisy measurement of the whole pose."""
from __future__ import annotations

import math

from cosim.block import BASE, Block, Kernel, Param, Port, kernel_slot

from .laser_range_finder import count_sample
from .noise import noise_at, noise_params, noise_table, table_samples
from blocks.robot.params import POSE, POSE_UNITS


class CameraPose(Block):
    """Camera-based pose measurement (a row of Z_k = C q_k + v_k, eq 33): pose + bias + noise.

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
        self.use_kernel([float(self.wrap_heading)] + noise_table(
            ctx.rng, self.noise_std, self.bias, table_samples(ctx)), [0.0])  # z: samples

    output = update = kernel_slot   # the kernel's, from initialize


def camera_output(t, p, x, z, u, y):
    """Kernel: pose + bias + noise, phi wrapped to (-pi, pi] if p[0]; p[1:] the noise table."""
    k, q, out = z[0], u[0], y[0]
    out[0] = q[0] + noise_at(p, 1, k, 0)
    out[1] = q[1] + noise_at(p, 1, k, 1)
    phi = q[2] + noise_at(p, 1, k, 2)
    if p[0] == 1.0 and not -math.pi < phi <= math.pi:
        phi = math.pi - (math.pi - phi) % (2.0 * math.pi)
    out[2] = phi


CameraPose.kernel = Kernel(output=camera_output, update=count_sample)
