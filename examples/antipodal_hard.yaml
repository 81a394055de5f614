# Two antipodal hard fingers: they squeeze, but cannot resist a rotation about the line
# through the contacts (rank G = 5), so this is NOT force closure, whatever mu is.
name: antipodal hard fingers
model: hard
mu: 0.8
contacts:
  - position: [0.04, 0.0, 0.0]
    normal: [-1.0, 0.0, 0.0]
  - position: [-0.04, 0.0, 0.0]
    normal: [1.0, 0.0, 0.0]
external_wrench: [0.0, 0.0, -1.0, 0.0, 0.0, 0.0]
objective: min_normal_sum
