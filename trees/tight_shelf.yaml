format: delta-bt tree
version: 1
instruction: Place the beaker from the shelf onto the coaster.
scene: config/scenes/tight_shelf.yaml
seed: null
goal:
- [at, beaker, coaster]
- [handempty]
databases: {trajectories: default}
blackboard:
  /plan/state:
  - [arm-ready]
  - [at, beaker, shelf]
  - [at, cola_bottle, shelf]
  - [at, juice_bottle, shelf]
  - [container, beaker]
  - [container, cola_bottle]
  - [container, juice_bottle]
  - [facing, home]
  - [handempty]
  - [home-view, home]
tree:
  type: sequence
  name: plan
  children:
  - type: sequence
    name: (face shelf home)
    children:
    - type: guard
      action: [face, shelf, home]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [face, shelf, home]
    - type: effects
      action: [face, shelf, home]
  - type: sequence
    name: (lookfor beaker shelf)
    children:
    - type: guard
      action: [lookfor, beaker, shelf]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [lookfor, beaker, shelf]
    - type: effects
      action: [lookfor, beaker, shelf]
  - type: sequence
    name: (pick beaker shelf)
    children:
    - type: guard
      action: [pick, beaker, shelf]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [pick, beaker, shelf]
    - type: effects
      action: [pick, beaker, shelf]
  - type: sequence
    name: (face coaster shelf)
    children:
    - type: guard
      action: [face, coaster, shelf]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [face, coaster, shelf]
    - type: effects
      action: [face, coaster, shelf]
  - type: sequence
    name: (lookforat coaster)
    children:
    - type: guard
      action: [lookforat, coaster]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [lookforat, coaster]
    - type: effects
      action: [lookforat, coaster]
  - type: sequence
    name: (place beaker coaster shelf)
    children:
    - type: guard
      action: [place, beaker, coaster, shelf]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [place, beaker, coaster, shelf]
    - type: effects
      action: [place, beaker, coaster, shelf]
