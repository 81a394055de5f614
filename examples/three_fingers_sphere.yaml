# Three hard fingers 120 degrees apart on the equator of a 5 cm ball of 0.2 kg,
# holding it against gravity with the smallest peak normal force.
name: three fingers on a ball
model: hard
mu: 0.5
contacts:
  - position: [0.05, 0.0, 0.0]
    normal: [-1.0, 0.0, 0.0]
  - position: [-0.025, 0.0433013, 0.0]
    normal: [0.5, -0.8660254, 0.0]
  - position: [-0.025, -0.0433013, 0.0]
    normal: [0.5, 0.8660254, 0.0]
external_wrench: [0.0, 0.0, -1.962, 0.0, 0.0, 0.0]
objective: min_max_normal
