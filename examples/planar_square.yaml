# A planar square [-1, 1]^2 held by four frictionless contacts placed as a pinwheel:
# wrenches (f_x, f_y, tau_z) = (-1, 0, 0.5), (1, 0, 0.5), (0, -1, -0.5), (0, 1, -0.5)
# sum to zero with positive weights and span R^3, so the grasp is force closure.
name: planar pinwheel
model: frictionless
contacts:
  - {position: [1.0, 0.5], normal: [-1, 0]}
  - {position: [-1.0, -0.5], normal: [1, 0]}
  - {position: [0.5, 1.0], normal: [0, -1]}
  - {position: [-0.5, -1.0], normal: [0, 1]}
external_wrench: [0.0, -1.0, 0.0]
objective: min_norm
