# yaml-language-server: $schema=../../docs/diagram.schema.json
# The roundabout study with the paper's experimental robot ($experimental_robot of
# paper/_base.yaml: r 0.1054 m, b 0.5 m, d 0.0165 m, m 36 kg) at its speed V = 0.15 m/s.
# Every model-based block takes the same robot (the robot and controller subsystems' $robot):
# plant, RAC, AFC (eq 15 bounds from its M_red), odometry and the KF's offset d. Choices (docs/roundabout.md): clearance b + 0.1 m
# = 0.6 m; the fuzzy IN tables (Table 2, made for M = 0.336 kg m^2) scaled by
# M_exp / M_sim = 0.2201 / 0.3359 so that IN stays inside eq 15's [0.088, 0.308] kg m^2.
extends: ../roundabout_rac_afc_kf.yaml
name: roundabout-rac-afc-kf-experimental-robot
simulation:
  stop_time: auto        # the planned path's duration at 0.15 m/s + 1 s
parameters:
  mission: {clearance: 0.6}
blocks:
  ref:   {type: roundabout_reference,
          params: [$roundabout, $mission, {start: $start, speed: 0.15, ramp_time: 1.0}]}
  robot: {type: subsystem, params: {robot: $experimental_robot}}
  controller: {type: subsystem,
               params: {robot: $experimental_robot,
                        fuzzy_params: [$fuzzy_heading,
                                {inertia_bounds: [0.1769, 0.1966, 0.2162, 0.2359, 0.2621,
                                                  0.2818]}]}}
