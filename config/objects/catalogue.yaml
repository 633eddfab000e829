# Manipulable objects, like the nine of the DeLTa paper (Fig. 6): six transparent, three opaque.
# Each is a revolved (r, z) profile in metres, canonical frame at the base centre, z up.
# The profile runs from the axis at the base, up the outside to the rim, down the inside to the
# cavity floor and back to the axis (see delta_bt/world/objects.py). The opening (rim) and the
# liquid capacity are derived from it. grasp_band: heights (m) where the fingers may hold it.
# color: RGBA; for transparent glass the alpha is the glass's opacity in renders.
objects:
  wine_glass:
    category: wine_glass
    material: transparent
    color: [0.90, 0.95, 1.00, 0.20]
    description: stemmed wine glass, bowl 72 mm across
    profile: [[0, 0], [0.034, 0], [0.034, 0.004], [0.006, 0.012], [0.005, 0.07], [0.020, 0.08],
              [0.032, 0.10], [0.036, 0.125], [0.034, 0.16], [0.031, 0.19],
              [0.029, 0.19], [0.032, 0.16], [0.034, 0.125], [0.030, 0.10], [0.017, 0.083], [0, 0.078]]
    grasp_band: [0.09, 0.15]
  beaker:
    category: beaker
    material: transparent
    color: [0.88, 0.95, 1.00, 0.20]
    description: 250 mL-class low-form beaker, 70 mm across
    profile: [[0, 0], [0.035, 0], [0.035, 0.10], [0.033, 0.10], [0.033, 0.003], [0, 0.003]]
    grasp_band: [0.02, 0.085]
  erlenmeyer_flask:
    category: flask
    material: transparent
    color: [0.88, 0.95, 1.00, 0.20]
    description: conical flask held by its 32 mm neck
    profile: [[0, 0], [0.042, 0], [0.042, 0.01], [0.016, 0.105], [0.016, 0.14],
              [0.014, 0.14], [0.014, 0.105], [0.040, 0.012], [0, 0.003]]
    grasp_band: [0.108, 0.137]
  graduated_cylinder:
    category: cylinder
    material: transparent
    color: [0.88, 0.95, 1.00, 0.20]
    description: tall graduated cylinder on an 80 mm foot, 40 mm tube
    profile: [[0, 0], [0.040, 0], [0.040, 0.008], [0.020, 0.012], [0.020, 0.26],
              [0.018, 0.26], [0.018, 0.012], [0, 0.012]]
    grasp_band: [0.05, 0.22]
  glass_bottle:
    category: bottle
    material: transparent
    color: [0.85, 0.95, 0.90, 0.25]
    description: clear glass bottle, 70 mm body
    profile: [[0, 0], [0.035, 0], [0.035, 0.15], [0.013, 0.19], [0.013, 0.23],
              [0.010, 0.23], [0.010, 0.19], [0.032, 0.15], [0.032, 0.004], [0, 0.004]]
    grasp_band: [0.03, 0.14]
  measuring_cup:
    category: cup
    material: transparent
    color: [0.90, 0.95, 1.00, 0.20]
    description: wide glass measuring cup, 90 mm across
    profile: [[0, 0], [0.045, 0], [0.045, 0.09], [0.042, 0.09], [0.042, 0.004], [0, 0.004]]
    grasp_band: [0.02, 0.075]
  measuring_jug:
    category: jug
    material: transparent
    color: [0.90, 0.95, 1.00, 0.20]
    description: glass measuring jug with a handle, 84 mm across
    profile: [[0, 0], [0.042, 0], [0.042, 0.10], [0.039, 0.10], [0.039, 0.004], [0, 0.004]]
    grasp_band: [0.02, 0.08]
    handle: {radius: 0.03, tube_radius: 0.006, height: 0.055}
  cola_bottle:
    category: bottle
    material: opaque
    color: [0.55, 0.08, 0.05, 1.0]
    description: plastic cola bottle with a label, 66 mm body
    profile: [[0, 0], [0.033, 0], [0.033, 0.15], [0.012, 0.19], [0.012, 0.215],
              [0.010, 0.215], [0.010, 0.19], [0.031, 0.15], [0.031, 0.003], [0, 0.003]]
    grasp_band: [0.03, 0.14]
  juice_bottle:
    category: bottle
    material: opaque
    color: [0.95, 0.55, 0.10, 1.0]
    description: juice bottle, 72 mm body, wide neck
    profile: [[0, 0], [0.036, 0], [0.036, 0.14], [0.017, 0.175], [0.017, 0.20],
              [0.015, 0.20], [0.015, 0.175], [0.034, 0.14], [0.034, 0.003], [0, 0.003]]
    grasp_band: [0.03, 0.13]
  mug:
    category: mug
    material: opaque
    color: [0.92, 0.92, 0.88, 1.0]
    description: ceramic mug with a handle, 80 mm across
    profile: [[0, 0], [0.040, 0], [0.040, 0.095], [0.036, 0.095], [0.036, 0.006], [0, 0.006]]
    grasp_band: [0.02, 0.085]
    handle: {radius: 0.03, tube_radius: 0.006, height: 0.05}
