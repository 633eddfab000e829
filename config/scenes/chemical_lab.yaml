# Task 2 of the DeLTa paper: chemical experiment. Transparent containers of coloured liquid stand
# close together on a lab bench; the robot pours them into the target container to make a colour.
name: chemical_lab
description: Mix coloured liquids into a target container by pouring (blue + yellow = green, red + blue = purple).
robot: kinova_gen3
mount: lab_bench
task:
  family: chemical_lab
  instruction: "Can you make {color} liquid in the {target}?"
  parameters: {color: green}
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
    vary: {x: [-0.015, 0.015], y: [-0.015, 0.015], yaw: [-3.14159, 3.14159]}
  - name: blue_beaker
    type: beaker
    choices: [beaker, measuring_cup, wine_glass]
    location: lab_area
    position: [-0.04, 0.18]
    liquid: {blue: 80}
    vary: {x: [-0.015, 0.015], y: [-0.015, 0.015], yaw: [-3.14159, 3.14159]}
  - name: yellow_flask
    type: erlenmeyer_flask
    choices: [erlenmeyer_flask, glass_bottle]
    location: lab_area
    position: [-0.04, -0.18]
    liquid: {yellow: 80}
    vary: {x: [-0.015, 0.015], y: [-0.015, 0.015], yaw: [-3.14159, 3.14159]}
  - name: red_cup
    type: measuring_cup
    location: lab_area
    position: [0.11, 0.24]
    liquid: {red: 80}
    vary: {x: [-0.01, 0.01], y: [-0.01, 0.01], yaw: [-3.14159, 3.14159]}
  - name: mug
    type: mug
    location: lab_area
    position: [0.12, -0.22]
    vary: {x: [-0.01, 0.01], y: [-0.01, 0.01], yaw: [-3.14159, 3.14159]}
