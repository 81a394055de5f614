# A 3 cm ball rolled around a closed square on a table (holonomy).
# Legs 1 and 2 roll along the ball's equator and a meridian; leg 3 rolls along the latitude
# u = -0.6 with the spin omega_z = tan(0.6) that keeps the contact angle psi at 0; leg 4 rolls back
# up the meridian. The contact point on the table goes round a square of side 0.03 * 0.6 m and
# comes back, but the ball does not: it comes back turned, touching the table at another point.
name: ball rolled around a square
finger: {type: sphere, radius: 0.03}
object: {type: plane}
contact: {alpha_f: [0.0, 0.0], alpha_o: [0.0, 0.0], psi: 0.0}
inputs:
  - {duration: 0.6, omega: [1.0, 0.0, 0.0]}
  - {duration: 0.6, omega: [0.0, 1.0, 0.0]}
  - {duration: 0.6, omega: [-1.0, 0.0, 0.684136808341692]}
  - {duration: 0.6, omega: [0.0, -1.0, 0.0]}
samples: 121
