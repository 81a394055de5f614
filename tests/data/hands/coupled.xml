<!-- graspkit test fixture, written by hand: a palm on a fixed mount and three fingers.
     index_dip follows index_flex through a nonlinear joint equality; both have a nonzero
     ref (so qpos0 != 0 enters the polynomial). The middle finger has a slide, an unlimited
     hinge and an inactive equality (ignored). index_touch_tip is a sensor's site, not a tip. -->
<mujoco model="coupled">
  <compiler angle="radian"/>
  <default>
    <geom type="capsule" size="0.006" density="1000"/>
  </default>
  <worldbody>
    <body name="mount" pos="0.1 -0.2 0.3" euler="0.3 0.2 0.1">
      <body name="palm" pos="0 0 0.02">
        <geom type="box" size="0.04 0.04 0.01"/>
        <body name="index_base" pos="0.02 0.03 0.01" euler="0 0.2 0">
          <joint name="index_abd" axis="1 0 0" range="-0.4 0.4"/>
          <geom fromto="0 0 0 0 0 0.01"/>
          <body name="index_prox" pos="0 0 0.01">
            <joint name="index_flex" axis="0 1 0" range="-0.2 1.4" ref="0.3"/>
            <geom fromto="0 0 0 0 0 0.04"/>
            <body name="index_dist" pos="0 0 0.04" euler="0.1 0 0">
              <joint name="index_dip" axis="0 1 0" pos="0 0 0.002" ref="-0.2"/>
              <geom fromto="0 0 0 0 0 0.03"/>
              <site name="index_touch_tip" pos="0 0 0.028" size="0.004"/>
              <site name="index_tip" pos="0.003 0 0.03" euler="0.2 -0.1 0.4" size="0.003"/>
            </body>
          </body>
        </body>
        <body name="middle_base" pos="0.02 -0.01 0.01">
          <joint name="middle_flex" axis="0 1 0" range="-0.3 1.5"/>
          <geom fromto="0 0 0 0 0 0.03"/>
          <body name="middle_slider" pos="0 0 0.03">
            <joint name="middle_slide" type="slide" axis="0 0.6 0.8" range="0 0.02"/>
            <geom fromto="0 0 0 0 0 0.02"/>
            <body name="middle_dist" pos="0 0 0.02">
              <joint name="middle_roll" axis="0 0 1"/>
              <geom fromto="0 0 0 0.01 0 0.02"/>
              <site name="middle_tip" pos="0.01 0 0.02" size="0.003"/>
            </body>
          </body>
        </body>
        <body name="thumb_base" pos="-0.03 0.03 0" quat="0.9 0.3 0.1 0.2">
          <joint name="thumb_rot" axis="0 0 1" range="-1 1" ref="0.5"/>
          <geom fromto="0 0 0 0 0.02 0"/>
          <body name="thumb_dist" pos="0 0.02 0">
            <joint name="thumb_flex" axis="1 0 0" pos="0 0 0.001" range="0 1.2"/>
            <geom fromto="0 0 0 0 0.03 0"/>
            <site name="thumb_tip" pos="0 0.03 0" size="0.003"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <joint name="index_coupling" joint1="index_dip" joint2="index_flex" polycoef="0.1 0.8 0.3 0 0"/>
    <joint name="switched_off" joint1="middle_roll" joint2="middle_flex" polycoef="0 1 0 0 0"
           active="false"/>
  </equality>
  <sensor>
    <touch name="index_touch" site="index_touch_tip"/>
  </sensor>
</mujoco>
