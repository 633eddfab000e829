# Task 3 of the DeLTa paper, widely varied (issue 16): three or four bottles, each of a type drawn
# per trial, stand on a staging area with +-3 cm offsets; the robot arranges them on the shelf in a
# straight front-to-back row, each directly in front of the previous. Five do not fit: a row of
# five 72 mm bottles at the task's spacing needs 0.37 m, and the shelf is 0.34 m deep.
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
  - {name: staging_mat, size: [0.30, 0.36, 0.004], position: [0.62, 0.33, 0.002], color: [0.2, 0.4, 0.3, 1.0]}
shelves:
  # One open compartment 0.5 m wide and 0.34 m deep: the row runs along its depth (x).
  - {name: shelf, position: [0.46, -0.28, 0.015], depth: 0.34, height: 0.32, board: 0.015, compartments: [0.5]}
locations:
  - {name: staging_area, surface: staging_mat, center: [0.62, 0.33], size: [0.30, 0.36]}
  - {name: shelf, surface: shelf/bottom, center: [0.63, -0.28], size: [0.34, 0.5]}
# Draws whose bottles overlap are drawn again, so the bottles stand at least 1 cm apart.
objects:
  - {name: bottle_1, type: cola_bottle, choices: [cola_bottle, juice_bottle, glass_bottle], location: staging_area,
     position: [-0.055, 0.07], vary: {x: [-0.03, 0.03], y: [-0.03, 0.03], yaw: [-3.14159, 3.14159]}}
  - {name: bottle_2, type: juice_bottle, choices: [cola_bottle, juice_bottle, glass_bottle], location: staging_area,
     position: [0.055, 0.07], vary: {x: [-0.03, 0.03], y: [-0.03, 0.03], yaw: [-3.14159, 3.14159]}}
  - {name: bottle_3, type: glass_bottle, choices: [cola_bottle, juice_bottle, glass_bottle], location: staging_area,
     position: [-0.055, -0.07], vary: {x: [-0.03, 0.03], y: [-0.03, 0.03], yaw: [-3.14159, 3.14159]}}
  - {name: bottle_4, type: cola_bottle, choices: [cola_bottle, juice_bottle, glass_bottle], location: staging_area,
     position: [0.055, -0.07], optional: true, vary: {x: [-0.03, 0.03], y: [-0.03, 0.03], yaw: [-3.14159, 3.14159]}}
