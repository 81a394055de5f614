"""A four-bar gripper written here: the closed linkage the hand loader solves (a test fixture).

Two mirrored fingers in the palm's x–z plane, hinges about y. Each is a four-bar: a crank
from the pivot ``A`` (driven: on the right by a position actuator, on the left by a joint
equality), a coupler from the crank's end ``B`` to ``C``, and a rocker from its pivot ``D``
through ``C`` up to a pad and a ``*_tip`` site; a connect equality joins the coupler's end to
the rocker at ``C``. ``parallelogram=True`` makes ``AB ∥ DC`` and ``AD ∥ BC`` of equal lengths,
where the rocker turns exactly as the crank does (the closed form).
"""

from __future__ import annotations

from pathlib import Path

CRANK = 0.05
"""Crank length (m), along +z at zero."""


def four_bar_gripper(folder: Path, parallelogram: bool = False) -> Path:
    """Write the gripper's MJCF into ``folder`` and return its path."""
    ax, dz = 0.025, 0.0
    dx, rocker = (0.045, CRANK) if parallelogram else (0.045, 0.045)
    if not parallelogram:
        dz = 0.01
    cx, cz = dx, dz + rocker  # C, the rocker's point the coupler meets at zero
    bcx, bcz = cx - ax, cz - CRANK  # the coupler from B = (ax, 0, CRANK)

    def side(s: str, sign: int) -> str:
        axis = f"0 {sign} 0"
        return f"""
      <body name="{s}_crank" pos="{sign * ax} 0 0">
        <joint name="{s}_crank" axis="{axis}" range="-0.35 0.5"/>
        <geom type="capsule" fromto="0 0 0 0 0 {CRANK}" size="0.003"/>
        <body name="{s}_coupler" pos="0 0 {CRANK}">
          <joint name="{s}_coupler" axis="{axis}" range="-2 2"/>
          <geom type="capsule" fromto="0 0 0 {sign * bcx} 0 {bcz}" size="0.002"/>
        </body>
      </body>
      <body name="{s}_rocker" pos="{sign * dx} 0 {dz}">
        <joint name="{s}_rocker" axis="{axis}" range="-2 2"/>
        <geom type="capsule" fromto="0 0 0 0 0 {rocker}" size="0.003"/>
        <body name="{s}_pad" pos="0 0 {rocker + 0.02}">
          <geom type="box" size="0.004 0.01 0.015"/>
          <site name="{s}_tip" pos="{-sign * 0.004} 0 0"/>
        </body>
      </body>"""

    text = f"""<mujoco model="four_bar_gripper">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 0" integrator="implicitfast"/>
  <default>
    <joint damping="0.5"/>
    <equality solref="0.004 1"/>
  </default>
  <worldbody>
    <body name="palm">
      <geom type="box" size="0.05 0.012 0.005" pos="0 0 -0.006"/>
      {side("right", 1)}{side("left", -1)}
    </body>
  </worldbody>
  <contact>
    <exclude body1="right_coupler" body2="right_rocker"/>
    <exclude body1="left_coupler" body2="left_rocker"/>
  </contact>
  <equality>
    <connect name="right_loop" body1="right_coupler" body2="right_rocker" anchor="{bcx} 0 {bcz}"/>
    <connect name="left_loop" body1="left_coupler" body2="left_rocker" anchor="{-bcx} 0 {bcz}"/>
    <joint name="mirror" joint1="left_crank" joint2="right_crank" polycoef="0 1 0 0 0"/>
  </equality>
  <actuator>
    <position name="grip" joint="right_crank" kp="20" ctrlrange="-0.35 0.5"/>
  </actuator>
</mujoco>
"""
    path = folder / ("parallelogram_gripper.xml" if parallelogram else "four_bar_gripper.xml")
    path.write_text(text)
    return path
