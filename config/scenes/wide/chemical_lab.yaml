# Task 2 of the DeLTa paper, widely varied (issue 16): the target is the cylinder or the mug, the
# colour green, purple or orange, the containers' types are drawn (two of them with handles, so
# their yaw matters) and every object is offset by up to 3 cm.
name: chemical_lab
description: Mix coloured liquids into a target container by pouring (blue + yellow = green, red + blue = purple).
robot: kinova_gen3
mount: lab_bench
task:
  family: chemical_lab
  instruction: "Can you make {color} liquid in the {target}?"
  parameters: {color: green}
  # A trial draws the target among the role: target entries (the empty cylinder and mug) and the
  # colour among these, as far as the liquids can make it there (the paper used green and purple).
  choices: {color: [green, purple, orange]}
boxes:
  - {name: lab_bench, size: [1.4, 1.6, 0.04], position: [0.45, 0.0, -0.02], color: [0.85, 0.85, 0.85, 1.0]}
locations:
  - {name: lab_area, surface: lab_bench, center: [0.60, 0.0], size: [0.36, 0.64]}
  - {name: staging_area, surface: lab_bench, center: [0.30, -0.40], size: [0.2, 0.2]}
objects:
  - name: cylinder
    type: graduated_cylinder
    role: target
    location: lab_area
    position: [0.06, 0.0]
    vary: {x: [-0.03, 0.03], y: [-0.03, 0.03], yaw: [-3.14159, 3.14159]}
  - name: blue_beaker
    type: beaker
    choices: [beaker, measuring_cup, wine_glass, measuring_jug]
    location: lab_area
    position: [-0.04, 0.18]
    liquid: {blue: 80}
    vary: {x: [-0.03, 0.03], y: [-0.03, 0.03], yaw: [-3.14159, 3.14159]}
  - name: yellow_flask
    type: erlenmeyer_flask
    choices: [erlenmeyer_flask, glass_bottle]
    location: lab_area
    position: [-0.04, -0.18]
    liquid: {yellow: 80}
    vary: {x: [-0.03, 0.03], y: [-0.03, 0.03], yaw: [-3.14159, 3.14159]}
  - name: red_cup
    type: measuring_cup
    choices: [measuring_cup, measuring_jug]
    location: lab_area
    position: [0.11, 0.24]
    liquid: {red: 80}
    vary: {x: [-0.03, 0.03], y: [-0.03, 0.03], yaw: [-3.14159, 3.14159]}
  - name: mug
    type: mug
    role: target
    location: lab_area
    position: [0.12, -0.22]
    vary: {x: [-0.03, 0.03], y: [-0.03, 0.03], yaw: [-3.14159, 3.14159]}
