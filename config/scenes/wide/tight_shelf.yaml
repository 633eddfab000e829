# Task 1 of the DeLTa paper, widely varied (issue 16): a transparent target stands in the left,
# middle or right compartment of a shelf, with at most 2 cm between it and the boards on each
# side; the robot must place it on the coaster. World frame = robot base frame (x forward, y left, z up).
name: tight_shelf
description: Retrieve a transparent object from a tight shelf compartment onto a coaster.
robot: kinova_gen3
mount: table
task:
  family: tight_shelf
  instruction: "Place the {target} from the shelf onto the coaster."
boxes:
  - {name: table, size: [1.4, 1.6, 0.04], position: [0.45, 0.0, -0.02], color: [0.55, 0.45, 0.35, 1.0]}
cylinders:
  - {name: coaster, radius: 0.05, height: 0.005, position: [0.48, 0.33, 0.0], color: [0.2, 0.2, 0.2, 1.0]}
shelves:
  # Three 105 mm compartments: a 70 mm beaker or bottle leaves 17.5 mm each side, the 72 mm wine
  # glass 16.5 mm; with the +-2 mm lateral variation every clearance stays within 12.5-19.5 mm.
  - {name: shelf, position: [0.64, 0.0, 0.015], depth: 0.25, height: 0.28, board: 0.015,
     compartments: [0.105, 0.105, 0.105]}
locations:
  - {name: shelf, surface: shelf/bottom, center: [0.765, 0.0], size: [0.25, 0.345]}
  - {name: coaster, surface: coaster, center: [0.48, 0.33], size: [0.07, 0.07]}
# The three objects trade compartments per trial (swap: row), so the target stands left, centre or
# right; each stands 25-85 mm behind the shelf's front edge (x +-3 cm) and +-2 mm off its middle.
objects:
  - type: beaker
    role: target
    choices: [wine_glass, beaker, glass_bottle]
    location: shelf
    position: [-0.07, 0.0]          # offset (m) from the location centre: 55 mm behind the shelf's front edge
    swap: row
    vary: {x: [-0.03, 0.03], y: [-0.002, 0.002], yaw: [-3.14159, 3.14159]}
  - {type: juice_bottle, location: shelf, position: [-0.07, 0.12], swap: row,
     vary: {x: [-0.03, 0.03], y: [-0.002, 0.002], yaw: [-3.14159, 3.14159]}}
  - {type: cola_bottle, location: shelf, position: [-0.07, -0.12], swap: row,
     vary: {x: [-0.03, 0.03], y: [-0.002, 0.002], yaw: [-3.14159, 3.14159]}}
