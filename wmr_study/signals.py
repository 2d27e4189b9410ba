"""The study's block, signal and topic names, written once.

The paper's diagrams (diagrams/paper/, diagrams/roundabout*) include the robot as the
subsystem ``robot`` (motors, plant, sensors) and the controller as ``controller`` (RAC, AFC,
KF, fuzzy IN); the reference ``ref`` and the disturbance ``dist`` are top-level blocks. A
signal ``block.port`` is recorded on the topic ``/block/port`` with the dots as slashes."""
from __future__ import annotations

ROBOT, CONTROLLER = "robot", "controller"
PLANT = f"{ROBOT}.plant"
ENCODER, LRF, CAMERA = f"{ROBOT}.enc", f"{ROBOT}.lrf", f"{ROBOT}.cam"
RAC, AFC, KF = f"{CONTROLLER}.rac", f"{CONTROLLER}.afc", f"{CONTROLLER}.kf"
FUZZY, AFC_ENCODER = f"{CONTROLLER}.fuzzy", f"{CONTROLLER}.afc_enc"
ODOMETRY, WORLD_VELOCITY = f"{CONTROLLER}.odo", f"{CONTROLLER}.vel"
DIST = "dist"

REF_POSE = "ref.pose"
PLANT_POSE = f"{PLANT}.pose"
KF_POSE = f"{KF}.pose"
MEAS_Z = f"{CONTROLLER}.meas.z"
RAC_ERROR = f"{RAC}.error"
SATURATED = f"{FUZZY}.saturated"
"""fuzzy_inertia's flag: 1 while the heading is beyond Table 1's outer peaks."""


def topic(signal: str) -> str:
    """The trace topic of a recorded signal: robot.plant.pose -> /robot/plant/pose."""
    return "/" + signal.replace(".", "/")


REF_TOPIC, PLANT_TOPIC, KF_TOPIC, MEAS_TOPIC, SATURATED_TOPIC = (
    topic(s) for s in (REF_POSE, PLANT_POSE, KF_POSE, MEAS_Z, SATURATED))
