# yaml-language-server: $schema=../../../docs/diagram.schema.json
# The paper's numbers shared by its robot and controllers, written once: every sub-diagram
# here and the study's base (../_base.yaml) extend this file; a case passes $robot, $gains
# down, so `--set parameters.robot.m=40` reaches the plant, RAC and AFC alike.
name: paper-parameters
parameters:
  robot:                 # the paper's simulation robot
    {r: 0.15, b: 0.75, d: 0.03, m: 31.0, m_w: 0.5, I: 15.625, I_w: 0.005}
  gains: {kp: [2.0, 2.0, 2.0], kd: [1.0, 1.0, 1.0]}
  kt: 0.265              # motor torque constant [N m/A]
