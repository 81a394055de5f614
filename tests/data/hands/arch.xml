<!-- graspkit test fixture, written by hand: a palm arch. The joint "arch" sits on a body
     below the palm that carries the ring and little fingers, so it moves two fingertips;
     the index finger is on the palm itself. -->
<mujoco model="arch">
  <compiler angle="radian"/>
  <default>
    <geom type="capsule" size="0.006" density="1000"/>
  </default>
  <worldbody>
    <body name="mount" pos="0 0.1 0.2" euler="0.4 0 -0.3">
      <body name="palm">
        <geom type="box" size="0.04 0.04 0.01"/>
        <body name="index_prox" pos="0.03 0.03 0.01">
          <joint name="index_flex" axis="0 1 0" range="0 1.5"/>
          <geom fromto="0 0 0 0 0 0.04"/>
          <body name="index_dist" pos="0 0 0.04">
            <joint name="index_dip" axis="0 1 0" range="0 1.3"/>
            <geom fromto="0 0 0 0 0 0.03"/>
            <site name="index_tip" pos="0 0 0.03" size="0.003"/>
          </body>
        </body>
        <body name="metacarpal" pos="-0.01 -0.02 0.005">
          <joint name="arch" axis="0.9 0.1 0.4" pos="-0.02 0 0" range="0 0.7"/>
          <geom fromto="-0.02 0 0 0.02 -0.02 0"/>
          <body name="ring_prox" pos="0.04 0 0.01">
            <joint name="ring_flex" axis="0 1 0" range="0 1.5"/>
            <geom fromto="0 0 0 0 0 0.04"/>
            <body name="ring_dist" pos="0 0 0.04">
              <joint name="ring_dip" axis="0 1 0" range="0 1.3"/>
              <geom fromto="0 0 0 0 0 0.03"/>
              <site name="ring_tip" pos="0 0 0.03" size="0.003"/>
            </body>
          </body>
          <body name="little_prox" pos="0.035 -0.025 0.01">
            <joint name="little_flex" axis="0 1 0" range="0 1.5"/>
            <geom fromto="0 0 0 0 0 0.035"/>
            <site name="little_tip" pos="0 0 0.035" size="0.003"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
