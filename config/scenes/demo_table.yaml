# Where the simulated human demonstrations are recorded (delta-bt demo record): one object on a
# table in front of a fixed stereo camera, a spot to place it, and a container to pour into.
name: demo_table
description: A table for recording single-object skill demonstrations.
robot: kinova_gen3
mount: table
boxes:
  - {name: table, size: [1.2, 1.2, 0.04], position: [0.45, 0.0, -0.02], color: [0.45, 0.5, 0.55, 1.0]}
locations:
  - {name: demo_area, surface: table, center: [0.5, 0.05], size: [0.2, 0.2]}
  - {name: place_area, surface: table, center: [0.6, 0.0], size: [0.15, 0.15]}
  - {name: pour_area, surface: table, center: [0.4, 0.16], size: [0.15, 0.15]}
objects:
  - {name: demonstrated, type: cola_bottle, location: demo_area, position: [0.0, 0.0]}
  - {name: mug, type: mug, location: pour_area, position: [0.0, 0.0], yaw: 1.2}
