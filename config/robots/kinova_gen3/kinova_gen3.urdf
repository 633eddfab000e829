<?xml version="1.0"?>
<!-- Kinova Gen3 7-DOF with a Robotis RH-P12-RN-like two-finger gripper and a ZED-Mini-like wrist stereo camera.
     Written for delta-bt from the published kinematic parameters (shared/reference/kinova-gen3-kinematics.md).
     The four continuous joints (1, 3, 5, 7) are given a finite planning range of +-2*pi as revolute joints.
     Collision geometry: primitive cylinders and boxes sized to the links, no vendor meshes.
     Gripper: fingers are prismatic joints along the closing axis (tool y); each joint value is half the
     opening width, 0 to 0.053 m (stroke 0 to 106 mm). Camera optical frames follow the ROS optical
     convention (z forward, x right, y down). -->
<robot name="kinova_gen3_rhp12rn">
  <link name="base_link">
    <inertial><origin xyz="0 0 0"/><mass value="1.697"/><inertia ixx="0.00339" iyy="0.00339" izz="0.00339" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.078215" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.15643"/></geometry></collision>
  </link>
  <link name="shoulder_link">
    <inertial><origin xyz="0 0 0"/><mass value="1.3773"/><inertia ixx="0.00275" iyy="0.00275" izz="0.00275" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.06419" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.12838"/></geometry></collision>
  </link>
  <link name="half_arm_1_link">
    <inertial><origin xyz="0 0 0"/><mass value="1.1636"/><inertia ixx="0.00233" iyy="0.00233" izz="0.00233" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 -0.10519 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.045" length="0.21038"/></geometry></collision>
  </link>
  <link name="half_arm_2_link">
    <inertial><origin xyz="0 0 0"/><mass value="1.1636"/><inertia ixx="0.00233" iyy="0.00233" izz="0.00233" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.10519" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.21038"/></geometry></collision>
  </link>
  <link name="forearm_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.9302"/><inertia ixx="0.00186" iyy="0.00186" izz="0.00186" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 -0.104215 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.04" length="0.20843"/></geometry></collision>
  </link>
  <link name="spherical_wrist_1_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.6781"/><inertia ixx="0.00136" iyy="0.00136" izz="0.00136" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.052965" rpy="0 0 0"/><geometry><cylinder radius="0.035" length="0.10593"/></geometry></collision>
  </link>
  <link name="spherical_wrist_2_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.6781"/><inertia ixx="0.00136" iyy="0.00136" izz="0.00136" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 -0.052965 0" rpy="1.57079633 0 0"/><geometry><cylinder radius="0.035" length="0.10593"/></geometry></collision>
  </link>
  <link name="bracelet_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.5006"/><inertia ixx="0.00100" iyy="0.00100" izz="0.00100" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 -0.0307625" rpy="0 0 0"/><geometry><cylinder radius="0.035" length="0.061525"/></geometry></collision>
  </link>
  <joint name="joint_1" type="revolute">  <!-- continuous on the robot; finite range for planning -->
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.15643" rpy="3.1416 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="0.8727" effort="39"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="shoulder_link"/><child link="half_arm_1_link"/>
    <origin xyz="0 0.005375 -0.12838" rpy="1.5708 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.41" upper="2.41" velocity="0.8727" effort="39"/>
  </joint>
  <joint name="joint_3" type="revolute">  <!-- continuous on the robot; finite range for planning -->
    <parent link="half_arm_1_link"/><child link="half_arm_2_link"/>
    <origin xyz="0 -0.21038 -0.006375" rpy="-1.5708 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="0.8727" effort="39"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="half_arm_2_link"/><child link="forearm_link"/>
    <origin xyz="0 0.006375 -0.21038" rpy="1.5708 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.66" upper="2.66" velocity="0.8727" effort="39"/>
  </joint>
  <joint name="joint_5" type="revolute">  <!-- continuous on the robot; finite range for planning -->
    <parent link="forearm_link"/><child link="spherical_wrist_1_link"/>
    <origin xyz="0 -0.20843 -0.006375" rpy="-1.5708 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="0.8727" effort="9"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="spherical_wrist_1_link"/><child link="spherical_wrist_2_link"/>
    <origin xyz="0 0.00017505 -0.10593" rpy="1.5708 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.23" upper="2.23" velocity="0.8727" effort="9"/>
  </joint>
  <joint name="joint_7" type="revolute">  <!-- continuous on the robot; finite range for planning -->
    <parent link="spherical_wrist_2_link"/><child link="bracelet_link"/>
    <origin xyz="0 -0.10593 -0.00017505" rpy="-1.5708 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="0.8727" effort="9"/>
  </joint>
  <link name="end_effector_link"/>
  <joint name="end_effector" type="fixed">
    <parent link="bracelet_link"/><child link="end_effector_link"/>
    <origin xyz="0 0 -0.061525" rpy="3.14159265 0 0"/>
  </joint>
  <!-- RH-P12-RN-like gripper: body 0.07 m long, fingers 0.08 m, flange to fingertip 0.15 m. -->
  <link name="gripper_base_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.5"/><inertia ixx="0.00100" iyy="0.00100" izz="0.00100" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0.035" rpy="0 0 0"/><geometry><box size="0.06 0.12 0.07"/></geometry></collision>
  </link>
  <joint name="gripper_mount" type="fixed">
    <parent link="end_effector_link"/><child link="gripper_base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="finger_left_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="0.00010" iyy="0.00010" izz="0.00010" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0.005 0.04" rpy="0 0 0"/><geometry><box size="0.02 0.01 0.08"/></geometry></collision>
  </link>
  <joint name="finger_left_joint" type="prismatic">
    <parent link="gripper_base_link"/><child link="finger_left_link"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.053" velocity="0.1" effort="30"/>
  </joint>
  <link name="finger_right_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="0.00010" iyy="0.00010" izz="0.00010" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 -0.005 0.04" rpy="0 0 0"/><geometry><box size="0.02 0.01 0.08"/></geometry></collision>
  </link>
  <joint name="finger_right_joint" type="prismatic">
    <parent link="gripper_base_link"/><child link="finger_right_link"/>
    <origin xyz="0 0 0.07" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.053" velocity="0.1" effort="30"/>
  </joint>
  <!-- Tool frame: between the fingertip pads, 0.135 m from the flange, z along the approach. -->
  <link name="tool_frame"/>
  <joint name="tool_frame_joint" type="fixed">
    <parent link="end_effector_link"/><child link="tool_frame"/>
    <origin xyz="0 0 0.135" rpy="0 0 0"/>
  </joint>
  <!-- ZED-Mini-like stereo camera above the gripper, looking along the tool z axis. -->
  <link name="camera_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.063"/><inertia ixx="0.00013" iyy="0.00013" izz="0.00013" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><box size="0.03 0.125 0.03"/></geometry></collision>
  </link>
  <joint name="camera_mount" type="fixed">
    <parent link="end_effector_link"/><child link="camera_link"/>
    <origin xyz="-0.055 0 0.04" rpy="0 0 0"/>
  </joint>
  <link name="camera_left_optical_frame"/>
  <joint name="camera_left_optical_joint" type="fixed">
    <parent link="camera_link"/><child link="camera_left_optical_frame"/>
    <origin xyz="0 0.0315 0.015" rpy="0 0 -1.57079633"/>
  </joint>
  <link name="camera_right_optical_frame"/>
  <joint name="camera_right_optical_joint" type="fixed">
    <parent link="camera_link"/><child link="camera_right_optical_frame"/>
    <origin xyz="0 -0.0315 0.015" rpy="0 0 -1.57079633"/>
  </joint>
</robot>
