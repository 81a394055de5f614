<!-- A four-finger, 16-joint hand with Allegro-like dimensions (index, middle, ring and an
     opposed thumb; each finger four hinges), primitive link geometry. -->
<mujoco model="allegro_like">
  <compiler angle="radian"/>
  <worldbody>
    <body name="palm" pos="0 0 0">
      <geom type="box" pos="0 0 0.0475" size="0.0204 0.0565 0.0475"/>
      <body name="index_base" pos="0 0.0435 0.093" quat="1 0 0 0">
        <joint name="index_0" type="hinge" axis="1 0 0" range="-0.47 0.47"/>
        <geom type="box" size="0.0098 0.0098 0.008"/>
        <body name="index_proximal" pos="0 0 0.0164">
          <joint name="index_1" type="hinge" axis="0 1 0" range="-0.196 1.61"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.054" size="0.0098"/>
          <body name="index_medial" pos="0 0 0.054">
            <joint name="index_2" type="hinge" axis="0 1 0" range="-0.174 1.709"/>
            <geom type="capsule" fromto="0 0 0 0 0 0.0384" size="0.0098"/>
            <body name="index_tip" pos="0 0 0.0384">
              <joint name="index_3" type="hinge" axis="0 1 0" range="-0.227 1.618"/>
              <geom type="capsule" fromto="0 0 0 0 0 0.0424" size="0.0098"/>
              <site name="index_tip_site" pos="0 0 0.0424"/>
            </body>
          </body>
        </body>
      </body>
      <body name="middle_base" pos="0 0 0.0957" quat="1 0 0 0">
        <joint name="middle_0" type="hinge" axis="1 0 0" range="-0.47 0.47"/>
        <geom type="box" size="0.0098 0.0098 0.008"/>
        <body name="middle_proximal" pos="0 0 0.0164">
          <joint name="middle_1" type="hinge" axis="0 1 0" range="-0.196 1.61"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.054" size="0.0098"/>
          <body name="middle_medial" pos="0 0 0.054">
            <joint name="middle_2" type="hinge" axis="0 1 0" range="-0.174 1.709"/>
            <geom type="capsule" fromto="0 0 0 0 0 0.0384" size="0.0098"/>
            <body name="middle_tip" pos="0 0 0.0384">
              <joint name="middle_3" type="hinge" axis="0 1 0" range="-0.227 1.618"/>
              <geom type="capsule" fromto="0 0 0 0 0 0.0424" size="0.0098"/>
              <site name="middle_tip_site" pos="0 0 0.0424"/>
            </body>
          </body>
        </body>
      </body>
      <body name="ring_base" pos="0 -0.0435 0.093" quat="1 0 0 0">
        <joint name="ring_0" type="hinge" axis="1 0 0" range="-0.47 0.47"/>
        <geom type="box" size="0.0098 0.0098 0.008"/>
        <body name="ring_proximal" pos="0 0 0.0164">
          <joint name="ring_1" type="hinge" axis="0 1 0" range="-0.196 1.61"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.054" size="0.0098"/>
          <body name="ring_medial" pos="0 0 0.054">
            <joint name="ring_2" type="hinge" axis="0 1 0" range="-0.174 1.709"/>
            <geom type="capsule" fromto="0 0 0 0 0 0.0384" size="0.0098"/>
            <body name="ring_tip" pos="0 0 0.0384">
              <joint name="ring_3" type="hinge" axis="0 1 0" range="-0.227 1.618"/>
              <geom type="capsule" fromto="0 0 0 0 0 0.0424" size="0.0098"/>
              <site name="ring_tip_site" pos="0 0 0.0424"/>
            </body>
          </body>
        </body>
      </body>
      <body name="thumb_base" pos="-0.0182 0.0192 0.0131" quat="0.5 -0.5 0.5 0.5">
        <joint name="thumb_0" type="hinge" axis="1 0 0" range="0.263 1.396"/>
        <geom type="box" size="0.0098 0.0098 0.008"/>
        <body name="thumb_proximal" pos="0 0 0.0179">
          <joint name="thumb_1" type="hinge" axis="0 1 0" range="-0.105 1.163"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.0177" size="0.0098"/>
          <body name="thumb_medial" pos="0 0 0.0177">
            <joint name="thumb_2" type="hinge" axis="0 1 0" range="-0.189 1.644"/>
            <geom type="capsule" fromto="0 0 0 0 0 0.0514" size="0.0098"/>
            <body name="thumb_tip" pos="0 0 0.0514">
              <joint name="thumb_3" type="hinge" axis="0 1 0" range="-0.162 1.719"/>
              <geom type="capsule" fromto="0 0 0 0 0 0.0423" size="0.0098"/>
              <site name="thumb_tip_site" pos="0 0 0.0423"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <!-- The thumb's first links are mounted inside the palm's box (as the Allegro's are): as
       DexGraspBench does for its Shadow hand, their contact with the palm is excluded. -->
  <contact>
    <exclude body1="palm" body2="thumb_proximal"/>
    <exclude body1="palm" body2="thumb_medial"/>
  </contact>
</mujoco>
