# The numbers of the robot's skill policies (grasp, place, carry, release and retreat), each with
# its unit and reason. Loaded into delta_bt.skill_config.SkillConfig; the modules that use a value
# name it in their docstrings. Nothing here is tuned to one scene, seed or object.
grasp:
  # m, opening beyond the object's diameter when approaching a grasp: 4 mm each side, twice the
  # last-inch tracking tolerance (2 mm) and ten times the median pose error. The 10 mm fingers
  # must also fit between the object and a tight shelf's divider (12.5-19.5 mm).
  clearance: 0.008
  # m, opening beyond the diameter tried first on a glass, where the space around it allows: 15 mm
  # each side lets the fingers pass a glass whose outline-based pose is off sideways by up to a
  # centimetre (the learned segmenter's edge bleeds a few pixels on one side).
  wide_clearance: 0.03
  # m, the fingers must stop within this of the object's width at its grasp band: the mesh
  # database's reconstructions are a few percent off in scale (about 3 mm on a 70 mm body), and
  # another object or a fixture between the fingers would stop them far from it.
  width_tolerance: 0.008
  # deg, other sides (about the object's axis, from facing the robot's base) a grasp, a pour or a
  # place of a symmetric object is tried from when every perturbation of the first fails: a
  # neighbour, a handle or the arm's reach may stand in the way of the first.
  turns_deg: [30.0, -30.0, 60.0, -60.0, 90.0, -90.0]
  # deg, the walls beside a grasp's entry turn it by at most this off the ray from the base: a
  # compartment 25 cm aside at 70 cm is 20 degrees off it; beyond that the arm reaches across itself.
  entry_max_turn_deg: 20.0
  # m, centring the fingers in their corridor keeps at least this between an inner face and the
  # object (the tracking tolerance is 2 mm).
  corridor_keep: 0.002
  # m, a grasp's last stretch runs straight along the grasp axis (a human's approach curves, the
  # fingers must enter a compartment between its dividers straight): 12 cm is the depth of a
  # bottle's compartment to its middle, plus the fingers' length.
  straight: 0.12
  # m, room left before the straight stretch for the tracker to turn onto it.
  straight_gap: 0.03
  # deg, when no side's level grasp is planned, the grasp tilted down about its closing axis by
  # each of these, tried in turn: an object low and far from the base (at a table's back edge), or
  # behind a taller one, is out of the level hand's reach, while the wrist above it is not; the
  # pads still close level on its sides (the closing axis stays horizontal). Past 60 degrees the
  # hand comes down on a body's top and, at 70 cm, out of the arm's reach.
  pitches_deg: [20.0, 40.0, 60.0]
perturb:
  # m and deg, the object-pose perturbations a skill's motion is tried at after the estimated pose,
  # in turn: each distance along each axis of the object, then each yaw both ways (a pose estimate's
  # error is a few mm and degrees; an opaque object's median is about 1 mm).
  translations: [0.005, 0.01]
  rotations_deg: [3.0, 6.0]
  # m and deg, none larger than these: beyond them the motion is for another object pose.
  max_translation: 0.015
  max_rotation_deg: 8.0
  # m and deg, on a skill's retry (attempt k, from 1), one perturbation of (k + 1) times these each
  # way: the first attempt's small ones failed, the next reaches farther.
  retry_translation: 0.005
  retry_rotation_deg: 3.0
corridor:
  # m, obstacles farther than this beyond a finger's outer face do not constrain it (twice the
  # finger's thickness).
  reach: 0.02
  # m, an obstacle on one side only: keep at least this between it and the finger (1.5 times the
  # tracking tolerance).
  one_sided_clearance: 0.003
  # a wall is a fixture whose longer horizontal side is at least this many times its shorter one
  # (a 15 mm divider 250 mm deep is 17 times; a 20 mm voxel run of a bottle is at most 5).
  wall_aspect: 4.0
place:
  # m, a placed object is released this far above its support: touching it would be a collision,
  # and a drop from up to 15 mm lands at the speed of a careful hand placement.
  release_height: 0.004
  # m, under a board, at least this much room above the placed object to lower it into place.
  min_room: 0.01
  # m, kept between the object's top and the board above it (twice the tracking's loose tolerance).
  board_keep: 0.01
  # m, a board over the spot counts when it overhangs the object's footprint grown by this (the
  # fingers beside the object, and its pose in the hand a centimetre off at most).
  board_reach: 0.02
  # m, the horizontal entry before a place lowered under a board, and the spacing of its poses.
  entry: 0.10
  entry_step: 0.01
  # m, kept between a placed object's footprint and each neighbour's (place between): the fingers
  # stand on the object's sides, not between it and them, so this covers the pose errors (a few
  # mm) of the three estimates.
  between_keep: 0.01
  # m, kept between a placed object's footprint and the one it is set in front of: the two pose
  # estimates' errors (a few mm each) and the fingers, which close across the row, not along it.
  front_keep: 0.015
  # m and deg: looking again after a place, the object must be seen within this distance of where
  # it was left and this tilt from upright. 3 cm is about ten times the median pose error and less
  # than any object's radius; 10 degrees is above the pose estimate's tilt error and below the 15
  # degrees past which an object of the catalogue falls.
  tolerance: 0.03
  tolerance_deg: 10.0
carry:
  # m, moves between views, and to a skill's last inch where they can, keep an object in the
  # gripper this far from everything: its pose in the hand is a couple of millimetres off, its
  # model a reconstruction whose detail is smoothed, and validation checks states 5 mm apart.
  transit_margin: 0.005
  # s, the global planner's time for a place or pour, more on each retry (a place at the back of a
  # shelf, near the arm's reach, leaves RRTConnect narrow passages).
  planning_s: 1.0
retreat:
  # m, straight tool motions, [back along the tool axis, up], tried in turn (the first free one is
  # made): the lift after a grasp, as high as a shelf board above allows ...
  lifts: [[0.0, 0.05], [0.0, 0.03], [0.0, 0.015]]
  # ... then back out of a compartment when there is room ...
  pick: [[0.12, 0.0], [0.06, 0.0]]
  # ... and after a release, back and up out of the way as far as the space allows.
  release: [[0.12, 0.0], [0.08, 0.0], [0.08, 0.06], [0.06, 0.1], [0.04, 0.15]]
  # m, how much wider than its grasp the hand opens to let go, tried widest first (up to the
  # gripper's stroke): the first that leaves the fingers clear of everything but the object. An
  # object a centimetre off where the robot believes it in the hand (a mug's handle misread, say)
  # keeps one finger at its side at a narrow opening, and backing away drags it over; between
  # neighbours on a shelf only the narrowest is free.
  release_openings: [0.03, 0.02]
clear:
  # m, a grasp's approach runs this far from the object's centre towards the robot's base: the
  # pick demonstration starts 10-12 cm back, and the gripper's body is as far again behind the
  # fingertips, above the table.
  corridor_length: 0.15
  # m, half the open hand's width across its approach: the 106 mm stroke and a 10 mm finger each
  # side, less a millimetre.
  hand_half_width: 0.062
  # m, an object set aside keeps this from every other object, the target and the corridor (the
  # perceived poses are a few millimetres off; the hand sets it down within a centimetre).
  keep: 0.02
  # m, a spot set aside on a location stands this far inside its edge, its footprint included.
  edge_margin: 0.01
  # m, the spacing of the spots tried.
  grid_step: 0.01
  # m, off its location an object is parked within this range of distances from the robot's
  # base: the Gen3 sets a bottle down comfortably 0.35-0.65 m out (its reach is 0.9 m).
  park_reach: [0.35, 0.65]
