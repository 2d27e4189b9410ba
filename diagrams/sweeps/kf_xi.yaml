# yaml-language-server: $schema=../../docs/sweep.schema.json
# The paper's choice of the KF forgetting factor xi (Table 3: 31.3, 28.8, 26.7, 29.6, 30.5 mm
# for xi = 1..5), with Monte Carlo repeats over the sensor-noise seed. Table 3's column is
# "mean difference between the trajectory before and after using KF": the sensor path
# (controller.meas.z, eq 33-34: x from the LRF, y from odometry, phi fused) and the KF path
# (controller.kf.pose), each against the reference, and the two against each other. Sized for
# `make study` (cosim report runs it): 3 seeds x 20 s per xi (docs/study.md).
#   cosim sweep diagrams/sweeps/kf_xi.yaml -o sweeps/kf_xi
name: kf_xi
diagram: ../paper/rac_afc_kf_none.yaml
set: {simulation.stop_time: 20}
grid:
  controller.kf.xi: [1, 2, 3, 4, 5]
repeat: 3
seed: 1
metrics:
  # before the KF: mean distance of the sensor path from the reference [mm]
  sensor_ref_mm: 1e3 * mean(hypot(ref.pose[0] - controller.meas.z[0], ref.pose[1] - controller.meas.z[1]))
  # after the KF: mean distance of the KF path from the reference [mm]
  kf_ref_mm: 1e3 * mean(hypot(ref.pose[0] - controller.kf.pose[0], ref.pose[1] - controller.kf.pose[1]))
  # the literal column: mean distance between the sensor path and the KF path [mm]
  sensor_kf_mm: 1e3 * mean(hypot(controller.meas.z[0] - controller.kf.pose[0], controller.meas.z[1] - controller.kf.pose[1]))
  # the sensor path against the true pose [mm]
  sensor_plant_mm: 1e3 * mean(hypot(robot.plant.pose[0] - controller.meas.z[0], robot.plant.pose[1] - controller.meas.z[1]))
  # estimation error: true pose against the estimate [mm]
  kf_plant_mm: 1e3 * mean(hypot(robot.plant.pose[0] - controller.kf.pose[0], robot.plant.pose[1] - controller.kf.pose[1]))
  # tracking: reference against the true pose [mm]
  tracking_rms_mm: 1e3 * rms(hypot(ref.pose[0] - robot.plant.pose[0], ref.pose[1] - robot.plant.pose[1]))
