<!-- graspkit test fixture, written by hand: a finger closed into a loop by a connect
     equality ("loop"), which a serial-chain hand cannot represent. -->
<mujoco model="connect">
  <compiler angle="radian"/>
  <default>
    <geom type="capsule" size="0.006" density="1000"/>
  </default>
  <worldbody>
    <body name="palm" pos="0 0 0.1">
      <geom type="box" size="0.04 0.04 0.01"/>
      <body name="a_prox" pos="0.02 0 0.01">
        <joint name="a_flex" axis="0 1 0" range="0 1.5"/>
        <geom fromto="0 0 0 0 0 0.04"/>
        <body name="a_dist" pos="0 0 0.04">
          <joint name="a_dip" axis="0 1 0" range="0 1.3"/>
          <geom fromto="0 0 0 0 0 0.03"/>
          <site name="a_tip" pos="0 0 0.03" size="0.003"/>
        </body>
      </body>
      <body name="b_prox" pos="-0.02 0 0.01">
        <joint name="b_flex" axis="0 1 0" range="-1.5 0"/>
        <geom fromto="0 0 0 0 0 0.04"/>
        <site name="b_tip" pos="0 0 0.04" size="0.003"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="loop" body1="a_dist" body2="b_prox" anchor="0 0 0.03"/>
  </equality>
</mujoco>
