<?xml version="1.0"?>
<!-- graspkit test fixture, written by hand: a wrist joint (a base joint: it moves the palm)
     and three fingers, two of them with a distal joint that mimics the one before it. -->
<robot name="mimic_wrist">
  <link name="base"><inertial><mass value="0.02"/><origin xyz="0 0 0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="1e-6"/></inertial></link>
  <link name="palm"><inertial><mass value="0.02"/><origin xyz="0 0 0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="1e-6"/></inertial></link>
  <link name="a1"><inertial><mass value="0.02"/><origin xyz="0 0 0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="1e-6"/></inertial></link>
  <link name="a2"><inertial><mass value="0.02"/><origin xyz="0 0 0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="1e-6"/></inertial></link>
  <link name="a3"><inertial><mass value="0.02"/><origin xyz="0 0 0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="1e-6"/></inertial></link>
  <link name="a_tip"/>
  <link name="b1"><inertial><mass value="0.02"/><origin xyz="0 0 0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="1e-6"/></inertial></link>
  <link name="b2"><inertial><mass value="0.02"/><origin xyz="0 0 0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="1e-6"/></inertial></link>
  <link name="c1"><inertial><mass value="0.02"/><origin xyz="0 0 0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="1e-6"/></inertial></link>
  <link name="c2"><inertial><mass value="0.02"/><origin xyz="0 0 0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="1e-6"/></inertial></link>
  <link name="c3"><inertial><mass value="0.02"/><origin xyz="0 0 0.01"/><inertia ixx="2e-6" ixy="0" ixz="0" iyy="2e-6" iyz="0" izz="1e-6"/></inertial></link>
  <joint name="wrist" type="revolute">
    <parent link="base"/>
    <child link="palm"/>
    <origin xyz="0 0 0.1" rpy="0 0.4 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.6" upper="0.6" effort="1" velocity="1"/>
  </joint>
  <joint name="a_abd" type="revolute">
    <parent link="palm"/>
    <child link="a1"/>
    <origin xyz="0.04 0.015 0.02" rpy="0 0 0.1"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.3" upper="0.3" effort="1" velocity="1"/>
  </joint>
  <joint name="a_flex" type="revolute">
    <parent link="a1"/>
    <child link="a2"/>
    <origin xyz="0 0 0.01" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <joint name="a_dip" type="revolute">
    <parent link="a2"/>
    <child link="a3"/>
    <origin xyz="0 0.002 0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.4" effort="1" velocity="1"/>
    <mimic joint="a_flex" multiplier="0.7" offset="0.1"/>
  </joint>
  <joint name="a_tip_fixed" type="fixed">
    <parent link="a3"/>
    <child link="a_tip"/>
    <origin xyz="0 0 0.02" rpy="0.3 0 0"/>
  </joint>
  <joint name="b_flex" type="revolute">
    <parent link="palm"/>
    <child link="b1"/>
    <origin xyz="0.04 -0.015 0.02" rpy="0 0 -0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.1" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <joint name="b_dip" type="revolute">
    <parent link="b1"/>
    <child link="b2"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="1.4" effort="1" velocity="1"/>
  </joint>
  <joint name="c_rot" type="revolute">
    <parent link="palm"/>
    <child link="c1"/>
    <origin xyz="-0.01 0.03 0" rpy="0.5 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="c_flex" type="revolute">
    <parent link="c1"/>
    <child link="c2"/>
    <origin xyz="0 0.01 0.02" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="1.2" effort="1" velocity="1"/>
  </joint>
  <joint name="c_dip" type="revolute">
    <parent link="c2"/>
    <child link="c3"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="0" effort="1" velocity="1"/>
    <mimic joint="c_flex" multiplier="-0.5" offset="0.0"/>
  </joint>
</robot>
