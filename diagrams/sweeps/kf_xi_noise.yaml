# yaml-language-server: $schema=../../docs/sweep.schema.json
# Why Table 3 has (or has not) a minimum in xi: the filter of kf_xi.yaml under three sensor
# settings, the measurement noise and the odometry drift each raised in turn (never tuned
# to the paper's numbers): paper noise (LRF 10 mm, camera 20 mm / 0.01 rad, exact odometry);
# LRF and camera noise x5; odometry drift (odometry's wheel radius 1 % too large, so the
# odometry y of eq 34 and the filter's input u drift). docs/study.md ("Table 3").
#   cosim sweep diagrams/sweeps/kf_xi_noise.yaml -o sweeps/kf_xi_noise
name: kf_xi_noise
diagram: ../paper/rac_afc_kf_none.yaml
set: {simulation.stop_time: 20}
grid:
  controller.kf.xi: [1, 3, 5]
zip:
  robot.lrf.noise_std: [[0.01], [0.05], [0.01]]
  robot.cam.noise_std: [[0.02, 0.02, 0.01], [0.1, 0.1, 0.05], [0.02, 0.02, 0.01]]
  controller.odo.r: [0.15, 0.15, 0.1515]
repeat: 2
seed: 1
metrics:
  sensor_ref_mm: 1e3 * mean(hypot(ref.pose[0] - controller.meas.z[0], ref.pose[1] - controller.meas.z[1]))
  kf_ref_mm: 1e3 * mean(hypot(ref.pose[0] - controller.kf.pose[0], ref.pose[1] - controller.kf.pose[1]))
  sensor_plant_mm: 1e3 * mean(hypot(robot.plant.pose[0] - controller.meas.z[0], robot.plant.pose[1] - controller.meas.z[1]))
  kf_plant_mm: 1e3 * mean(hypot(robot.plant.pose[0] - controller.kf.pose[0], robot.plant.pose[1] - controller.kf.pose[1]))
