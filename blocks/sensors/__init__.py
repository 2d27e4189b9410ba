"""Sensor blocks (discrete, noise from ctx.rng): encoders, odometry, LRF, camera, fusion."""

TABLE: dict[str, str] = {
    "encoder": "blocks.sensors.encoder:Encoder",
    "odometry": "blocks.sensors.odometry:Odometry",
    "laser_range_finder": "blocks.sensors.laser_range_finder:LaserRangeFinder",
    "camera_pose": "blocks.sensors.camera:CameraPose",
    "pose_measurement": "blocks.sensors.pose_measurement:PoseMeasurement",
    "torque_from_speed": "blocks.sensors.torque_from_speed:TorqueFromSpeed",
    "torque_from_current": "blocks.sensors.torque_from_current:TorqueFromCurrent",
}
