# Tolerances of the kinematic simulator's rules (delta_bt/sim/rules.py). Each comes from the
# hardware or from plain physics, with its reasoning; none is tuned to make a method look good.
grasp:
  # A parallel-jaw grasp on a body of revolution holds while the squeeze stays inside the pads'
  # friction cone. Silicone-on-glass friction is about 0.5 (cone half-angle 26.6 deg); 15 deg
  # leaves margin for the object's weight acting along the tilted axis.
  max_axis_tilt_deg: 15.0
  # Contact must run along at least 5 mm of the object's axis on the pads (about a quarter of
  # the 20 mm pad width): shorter, and the object pivots about a point contact.
  min_contact_length: 0.005
  # Squeeze: the fingers stop when they touch; the closed width is the object's diameter at the
  # contact, which must be above the gripper's minimum and below its 106 mm stroke.
  min_width: 0.004
place:
  # Released objects fall freely onto the support below. From 15 mm they land at 0.54 m/s
  # (sqrt(2 g h)), the speed of a careful hand placement; glassware dropped from higher bounces
  # and may topple.
  max_release_height: 0.015
  # An object released tilted settles upright only while its tilt is well inside its static
  # tipping angle; the narrowest objects (40 mm base, centre of mass about 80 mm up) tip at
  # about 26 deg, and landing adds a rocking motion: 8 deg.
  max_tilt_deg: 8.0
  # The centre of mass must lie at least this far inside the support's edge (m).
  support_margin: 0.005
  # A release that leaves the object interpenetrating another body is unstable (it is shoved).
  floor_z: -0.75          # m, the floor below the table: where dropped objects end up
pour:
  # Liquid leaves over the rim once the tilt passes the threshold where the tilted surface meets
  # the rim (the cavity near the rim approximated as a cylinder of the rim's inner radius). The
  # flow grows with the tilt past it and saturates at max_flow_ml_s, a gentle pour from a
  # beaker, full_flow_extra_deg past the threshold.
  max_flow_ml_s: 60.0
  full_flow_extra_deg: 20.0
  # The stream leaves at the rim's lowest point and falls vertically; it lands in a container
  # when it is above the container's rim and within its opening less the stream's radius.
  stream_radius: 0.004
  # A container must be upright within this tilt to catch liquid (deg).
  max_receiver_tilt_deg: 30.0
execution:
  # Collision checking resolution: no joint moves more than this between checked states (rad);
  # 5 mrad moves a point 0.9 m from the shoulder by 4.5 mm, below the 12 mm finger-to-shelf gaps.
  max_step_rad: 0.005
  # Velocity limit check: finite-difference joint speed between samples may exceed the URDF
  # limit by this fraction (controller tracking slack).
  velocity_tolerance: 0.01
  # The first sample must match the current joint state within this (rad).
  start_tolerance: 0.01
  # Gripper opening is checked for collisions in steps of this width (m).
  gripper_step: 0.002
