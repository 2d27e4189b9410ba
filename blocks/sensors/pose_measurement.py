"""Measurement vector of the Kalman filter: x from the LRF, y from odometry, fused phi."""
from __future__ import annotations

import math

from cosim.block import BASE, Block, Kernel, Param, Port, kernel_slot
from cosim.errors import ParameterError
from blocks.robot.params import POSE, POSE_UNITS

_TWO_PI = 2.0 * math.pi


class PoseMeasurement(Block):
    """Builds the KF measurement z of eq 33-34 from the individual sensors.

    z = [x from the laser range finder, y from odometry, phi fused]; the fused heading is
    the weighted circular mean of the odometry and camera headings, taken relative to the
    odometry heading so that z_phi stays as continuous (unwrapped) as odometry's:
    phi = phi_odo + w_cam / (w_odo + w_cam) * wrap(phi_cam - phi_odo), wrap to (-pi, pi].
    It equals the plain weighted mean while the headings differ by less than pi.
    With heading_weights [1, 0] the camera input may stay unconnected.
    """

    type_name = "pose_measurement"
    inputs = (
        Port("lrf_x", size=1, unit="m", doc="x measured by the laser range finder"),
        Port("odometry_pose", size=3, unit=POSE_UNITS,
             doc="dead-reckoned x [m], y [m], phi [rad]", elements=POSE),
        Port("camera_pose", size=3, unit=POSE_UNITS,
             doc="camera-measured x [m], y [m], phi [rad]", optional=True,
             elements=POSE),
    )
    outputs = (Port("z", size=3, unit=POSE_UNITS,
                    doc="measurement x [m], y [m], phi [rad] for kalman_pose",
                    elements=POSE),)
    params = (
        Param("heading_weights", kind="vector", default=[0.5, 0.5],
              doc="weights of the [odometry, camera] headings in the fused phi", low=0.0, size=2),
    )
    sample_time = BASE

    def check(self) -> None:
        w_odo, w_cam = self.heading_weights
        if not w_odo + w_cam > 0.0:
            raise ParameterError("at least one weight must be > 0", "heading_weights")
        self._cam_share = w_cam / (w_odo + w_cam)

    def initialize(self, ctx) -> None:
        self.use_kernel([self._cam_share])

    output = kernel_slot   # the kernel's, from initialize


def pose_measurement_output(t, p, x, z, u, y):
    """Kernel of eq 33-34: z = [lrf x, odometry y, fused heading]; p = [camera share]."""
    phi_odo = u[1][2]
    out = y[0]
    out[0] = u[0][0]
    out[1] = u[1][1]
    if p[0] != 0.0:
        diff = math.pi - (math.pi - u[2][2] + phi_odo) % _TWO_PI
        phi_odo += p[0] * diff
    out[2] = phi_odo


PoseMeasurement.kernel = Kernel(output=pose_measurement_output)
