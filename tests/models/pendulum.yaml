# pendulum.yaml — a uniform rod on a frictionless pin to the world, for
# closed-form checks (period, energy).  Not a walker: no legs, contacts,
# muscles or controller.
#   m = 1 kg, l = 2 m (the rod of thesis 3.1.2), izz = m l^2 / 12 about the COM,
#   COM at mid-length.  At angle 0 the rod hangs straight down from the pin.
#   Small-swing natural frequency sqrt(m g d / I_pin) = sqrt(9.81 / (2/3 x 2))
#   = 2.712 rad/s (thesis Eq. 3.2: 2.711).
name: pendulum

simulation:
  t_end: 6.0         # s, the thesis 3.1.2 run length
  rtol: 1.0e-8       # tight: closed-form comparisons
  atol: 1.0e-10
  out_rate: 100.0    # Hz
  gravity: 9.81

bodies:
  - name: rod
    mass: 1.0
    izz: 0.3333333333333333   # m l^2 / 12
    length: 2.0
    com: [0.0, -1.0]          # mid-length, below the pin
    joint: {name: pin, type: pin, pos: [0.0, 0.0]}   # pivot at the world origin; not driven
