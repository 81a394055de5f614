<?xml version="1.0"?>
<!-- graspkit test fixture, written by hand: two fingers and no <inertial> anywhere (masses
     must not matter). The root link and the tip links are fixed: MuJoCo would fuse them into
     their parents, the loader keeps them as bodies. f2_spin is continuous (no limit). -->
<robot name="two_finger_no_inertial">
  <link name="palm">
    <collision><geometry><box size="0.08 0.06 0.02"/></geometry></collision>
  </link>
  <link name="f1_base"/>
  <link name="f1_prox"/>
  <link name="f1_dist"/>
  <link name="f1_tip"/>
  <link name="f2_slider"/>
  <link name="f2_roll"/>
  <link name="f2_tip"/>

  <joint name="f1_abd" type="revolute">
    <parent link="palm"/>
    <child link="f1_base"/>
    <origin xyz="0.03 0.02 0.01" rpy="0.1 -0.2 0.3"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="1" velocity="1"/>
  </joint>
  <joint name="f1_flex" type="revolute">
    <parent link="f1_base"/>
    <child link="f1_prox"/>
    <origin xyz="0 0.005 0.02" rpy="0 0.3 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.2" upper="1.5" effort="1" velocity="1"/>
  </joint>
  <joint name="f1_dip" type="revolute">
    <parent link="f1_prox"/>
    <child link="f1_dist"/>
    <origin xyz="0.002 0 0.04" rpy="0.05 0 -0.1"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="0" upper="1.2" effort="1" velocity="1"/>
  </joint>
  <joint name="f1_tip_fixed" type="fixed">
    <parent link="f1_dist"/>
    <child link="f1_tip"/>
    <origin xyz="0 0 0.025" rpy="0.2 0 0"/>
  </joint>

  <joint name="f2_slide" type="prismatic">
    <parent link="palm"/>
    <child link="f2_slider"/>
    <origin xyz="-0.03 0 0.01" rpy="0 0 0.5"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.03" effort="1" velocity="1"/>
  </joint>
  <joint name="f2_spin" type="continuous">
    <parent link="f2_slider"/>
    <child link="f2_roll"/>
    <origin xyz="0 0.01 0.03" rpy="0 0 0"/>
    <axis xyz="1 1 0"/>
  </joint>
  <joint name="f2_tip_fixed" type="fixed">
    <parent link="f2_roll"/>
    <child link="f2_tip"/>
    <origin xyz="0.01 0 0.02"/>
  </joint>
</robot>
