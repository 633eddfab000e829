format: delta-bt tree
version: 1
instruction: Arrange the bottles on the staging area to the shelf in a straight row as shown in the reference image, placing
  each one directly in front of the previous one.
scene: config/scenes/grocery_stocking.yaml
seed: null
goal:
- [at, cola_bottle, shelf]
- [at, cola_bottle_2, shelf]
- [at, glass_bottle, shelf]
- [at, juice_bottle, shelf]
- [handempty]
- [in-front-of, cola_bottle_2, glass_bottle]
- [in-front-of, glass_bottle, juice_bottle]
- [in-front-of, juice_bottle, cola_bottle]
databases: {trajectories: default}
blackboard:
  /plan/state:
  - [arm-ready]
  - [at, cola_bottle, staging_area]
  - [at, cola_bottle_2, staging_area]
  - [at, glass_bottle, staging_area]
  - [at, juice_bottle, staging_area]
  - [container, cola_bottle]
  - [container, cola_bottle_2]
  - [container, glass_bottle]
  - [container, juice_bottle]
  - [facing, home]
  - [handempty]
  - [home-view, home]
tree:
  type: sequence
  name: plan
  children:
  - type: sequence
    name: (face staging_area home)
    children:
    - type: guard
      action: [face, staging_area, home]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [face, staging_area, home]
    - type: effects
      action: [face, staging_area, home]
  - type: sequence
    name: (lookfor cola_bottle staging_area)
    children:
    - type: guard
      action: [lookfor, cola_bottle, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [lookfor, cola_bottle, staging_area]
    - type: effects
      action: [lookfor, cola_bottle, staging_area]
  - type: sequence
    name: (pick cola_bottle staging_area)
    children:
    - type: guard
      action: [pick, cola_bottle, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [pick, cola_bottle, staging_area]
    - type: effects
      action: [pick, cola_bottle, staging_area]
  - type: sequence
    name: (face shelf staging_area)
    children:
    - type: guard
      action: [face, shelf, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [face, shelf, staging_area]
    - type: effects
      action: [face, shelf, staging_area]
  - type: sequence
    name: (lookforat shelf)
    children:
    - type: guard
      action: [lookforat, shelf]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [lookforat, shelf]
    - type: effects
      action: [lookforat, shelf]
  - type: sequence
    name: (place cola_bottle shelf staging_area)
    children:
    - type: guard
      action: [place, cola_bottle, shelf, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [place, cola_bottle, shelf, staging_area]
    - type: effects
      action: [place, cola_bottle, shelf, staging_area]
  - type: sequence
    name: (face staging_area shelf)
    children:
    - type: guard
      action: [face, staging_area, shelf]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [face, staging_area, shelf]
    - type: effects
      action: [face, staging_area, shelf]
  - type: sequence
    name: (lookfor juice_bottle staging_area)
    children:
    - type: guard
      action: [lookfor, juice_bottle, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [lookfor, juice_bottle, staging_area]
    - type: effects
      action: [lookfor, juice_bottle, staging_area]
  - type: sequence
    name: (pick juice_bottle staging_area)
    children:
    - type: guard
      action: [pick, juice_bottle, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [pick, juice_bottle, staging_area]
    - type: effects
      action: [pick, juice_bottle, staging_area]
  - type: sequence
    name: (face shelf staging_area)
    children:
    - type: guard
      action: [face, shelf, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [face, shelf, staging_area]
    - type: effects
      action: [face, shelf, staging_area]
  - type: sequence
    name: (placeinfront juice_bottle cola_bottle shelf staging_area)
    children:
    - type: guard
      action: [placeinfront, juice_bottle, cola_bottle, shelf, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [placeinfront, juice_bottle, cola_bottle, shelf, staging_area]
    - type: effects
      action: [placeinfront, juice_bottle, cola_bottle, shelf, staging_area]
  - type: sequence
    name: (face staging_area shelf)
    children:
    - type: guard
      action: [face, staging_area, shelf]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [face, staging_area, shelf]
    - type: effects
      action: [face, staging_area, shelf]
  - type: sequence
    name: (lookfor glass_bottle staging_area)
    children:
    - type: guard
      action: [lookfor, glass_bottle, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [lookfor, glass_bottle, staging_area]
    - type: effects
      action: [lookfor, glass_bottle, staging_area]
  - type: sequence
    name: (pick glass_bottle staging_area)
    children:
    - type: guard
      action: [pick, glass_bottle, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [pick, glass_bottle, staging_area]
    - type: effects
      action: [pick, glass_bottle, staging_area]
  - type: sequence
    name: (face shelf staging_area)
    children:
    - type: guard
      action: [face, shelf, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [face, shelf, staging_area]
    - type: effects
      action: [face, shelf, staging_area]
  - type: sequence
    name: (placeinfront glass_bottle juice_bottle shelf staging_area)
    children:
    - type: guard
      action: [placeinfront, glass_bottle, juice_bottle, shelf, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [placeinfront, glass_bottle, juice_bottle, shelf, staging_area]
    - type: effects
      action: [placeinfront, glass_bottle, juice_bottle, shelf, staging_area]
  - type: sequence
    name: (face staging_area shelf)
    children:
    - type: guard
      action: [face, staging_area, shelf]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [face, staging_area, shelf]
    - type: effects
      action: [face, staging_area, shelf]
  - type: sequence
    name: (lookfor cola_bottle_2 staging_area)
    children:
    - type: guard
      action: [lookfor, cola_bottle_2, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [lookfor, cola_bottle_2, staging_area]
    - type: effects
      action: [lookfor, cola_bottle_2, staging_area]
  - type: sequence
    name: (pick cola_bottle_2 staging_area)
    children:
    - type: guard
      action: [pick, cola_bottle_2, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [pick, cola_bottle_2, staging_area]
    - type: effects
      action: [pick, cola_bottle_2, staging_area]
  - type: sequence
    name: (face shelf staging_area)
    children:
    - type: guard
      action: [face, shelf, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [face, shelf, staging_area]
    - type: effects
      action: [face, shelf, staging_area]
  - type: sequence
    name: (placeinfront cola_bottle_2 glass_bottle shelf staging_area)
    children:
    - type: guard
      action: [placeinfront, cola_bottle_2, glass_bottle, shelf, staging_area]
    - type: retry
      attempts: 3
      child:
        type: skill
        action: [placeinfront, cola_bottle_2, glass_bottle, shelf, staging_area]
    - type: effects
      action: [placeinfront, cola_bottle_2, glass_bottle, shelf, staging_area]
