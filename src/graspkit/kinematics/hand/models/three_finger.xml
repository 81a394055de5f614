<!-- A three-finger hand: fingers 120 degrees apart on a 4 cm palm radius, each with an
     abduction hinge about the palm normal and two flexion hinges (9 joints). -->
<mujoco model="three_finger">
  <compiler angle="radian"/>
  <worldbody>
    <body name="palm" pos="0 0 0">
      <geom type="cylinder" size="0.05 0.008"/>
      <body name="f0_base" pos="0.040000 0.000000 0">
        <joint name="f0_abduct" type="hinge" axis="0 0 1" range="-0.5 0.5"/>
        <geom type="sphere" size="0.008"/>
        <body name="f0_proximal" pos="0 0 0.01">
          <joint name="f0_flex0" type="hinge" axis="-0.000000 1.000000 0" range="-1.0 1.6"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.007"/>
          <body name="f0_tip" pos="0 0 0.05">
            <joint name="f0_flex1" type="hinge" axis="-0.000000 1.000000 0" range="0 1.6"/>
            <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.007"/>
            <site name="f0_tip_site" pos="0 0 0.04"/>
          </body>
        </body>
      </body>
      <body name="f1_base" pos="-0.020000 0.034641 0">
        <joint name="f1_abduct" type="hinge" axis="0 0 1" range="-0.5 0.5"/>
        <geom type="sphere" size="0.008"/>
        <body name="f1_proximal" pos="0 0 0.01">
          <joint name="f1_flex0" type="hinge" axis="-0.866025 -0.500000 0" range="-1.0 1.6"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.007"/>
          <body name="f1_tip" pos="0 0 0.05">
            <joint name="f1_flex1" type="hinge" axis="-0.866025 -0.500000 0" range="0 1.6"/>
            <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.007"/>
            <site name="f1_tip_site" pos="0 0 0.04"/>
          </body>
        </body>
      </body>
      <body name="f2_base" pos="-0.020000 -0.034641 0">
        <joint name="f2_abduct" type="hinge" axis="0 0 1" range="-0.5 0.5"/>
        <geom type="sphere" size="0.008"/>
        <body name="f2_proximal" pos="0 0 0.01">
          <joint name="f2_flex0" type="hinge" axis="0.866025 -0.500000 0" range="-1.0 1.6"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.05" size="0.007"/>
          <body name="f2_tip" pos="0 0 0.05">
            <joint name="f2_flex1" type="hinge" axis="0.866025 -0.500000 0" range="0 1.6"/>
            <geom type="capsule" fromto="0 0 0 0 0 0.04" size="0.007"/>
            <site name="f2_tip_site" pos="0 0 0.04"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <!-- The proximal links start inside the palm's rim (their knuckles sit between them): as
       DexGraspBench does for its Shadow hand, their contact with the palm is excluded. -->
  <contact>
    <exclude body1="palm" body2="f0_proximal"/>
    <exclude body1="palm" body2="f1_proximal"/>
    <exclude body1="palm" body2="f2_proximal"/>
  </contact>
</mujoco>
