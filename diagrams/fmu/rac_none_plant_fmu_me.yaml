# RAC alone, no disturbance, with the robot plant as an FMU (model exchange). RAC reads
# plant.pose and plant.velocity and drives plant.torque (through amps and the motor); the
# FMU declares that pose and velocity depend on no input (states only), so the engine
# orders the plant's pose before RAC and finds no algebraic loop (the Python plant's
# Port.depends does the same; `cosim validate --schedule` shows the order).
extends: ../paper/rac_none.yaml
name: rac-none-plant-fmu-me
blocks:
  robot: {type: subsystem, params: {diagram: robot/plant_fmu_me.yaml}}
