<?xml version="1.0"?>
<!-- Universal Robots UR5e, from its published standard Denavit-Hartenberg parameters
     (frame i from frame i-1: RotZ(theta_i) TransZ(d_i) TransX(a_i) RotX(alpha_i)):
     d = [0.1625, 0, 0, 0.1333, 0.0997, 0.0996] m, a = [0, -0.425, -0.3922, 0, 0, 0] m,
     alpha = [pi/2, 0, 0, pi/2, -pi/2, 0] rad. Joint i+1 sits at origin xyz = (a_i, 0, d_i),
     rpy = (alpha_i, 0, 0) of link i, axis z; tool0 (the flange, z out of it) is (a_6, 0, d_6)
     after wrist_3_joint. base_link is the DH base frame (z up, x towards the zero pose's arm);
     `base` is the controller's base frame (rotated by pi about z), a fixed side branch.
     Limits as in Universal Robots' ROS 2 description (ur5e joint_limits.yaml): every joint
     +-2 pi rad except the elbow, +-pi rad (the arm folds onto itself beyond); 180 deg/s
     (pi rad/s) for every joint; efforts 150 N m (base, shoulder, elbow) and 28 N m (wrists).
     No acceleration or jerk limits are published: the scenario's [robot] defaults apply. -->
<robot name="ur5e">
  <link name="base_link"/>
  <link name="shoulder_link"/>
  <link name="upper_arm_link"/>
  <link name="forearm_link"/>
  <link name="wrist_1_link"/>
  <link name="wrist_2_link"/>
  <link name="wrist_3_link"/>
  <link name="flange"/>
  <link name="tool0"/>
  <link name="base"/>
  <joint name="shoulder_pan_joint" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <origin xyz="0 0 0.1625" rpy="1.5707963267948966 0 0"/>
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.141592653589793"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="150" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/>
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <origin xyz="0 0 0.1333" rpy="1.5707963267948966 0 0"/>
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <origin xyz="0 0 0.0997" rpy="-1.5707963267948966 0 0"/>
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.141592653589793"/>
  </joint>
  <joint name="wrist_3_link-flange_fixed_joint" type="fixed">
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
    <parent link="wrist_3_link"/>
    <child link="flange"/>
  </joint>
  <joint name="flange-tool0_fixed_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="flange"/>
    <child link="tool0"/>
  </joint>
  <joint name="base_link-base_fixed_joint" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 3.141592653589793"/>
    <parent link="base_link"/>
    <child link="base"/>
  </joint>
</robot>
