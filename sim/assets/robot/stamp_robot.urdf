<?xml version="1.0"?>
<robot name="stamp_robot">
  <link name="world_link">
  <inertial><mass value="0.0"/><origin xyz="0 0 0"/><inertia ixx="0.000000" iyy="0.000000" izz="0.000000" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="base_x_link">
  <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.000100" iyy="0.000100" izz="0.000100" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="base_x" type="prismatic">
  <parent link="world_link"/><child link="base_x_link"/>
  <origin xyz="0 0 0" rpy="0 0 0"/>
  <axis xyz="1 0 0"/>
  <limit lower="-20.0" upper="20.0" velocity="0.8" effort="2000.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="base_y_link">
  <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.000100" iyy="0.000100" izz="0.000100" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="base_y" type="prismatic">
  <parent link="base_x_link"/><child link="base_y_link"/>
  <origin xyz="0 0 0" rpy="0 0 0"/>
  <axis xyz="0 1 0"/>
  <limit lower="-20.0" upper="20.0" velocity="0.8" effort="2000.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="base_link">
  <inertial><mass value="40.0"/><origin xyz="0 0 0"/><inertia ixx="0.040000" iyy="0.040000" izz="0.040000" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="base_link_v0"><origin xyz="0 0 0.16" rpy="0 0 0"/><geometry><box size="0.5 0.46 0.3"/></geometry><material name="m_base_link_0"><color rgba="0.92 0.92 0.92 1"/></material></visual>
  <collision name="base_link_c0"><origin xyz="0 0 0.16" rpy="0 0 0"/><geometry><box size="0.5 0.46 0.3"/></geometry></collision>
  </link>
  <joint name="base_yaw" type="revolute">
  <parent link="base_y_link"/><child link="base_link"/>
  <origin xyz="0 0 0" rpy="0 0 0"/>
  <axis xyz="0 0 1"/>
  <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="1.5" effort="2000.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="torso">
  <inertial><mass value="10.0"/><origin xyz="0 0 0"/><inertia ixx="0.010000" iyy="0.010000" izz="0.010000" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="torso_v0"><origin xyz="0 0 0.555" rpy="0 0 0"/><geometry><cylinder radius="0.08" length="0.45000000000000007"/></geometry><material name="m_torso_0"><color rgba="0.55 0.57 0.60 1"/></material></visual>
  <collision name="torso_c0"><origin xyz="0 0 0.555" rpy="0 0 0"/><geometry><cylinder radius="0.08" length="0.45000000000000007"/></geometry></collision>
  </link>
  <joint name="torso_joint" type="fixed">
  <parent link="base_link"/><child link="torso"/>
  <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="waist_yaw_link">
  <inertial><mass value="2.0"/><origin xyz="0 0 0"/><inertia ixx="0.002000" iyy="0.002000" izz="0.002000" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="waist_yaw" type="revolute">
  <parent link="torso"/><child link="waist_yaw_link"/>
  <origin xyz="0 0 0.78" rpy="0 0 0"/>
  <axis xyz="0 0 1"/>
  <limit lower="-1.57" upper="1.57" velocity="1.0" effort="300.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="chest">
  <inertial><mass value="8.0"/><origin xyz="0 0 0"/><inertia ixx="0.008000" iyy="0.008000" izz="0.008000" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="chest_v0"><origin xyz="0 0 0.19" rpy="0 0 0"/><geometry><box size="0.2 0.28 0.34"/></geometry><material name="m_chest_0"><color rgba="0.92 0.92 0.92 1"/></material></visual>
  <collision name="chest_c0"><origin xyz="0 0 0.19" rpy="0 0 0"/><geometry><box size="0.2 0.28 0.34"/></geometry></collision>
  <visual name="chest_v1"><origin xyz="0 0 0.47000000000000003" rpy="0 0 0"/><geometry><sphere radius="0.09"/></geometry><material name="m_chest_1"><color rgba="0.92 0.92 0.92 1"/></material></visual>
  <collision name="chest_c1"><origin xyz="0 0 0.47000000000000003" rpy="0 0 0"/><geometry><sphere radius="0.09"/></geometry></collision>
  </link>
  <joint name="waist_pitch" type="revolute">
  <parent link="waist_yaw_link"/><child link="chest"/>
  <origin xyz="0 0 0" rpy="0 0 0"/>
  <axis xyz="0 1 0"/>
  <limit lower="-0.2" upper="0.6" velocity="1.0" effort="300.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="left_shoulder">
  <inertial><mass value="1.5"/><origin xyz="0 0 0"/><inertia ixx="0.001500" iyy="0.001500" izz="0.001500" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="left_shoulder_v0"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.045"/></geometry><material name="m_left_shoulder_0"><color rgba="0.20 0.22 0.25 1"/></material></visual>
  <collision name="left_shoulder_c0"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.045"/></geometry></collision>
  </link>
  <joint name="left_j1" type="revolute">
  <parent link="chest"/><child link="left_shoulder"/>
  <origin xyz="0.05 0.22 0.27" rpy="0 0 0"/>
  <axis xyz="0 -1 0"/>
  <limit lower="-1.0" upper="3.0" velocity="1.5" effort="80.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="left_shoulder_roll">
  <inertial><mass value="0.5"/><origin xyz="0 0 0"/><inertia ixx="0.000500" iyy="0.000500" izz="0.000500" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="left_j2" type="revolute">
  <parent link="left_shoulder"/><child link="left_shoulder_roll"/>
  <origin xyz="0 0 0" rpy="0 0 0"/>
  <axis xyz="1 0 0"/>
  <limit lower="-1.0" upper="1.6" velocity="1.5" effort="80.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="left_upper_arm">
  <inertial><mass value="1.5"/><origin xyz="0 0 0"/><inertia ixx="0.001500" iyy="0.001500" izz="0.001500" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="left_upper_arm_v0"><origin xyz="0 0 -0.13" rpy="0 0 0"/><geometry><cylinder radius="0.035" length="0.16000000000000003"/></geometry><material name="m_left_upper_arm_0"><color rgba="0.55 0.57 0.60 1"/></material></visual>
  <collision name="left_upper_arm_c0"><origin xyz="0 0 -0.13" rpy="0 0 0"/><geometry><cylinder radius="0.035" length="0.16000000000000003"/></geometry></collision>
  </link>
  <joint name="left_j3" type="revolute">
  <parent link="left_shoulder_roll"/><child link="left_upper_arm"/>
  <origin xyz="0 0 0" rpy="0 0 0"/>
  <axis xyz="0 0 1"/>
  <limit lower="-3.0" upper="3.0" velocity="2.0" effort="40.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="left_elbow">
  <inertial><mass value="0.6"/><origin xyz="0 0 0"/><inertia ixx="0.000600" iyy="0.000600" izz="0.000600" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="left_elbow_v0"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry><material name="m_left_elbow_0"><color rgba="0.20 0.22 0.25 1"/></material></visual>
  <collision name="left_elbow_c0"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
  <joint name="left_j4" type="revolute">
  <parent link="left_upper_arm"/><child link="left_elbow"/>
  <origin xyz="0 0 -0.26" rpy="0 0 0"/>
  <axis xyz="0 -1 0"/>
  <limit lower="0.0" upper="2.5" velocity="2.0" effort="40.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="left_forearm">
  <inertial><mass value="1.0"/><origin xyz="0 0 0"/><inertia ixx="0.001000" iyy="0.001000" izz="0.001000" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="left_forearm_v0"><origin xyz="0 0 -0.135" rpy="0 0 0"/><geometry><cylinder radius="0.03" length="0.16999999999999998"/></geometry><material name="m_left_forearm_0"><color rgba="0.55 0.57 0.60 1"/></material></visual>
  <collision name="left_forearm_c0"><origin xyz="0 0 -0.135" rpy="0 0 0"/><geometry><cylinder radius="0.03" length="0.16999999999999998"/></geometry></collision>
  </link>
  <joint name="left_j5" type="revolute">
  <parent link="left_elbow"/><child link="left_forearm"/>
  <origin xyz="0 0 0" rpy="0 0 0"/>
  <axis xyz="0 0 1"/>
  <limit lower="-3.1" upper="3.1" velocity="2.5" effort="20.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="left_wrist">
  <inertial><mass value="0.5"/><origin xyz="0 0 0"/><inertia ixx="0.000500" iyy="0.000500" izz="0.000500" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="left_wrist_v0"><origin xyz="0 0 -0.024999999999999998" rpy="0 0 0"/><geometry><box size="0.05 0.12 0.04"/></geometry><material name="m_left_wrist_0"><color rgba="0.20 0.22 0.25 1"/></material></visual>
  <collision name="left_wrist_c0"><origin xyz="0 0 -0.024999999999999998" rpy="0 0 0"/><geometry><box size="0.05 0.12 0.04"/></geometry></collision>
  </link>
  <joint name="left_j6" type="revolute">
  <parent link="left_forearm"/><child link="left_wrist"/>
  <origin xyz="0 0 -0.24" rpy="0 0 0"/>
  <axis xyz="0 -1 0"/>
  <limit lower="-2.0" upper="2.0" velocity="2.5" effort="20.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="left_finger_1_link">
  <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.000100" iyy="0.000100" izz="0.000100" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="left_finger_1_link_v0"><origin xyz="0 0.006 -0.031" rpy="0 0 0"/><geometry><box size="0.025 0.01 0.06"/></geometry><material name="m_left_finger_1_link_0"><color rgba="0.95 0.55 0.15 1"/></material></visual>
  <collision name="left_finger_1_link_c0"><origin xyz="0 0.006 -0.031" rpy="0 0 0"/><geometry><box size="0.025 0.01 0.06"/></geometry></collision>
  </link>
  <joint name="left_finger_1" type="prismatic">
  <parent link="left_wrist"/><child link="left_finger_1_link"/>
  <origin xyz="0 0 -0.045" rpy="0 0 0"/>
  <axis xyz="0 1 0"/>
  <limit lower="0.0" upper="0.05" velocity="0.1" effort="40.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="left_finger_2_link">
  <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.000100" iyy="0.000100" izz="0.000100" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="left_finger_2_link_v0"><origin xyz="0 -0.006 -0.031" rpy="0 0 0"/><geometry><box size="0.025 0.01 0.06"/></geometry><material name="m_left_finger_2_link_0"><color rgba="0.95 0.55 0.15 1"/></material></visual>
  <collision name="left_finger_2_link_c0"><origin xyz="0 -0.006 -0.031" rpy="0 0 0"/><geometry><box size="0.025 0.01 0.06"/></geometry></collision>
  </link>
  <joint name="left_finger_2" type="prismatic">
  <parent link="left_wrist"/><child link="left_finger_2_link"/>
  <origin xyz="0 0 -0.045" rpy="0 0 0"/>
  <axis xyz="0 -1 0"/>
  <limit lower="0.0" upper="0.05" velocity="0.1" effort="40.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="left_tool">
  <inertial><mass value="0.01"/><origin xyz="0 0 0"/><inertia ixx="0.000010" iyy="0.000010" izz="0.000010" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="left_tool_joint" type="fixed">
  <parent link="left_wrist"/><child link="left_tool"/>
  <origin xyz="0 0 -0.085" rpy="3.141592653589793 0 0"/>
  </joint>
  <link name="right_shoulder">
  <inertial><mass value="1.5"/><origin xyz="0 0 0"/><inertia ixx="0.001500" iyy="0.001500" izz="0.001500" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="right_shoulder_v0"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.045"/></geometry><material name="m_right_shoulder_0"><color rgba="0.20 0.22 0.25 1"/></material></visual>
  <collision name="right_shoulder_c0"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.045"/></geometry></collision>
  </link>
  <joint name="right_j1" type="revolute">
  <parent link="chest"/><child link="right_shoulder"/>
  <origin xyz="0.05 -0.22 0.27" rpy="0 0 0"/>
  <axis xyz="0 -1 0"/>
  <limit lower="-1.0" upper="3.0" velocity="1.5" effort="80.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="right_shoulder_roll">
  <inertial><mass value="0.5"/><origin xyz="0 0 0"/><inertia ixx="0.000500" iyy="0.000500" izz="0.000500" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="right_j2" type="revolute">
  <parent link="right_shoulder"/><child link="right_shoulder_roll"/>
  <origin xyz="0 0 0" rpy="0 0 0"/>
  <axis xyz="-1 0 0"/>
  <limit lower="-1.0" upper="1.6" velocity="1.5" effort="80.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="right_upper_arm">
  <inertial><mass value="1.5"/><origin xyz="0 0 0"/><inertia ixx="0.001500" iyy="0.001500" izz="0.001500" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="right_upper_arm_v0"><origin xyz="0 0 -0.13" rpy="0 0 0"/><geometry><cylinder radius="0.035" length="0.16000000000000003"/></geometry><material name="m_right_upper_arm_0"><color rgba="0.55 0.57 0.60 1"/></material></visual>
  <collision name="right_upper_arm_c0"><origin xyz="0 0 -0.13" rpy="0 0 0"/><geometry><cylinder radius="0.035" length="0.16000000000000003"/></geometry></collision>
  </link>
  <joint name="right_j3" type="revolute">
  <parent link="right_shoulder_roll"/><child link="right_upper_arm"/>
  <origin xyz="0 0 0" rpy="0 0 0"/>
  <axis xyz="0 0 1"/>
  <limit lower="-3.0" upper="3.0" velocity="2.0" effort="40.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="right_elbow">
  <inertial><mass value="0.6"/><origin xyz="0 0 0"/><inertia ixx="0.000600" iyy="0.000600" izz="0.000600" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="right_elbow_v0"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry><material name="m_right_elbow_0"><color rgba="0.20 0.22 0.25 1"/></material></visual>
  <collision name="right_elbow_c0"><origin xyz="0 0 0" rpy="0 0 0"/><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
  <joint name="right_j4" type="revolute">
  <parent link="right_upper_arm"/><child link="right_elbow"/>
  <origin xyz="0 0 -0.26" rpy="0 0 0"/>
  <axis xyz="0 -1 0"/>
  <limit lower="0.0" upper="2.5" velocity="2.0" effort="40.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="right_forearm">
  <inertial><mass value="1.0"/><origin xyz="0 0 0"/><inertia ixx="0.001000" iyy="0.001000" izz="0.001000" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="right_forearm_v0"><origin xyz="0 0 -0.135" rpy="0 0 0"/><geometry><cylinder radius="0.03" length="0.16999999999999998"/></geometry><material name="m_right_forearm_0"><color rgba="0.55 0.57 0.60 1"/></material></visual>
  <collision name="right_forearm_c0"><origin xyz="0 0 -0.135" rpy="0 0 0"/><geometry><cylinder radius="0.03" length="0.16999999999999998"/></geometry></collision>
  </link>
  <joint name="right_j5" type="revolute">
  <parent link="right_elbow"/><child link="right_forearm"/>
  <origin xyz="0 0 0" rpy="0 0 0"/>
  <axis xyz="0 0 1"/>
  <limit lower="-3.1" upper="3.1" velocity="2.5" effort="20.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="right_wrist">
  <inertial><mass value="0.5"/><origin xyz="0 0 0"/><inertia ixx="0.000500" iyy="0.000500" izz="0.000500" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="right_wrist_v0"><origin xyz="0 0 -0.024999999999999998" rpy="0 0 0"/><geometry><box size="0.05 0.12 0.04"/></geometry><material name="m_right_wrist_0"><color rgba="0.20 0.22 0.25 1"/></material></visual>
  <collision name="right_wrist_c0"><origin xyz="0 0 -0.024999999999999998" rpy="0 0 0"/><geometry><box size="0.05 0.12 0.04"/></geometry></collision>
  </link>
  <joint name="right_j6" type="revolute">
  <parent link="right_forearm"/><child link="right_wrist"/>
  <origin xyz="0 0 -0.24" rpy="0 0 0"/>
  <axis xyz="0 -1 0"/>
  <limit lower="-2.0" upper="2.0" velocity="2.5" effort="20.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="right_finger_1_link">
  <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.000100" iyy="0.000100" izz="0.000100" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="right_finger_1_link_v0"><origin xyz="0 0.006 -0.031" rpy="0 0 0"/><geometry><box size="0.025 0.01 0.06"/></geometry><material name="m_right_finger_1_link_0"><color rgba="0.95 0.55 0.15 1"/></material></visual>
  <collision name="right_finger_1_link_c0"><origin xyz="0 0.006 -0.031" rpy="0 0 0"/><geometry><box size="0.025 0.01 0.06"/></geometry></collision>
  </link>
  <joint name="right_finger_1" type="prismatic">
  <parent link="right_wrist"/><child link="right_finger_1_link"/>
  <origin xyz="0 0 -0.045" rpy="0 0 0"/>
  <axis xyz="0 1 0"/>
  <limit lower="0.0" upper="0.05" velocity="0.1" effort="40.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="right_finger_2_link">
  <inertial><mass value="0.1"/><origin xyz="0 0 0"/><inertia ixx="0.000100" iyy="0.000100" izz="0.000100" ixy="0" ixz="0" iyz="0"/></inertial>
  <visual name="right_finger_2_link_v0"><origin xyz="0 -0.006 -0.031" rpy="0 0 0"/><geometry><box size="0.025 0.01 0.06"/></geometry><material name="m_right_finger_2_link_0"><color rgba="0.95 0.55 0.15 1"/></material></visual>
  <collision name="right_finger_2_link_c0"><origin xyz="0 -0.006 -0.031" rpy="0 0 0"/><geometry><box size="0.025 0.01 0.06"/></geometry></collision>
  </link>
  <joint name="right_finger_2" type="prismatic">
  <parent link="right_wrist"/><child link="right_finger_2_link"/>
  <origin xyz="0 0 -0.045" rpy="0 0 0"/>
  <axis xyz="0 -1 0"/>
  <limit lower="0.0" upper="0.05" velocity="0.1" effort="40.0"/>
  <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <link name="right_tool">
  <inertial><mass value="0.01"/><origin xyz="0 0 0"/><inertia ixx="0.000010" iyy="0.000010" izz="0.000010" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="right_tool_joint" type="fixed">
  <parent link="right_wrist"/><child link="right_tool"/>
  <origin xyz="0 0 -0.085" rpy="3.141592653589793 0 0"/>
  </joint>
</robot>
