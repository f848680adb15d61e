<?xml version="1.0"?>
<!-- A test arm mixing revolute, continuous and prismatic joints, axes that are
     not z (one not normalised, one along -z), fixed joints between movable
     ones, a fixed joint above the base link and a side branch. -->
<robot name="mixed_chain">
  <link name="world"/>
  <link name="base"/>
  <link name="link1"/>
  <link name="link1_offset"/>
  <link name="link2"/>
  <link name="sensor"/>
  <link name="link3"/>
  <link name="link4"/>
  <link name="link5"/>
  <link name="link6"/>
  <link name="flange"/>
  <joint name="world_to_base" type="fixed">
    <origin xyz="0.1 -0.2 0.3" rpy="0.1 0.2 0.3"/>
    <parent link="world"/>
    <child link="base"/>
  </joint>
  <joint name="joint1" type="revolute">
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <parent link="base"/>
    <child link="link1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="10" velocity="2"/>
  </joint>
  <joint name="link1_offset_joint" type="fixed">
    <origin xyz="0.05 0 0.1" rpy="0.3 -0.2 0.5"/>
    <parent link="link1"/>
    <child link="link1_offset"/>
  </joint>
  <joint name="joint2" type="prismatic">
    <origin xyz="0.1 0 0" rpy="0 0 0"/>
    <parent link="link1_offset"/>
    <child link="link2"/>
    <axis xyz="1 1 0"/>
    <limit lower="-0.2" upper="0.3" effort="100" velocity="0.5"/>
  </joint>
  <joint name="sensor_joint" type="fixed">
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
    <parent link="link2"/>
    <child link="sensor"/>
  </joint>
  <joint name="joint3" type="revolute">
    <origin xyz="0 0.1 0.2" rpy="0.4 0.1 -0.3"/>
    <parent link="link2"/>
    <child link="link3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="1.5" effort="10" velocity="1.5"/>
  </joint>
  <joint name="joint4" type="continuous">
    <origin xyz="0.25 0 0" rpy="0 0 0"/>
    <parent link="link3"/>
    <child link="link4"/>
    <axis xyz="1 0 0"/>
    <limit effort="10" velocity="3"/>
  </joint>
  <joint name="joint5" type="prismatic">
    <origin xyz="0 0.05 0.1" rpy="0 0.5 0"/>
    <parent link="link4"/>
    <child link="link5"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.15" effort="100" velocity="0.25"/>
  </joint>
  <joint name="joint6" type="revolute">
    <origin xyz="0.1 0 0" rpy="-0.2 0 0.9"/>
    <parent link="link5"/>
    <child link="link6"/>
    <axis xyz="-1 2 0.5"/>
    <limit lower="-2" upper="2" effort="10" velocity="2.5"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <origin xyz="0 0 0.08" rpy="0 0 0.7"/>
    <parent link="link6"/>
    <child link="flange"/>
  </joint>
</robot>
