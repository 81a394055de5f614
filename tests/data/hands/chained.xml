<!-- graspkit test fixture, written by hand: couplings beyond one joint following another.
     a2 follows a1 and a3 follows a2 (a chain); b1 follows a1 from another finger; b3 is held
     by an equality without joint2; c1 follows the wrist, a base joint (so it is fixed while the
     wrist is held). Refs are nonzero so qpos0 enters every polynomial. -->
<mujoco model="chained">
  <compiler angle="radian"/>
  <default>
    <geom type="capsule" size="0.006" density="1000"/>
  </default>
  <worldbody>
    <body name="forearm" pos="0 0 0.3" euler="0 0.3 0">
      <geom fromto="0 0 -0.1 0 0 0"/>
      <body name="palm" pos="0 0 0.01">
        <joint name="wrist" axis="1 0 0" range="-0.5 0.8" ref="0.2"/>
        <geom type="box" size="0.04 0.04 0.01"/>
        <body name="a_base" pos="0.03 0.02 0.01">
          <joint name="a1" axis="0 1 0" range="-0.3 1.2" ref="0.1"/>
          <geom fromto="0 0 0 0 0 0.03"/>
          <body name="a_mid" pos="0 0 0.03">
            <joint name="a2" axis="0 1 0" pos="0 0 0.001"/>
            <geom fromto="0 0 0 0 0 0.03"/>
            <body name="a_dist" pos="0 0 0.03" euler="0.1 0 0">
              <joint name="a3" axis="0 1 0" ref="-0.1"/>
              <geom fromto="0 0 0 0 0 0.02"/>
              <site name="a_tip" pos="0 0 0.02" size="0.003"/>
            </body>
          </body>
        </body>
        <body name="b_base" pos="0.03 -0.02 0.01">
          <joint name="b1" axis="0 1 0" ref="0.3"/>
          <geom fromto="0 0 0 0 0 0.03"/>
          <body name="b_slider" pos="0 0 0.03">
            <joint name="b2" type="slide" axis="0 0 1" range="0 0.015"/>
            <geom fromto="0 0 0 0 0 0.02"/>
            <body name="b_dist" pos="0 0 0.02">
              <joint name="b3" axis="1 0 0" ref="0.05"/>
              <geom fromto="0 0 0 0 0.01 0.02"/>
              <site name="b_tip" pos="0 0.01 0.02" size="0.003"/>
            </body>
          </body>
        </body>
        <body name="c_base" pos="-0.03 0.03 0" euler="0.6 0 0">
          <joint name="c1" axis="0 0 1" ref="-0.2"/>
          <geom fromto="0 0 0 0 0.02 0"/>
          <body name="c_dist" pos="0 0.02 0">
            <joint name="c2" axis="1 0 0" range="0 1.2"/>
            <geom fromto="0 0 0 0 0.03 0"/>
            <site name="c_tip" pos="0 0.03 0" size="0.003"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint name="a2_follows_a1" joint1="a2" joint2="a1" polycoef="0.05 0.9 -0.2 0 0"/>
    <joint name="a3_follows_a2" joint1="a3" joint2="a2" polycoef="0 0.5 0 0.1 0"/>
    <joint name="b1_follows_a1" joint1="b1" joint2="a1" polycoef="0.02 -0.6 0 0 0"/>
    <joint name="b3_held" joint1="b3" polycoef="0.25 0 0 0 0"/>
    <joint name="c1_follows_wrist" joint1="c1" joint2="wrist" polycoef="0.1 0.5 0 0 0"/>
  </equality>
</mujoco>
