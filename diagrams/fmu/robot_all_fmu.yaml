# yaml-language-server: $schema=../../docs/diagram.schema.json
# Motors and plant both as FMUs (co-simulation), motor currents held at their start values:
# a diagram every block of which is an FMU, so `cosim ssp export` can write it as SSP.
name: robot-all-fmu
simulation: {step: 0.001, stop_time: 2.0, solver: rk4, seed: 1}
blocks:
  motor: {type: fmu, params: {path: ../../fmus/dc_motor, start: {command: [2.0, 1.5], kt: 0.3},
                                optional: [command]}}
  plant: {type: fmu, params: {path: ../../fmus/wmr_plant, start: {m: 35.0, n_substeps: 4}}}
connections:
  - motor.tau -> plant.torque
  - plant.wheel_speed -> motor.omega
record:
  signals: [plant.pose, plant.wheel_speed, motor.tau, motor.current]
