format: delta-bt tree
version: 1
instruction: Can you make green liquid in the cylinder?
scene: config/scenes/chemical_lab.yaml
seed: null
goal:
- [liquid-color, cylinder, green]
- [poured, blue_beaker, cylinder]
- [poured, yellow_flask, cylinder]
databases: {trajectories: default}
blackboard:
  /plan/state:
  - [arm-ready]
  - [at, blue_beaker, lab_area]
  - [at, cylinder, lab_area]
  - [at, mug, lab_area]
  - [at, red_cup, lab_area]
  - [at, yellow_flask, lab_area]
  - [container, blue_beaker]
  - [container, cylinder]
  - [container, mug]
  - [container, red_cup]
  - [container, yellow_flask]
  - [facing, home]
  - [handempty]
  - [home-view, home]
tree:
  type: sequence
  name: plan
  children:
  - type: sequence
    name: (face lab_area home)
    children:
    - type: guard
      action: [face, lab_area, home]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [face, lab_area, home]
    - type: effects
      action: [face, lab_area, home]
  - type: sequence
    name: (lookfor blue_beaker lab_area)
    children:
    - type: guard
      action: [lookfor, blue_beaker, lab_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [lookfor, blue_beaker, lab_area]
    - type: effects
      action: [lookfor, blue_beaker, lab_area]
  - type: sequence
    name: (pick blue_beaker lab_area)
    children:
    - type: guard
      action: [pick, blue_beaker, lab_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [pick, blue_beaker, lab_area]
    - type: effects
      action: [pick, blue_beaker, lab_area]
  - type: sequence
    name: (lookfor cylinder lab_area)
    children:
    - type: guard
      action: [lookfor, cylinder, lab_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [lookfor, cylinder, lab_area]
    - type: effects
      action: [lookfor, cylinder, lab_area]
  - type: sequence
    name: (pour blue_beaker cylinder lab_area)
    children:
    - type: guard
      action: [pour, blue_beaker, cylinder, lab_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [pour, blue_beaker, cylinder, lab_area]
    - type: effects
      action: [pour, blue_beaker, cylinder, lab_area]
  - type: sequence
    name: (initpose lab_area home)
    children:
    - type: guard
      action: [initpose, lab_area, home]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [initpose, lab_area, home]
    - type: effects
      action: [initpose, lab_area, home]
  - type: sequence
    name: (placeback blue_beaker lab_area)
    children:
    - type: guard
      action: [placeback, blue_beaker, lab_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [placeback, blue_beaker, lab_area]
    - type: effects
      action: [placeback, blue_beaker, lab_area]
  - type: sequence
    name: (face lab_area home)
    children:
    - type: guard
      action: [face, lab_area, home]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [face, lab_area, home]
    - type: effects
      action: [face, lab_area, home]
  - type: sequence
    name: (lookfor yellow_flask lab_area)
    children:
    - type: guard
      action: [lookfor, yellow_flask, lab_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [lookfor, yellow_flask, lab_area]
    - type: effects
      action: [lookfor, yellow_flask, lab_area]
  - type: sequence
    name: (pick yellow_flask lab_area)
    children:
    - type: guard
      action: [pick, yellow_flask, lab_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [pick, yellow_flask, lab_area]
    - type: effects
      action: [pick, yellow_flask, lab_area]
  - type: sequence
    name: (pour yellow_flask cylinder lab_area)
    children:
    - type: guard
      action: [pour, yellow_flask, cylinder, lab_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [pour, yellow_flask, cylinder, lab_area]
    - type: effects
      action: [pour, yellow_flask, cylinder, lab_area]
  - type: sequence
    name: (initpose lab_area home)
    children:
    - type: guard
      action: [initpose, lab_area, home]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [initpose, lab_area, home]
    - type: effects
      action: [initpose, lab_area, home]
  - type: sequence
    name: (placeback yellow_flask lab_area)
    children:
    - type: guard
      action: [placeback, yellow_flask, lab_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [placeback, yellow_flask, lab_area]
    - type: effects
      action: [placeback, yellow_flask, lab_area]
