# Seven frictionless contacts on the faces of the cube [-1, 1]^3 (metres): form closure.
# Six frictionless contacts can never immobilise a 3-D body; seven placed like this do.
name: cube held by seven frictionless contacts
model: frictionless
contacts:
  - {position: [-0.4, 0.4, 1.0], normal: [0, 0, -1]}
  - {position: [-1.0, -0.4, -0.8], normal: [1, 0, 0]}
  - {position: [1.0, 0.0, -0.8], normal: [-1, 0, 0]}
  - {position: [0.4, -1.0, -0.8], normal: [0, 1, 0]}
  - {position: [0.0, 0.8, -1.0], normal: [0, 0, 1]}
  - {position: [0.8, 1.0, 0.0], normal: [0, -1, 0]}
  - {position: [-0.8, -0.8, -1.0], normal: [0, 0, 1]}
external_wrench: [0, 0, -10, 0, 0, 0]
objective: min_normal_sum
