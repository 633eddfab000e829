# Kinova Gen3 7-DOF + RH-P12-RN-like gripper + ZED-Mini-like camera. See config/README.md.
urdf: kinova_gen3.urdf
camera: camera.yaml
base_frame: base_link
flange_frame: end_effector_link
tool_frame: tool_frame
arm_joints: [joint_1, joint_2, joint_3, joint_4, joint_5, joint_6, joint_7]
gripper:
  finger_joints: [finger_left_joint, finger_right_joint]
  max_width: 0.106          # m, RH-P12-RN stroke
  pad_width: 0.02           # m, finger pad extent along tool x
  pad_z_range: [-0.065, 0.015]   # m, finger pad extent along tool z (inner finger faces), relative to the tool frame
named_configurations:
  home: [0.0, 0.26, 3.14, -2.27, 0.0, 0.96, 1.57]
  retract: [0.0, -0.35, 3.14, -2.54, 0.0, -0.87, 1.57]
# Self-collision pairs checked by the simulator and the motion planner: every pair of links at
# least two movable joints apart, except the gripper's own parts (fingers, body, camera), which
# are rigidly mounted or slide against each other by design. Adjacent links overlap at their
# joints and are never checked. (Derived once by sampling 3000 configurations; listed explicitly.)
collision_pairs:
  - [base_link, half_arm_1_link]
  - [base_link, half_arm_2_link]
  - [base_link, forearm_link]
  - [base_link, spherical_wrist_1_link]
  - [base_link, spherical_wrist_2_link]
  - [base_link, bracelet_link]
  - [base_link, gripper_base_link]
  - [base_link, finger_left_link]
  - [base_link, finger_right_link]
  - [base_link, camera_link]
  - [shoulder_link, half_arm_2_link]
  - [shoulder_link, forearm_link]
  - [shoulder_link, spherical_wrist_1_link]
  - [shoulder_link, spherical_wrist_2_link]
  - [shoulder_link, bracelet_link]
  - [shoulder_link, gripper_base_link]
  - [shoulder_link, finger_left_link]
  - [shoulder_link, finger_right_link]
  - [shoulder_link, camera_link]
  - [half_arm_1_link, forearm_link]
  - [half_arm_1_link, spherical_wrist_1_link]
  - [half_arm_1_link, spherical_wrist_2_link]
  - [half_arm_1_link, bracelet_link]
  - [half_arm_1_link, gripper_base_link]
  - [half_arm_1_link, finger_left_link]
  - [half_arm_1_link, finger_right_link]
  - [half_arm_1_link, camera_link]
  - [half_arm_2_link, spherical_wrist_1_link]
  - [half_arm_2_link, spherical_wrist_2_link]
  - [half_arm_2_link, bracelet_link]
  - [half_arm_2_link, gripper_base_link]
  - [half_arm_2_link, finger_left_link]
  - [half_arm_2_link, finger_right_link]
  - [half_arm_2_link, camera_link]
  - [forearm_link, spherical_wrist_2_link]
  - [forearm_link, bracelet_link]
  - [forearm_link, gripper_base_link]
  - [forearm_link, finger_left_link]
  - [forearm_link, finger_right_link]
  - [forearm_link, camera_link]
  - [spherical_wrist_1_link, bracelet_link]
  - [spherical_wrist_1_link, gripper_base_link]
  - [spherical_wrist_1_link, finger_left_link]
  - [spherical_wrist_1_link, finger_right_link]
  - [spherical_wrist_1_link, camera_link]
  - [spherical_wrist_2_link, finger_left_link]
  - [spherical_wrist_2_link, finger_right_link]
