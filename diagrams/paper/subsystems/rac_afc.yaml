# yaml-language-server: $schema=../../../docs/diagram.schema.json
# RAC-AFC: RAC's torque plus the AFC estimate of eq 14, tau_d* = tau - IN theta_ddot.
# afc_form ideal: the loop torque -> wheel acceleration -> AFC is algebraic (the including
# diagram allows it); delayed: the previous sample's measurements. Zero gains: AFC alone.
name: rac-afc-controller
inports: [pose_ref, vel_ref, acc_ref, pose, velocity, tau, wheel_accel]
outports: [current, error, disturbance_est]
parameters:
  robot: {r: 0.15, b: 0.75, d: 0.03, m: 31.0, m_w: 0.5, I: 15.625, I_w: 0.005}
  gains: {kp: [2.0, 2.0, 2.0], kd: [1.0, 1.0, 1.0]}
  afc_form: ideal
  kt: 0.265
blocks:
  rac: {type: rac, params: [$robot, $gains]}
  afc: {type: afc, params: [$robot, {form: $afc_form, kt: $kt}]}
connections:
  - pose_ref -> rac.pose_ref
  - vel_ref -> rac.vel_ref
  - acc_ref -> rac.acc_ref
  - pose -> rac.pose
  - velocity -> rac.velocity
  - rac.torque -> afc.torque_cmd
  - tau -> afc.torque_meas
  - wheel_accel -> afc.wheel_accel
  - afc.current_cmd -> current
  - rac.error -> error
  - afc.disturbance_est -> disturbance_est
