# yaml-language-server: $schema=../../../docs/diagram.schema.json
# The paper's robot with the plant as an FMU (model exchange) built from fmus/wmr_plant.
extends: ../../paper/subsystems/robot.yaml
name: plant-fmu-me
blocks:
  plant: {type: fmu, params: {path: ../../../fmus/wmr_plant, kind: me, start: $robot}}
