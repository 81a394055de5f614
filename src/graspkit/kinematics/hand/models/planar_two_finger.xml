<!-- The planar two-finger hand of textbook examples (MLS ch. 5): two 2R fingers on a palm,
     moving in the x-z plane (hinges about y). Link lengths 5 cm, fingers 6 cm apart. -->
<mujoco model="planar_two_finger">
  <compiler angle="radian"/>
  <worldbody>
    <body name="palm" pos="0 0 0">
      <geom type="box" size="0.05 0.01 0.005"/>
      <body name="left_proximal" pos="-0.03 0 0">
        <joint name="left_0" type="hinge" axis="0 1 0" range="-1.57 1.57"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.005"/>
        <body name="left_tip" pos="0 0 0.05">
          <joint name="left_1" type="hinge" axis="0 1 0" range="-1.57 1.57"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.005"/>
          <site name="left_tip_site" pos="0 0 0.05"/>
        </body>
      </body>
      <body name="right_proximal" pos="0.03 0 0">
        <joint name="right_0" type="hinge" axis="0 1 0" range="-1.57 1.57"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.005"/>
        <body name="right_tip" pos="0 0 0.05">
          <joint name="right_1" type="hinge" axis="0 1 0" range="-1.57 1.57"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.005"/>
          <site name="right_tip_site" pos="0 0 0.05"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
