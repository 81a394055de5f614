<!-- graspkit test fixture, written by hand: a scene. A floor, a table (a static body), a
     free-jointed box beside the hand and a free-jointed palm with two fingers and no tip
     sites, so the fingertips are the leaf bodies. -->
<mujoco model="scene">
  <compiler angle="radian"/>
  <default>
    <geom type="capsule" size="0.006" density="1000"/>
  </default>
  <worldbody>
    <light pos="0 0 2"/>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="table" pos="0.5 0 0.4">
      <geom type="box" size="0.4 0.4 0.02"/>
      <body name="table_leg" pos="0.35 0.35 -0.2">
        <geom type="box" size="0.02 0.02 0.2"/>
      </body>
    </body>
    <body name="object" pos="0.45 0.05 0.46">
      <freejoint name="object_free"/>
      <geom type="box" size="0.03 0.03 0.03" density="300"/>
      <site name="object_center" size="0.005"/>
    </body>
    <body name="palm" pos="0.3 -0.1 0.6" quat="0.8 0.2 -0.3 0.4">
      <freejoint name="palm_free"/>
      <geom type="box" size="0.04 0.03 0.01"/>
      <body name="left_prox" pos="0.03 0.02 0">
        <joint name="left_abd" axis="1 0 0" range="-0.5 0.5"/>
        <joint name="left_flex" axis="0 1 0" range="0 1.5"/>
        <geom fromto="0 0 0 0 0 0.04"/>
        <body name="left_dist" pos="0 0 0.04">
          <joint name="left_dip" axis="0 1 0" range="0 1.3"/>
          <geom fromto="0 0 0 0 0 0.03"/>
        </body>
      </body>
      <body name="right_prox" pos="0.03 -0.02 0" euler="0 0 0.3">
        <joint name="right_flex" axis="0 1 0" range="0 1.5"/>
        <geom fromto="0 0 0 0 0 0.04"/>
        <body name="right_dist" pos="0 0 0.04">
          <joint name="right_dip" axis="0 1 0" range="0 1.3"/>
          <geom fromto="0 0 0 0 0 0.03"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
