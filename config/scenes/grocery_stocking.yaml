# Task 3 of the DeLTa paper: grocery stocking. Three or four bottles stand on a staging area;
# the robot arranges them on the shelf in a straight row, each directly in front of the previous.
name: grocery_stocking
description: Move the bottles from the staging area to the shelf in a straight front-to-back row.
robot: kinova_gen3
mount: table
task:
  family: grocery_stocking
  instruction: >-
    Arrange the {objects} on the staging area to the shelf in a straight row as shown in the
    reference image, placing each one directly in front of the previous one.
  parameters: {objects: bottles}
boxes:
  - {name: table, size: [1.4, 1.6, 0.04], position: [0.45, 0.0, -0.02], color: [0.55, 0.45, 0.35, 1.0]}
  - {name: staging_mat, size: [0.24, 0.30, 0.004], position: [0.62, 0.33, 0.002], color: [0.2, 0.4, 0.3, 1.0]}
shelves:
  # One open compartment 0.5 m wide and 0.34 m deep: the row runs along its depth (x).
  - {name: shelf, position: [0.46, -0.28, 0.015], depth: 0.34, height: 0.32, board: 0.015, compartments: [0.5]}
locations:
  - {name: staging_area, surface: staging_mat, center: [0.62, 0.33], size: [0.24, 0.30]}
  - {name: shelf, surface: shelf/bottom, center: [0.63, -0.28], size: [0.34, 0.5]}
objects:
  - {type: cola_bottle, location: staging_area, position: [-0.055, 0.07], vary: {x: [-0.01, 0.01], y: [-0.01, 0.01], yaw: [-3.14159, 3.14159]}}
  - {type: juice_bottle, location: staging_area, position: [0.055, 0.07], vary: {x: [-0.01, 0.01], y: [-0.01, 0.01], yaw: [-3.14159, 3.14159]}}
  - {type: glass_bottle, location: staging_area, position: [-0.055, -0.07], vary: {x: [-0.01, 0.01], y: [-0.01, 0.01], yaw: [-3.14159, 3.14159]}}
  - {name: cola_bottle_2, type: cola_bottle, location: staging_area, position: [0.055, -0.07], optional: true,
     vary: {x: [-0.01, 0.01], y: [-0.01, 0.01], yaw: [-3.14159, 3.14159]}}
