# double_pendulum.yaml — two uniform rods, the first on a pin to the world, the
# second hinged to its lower end by a free revolute joint (a passive joint with
# no spring or damper).  For energy-conservation and peer-engine checks.
#   Each rod: m = 1 kg, l = 2 m, izz = m l^2 / 12, COM at mid-length.
name: double_pendulum

simulation:
  t_end: 10.0
  rtol: 1.0e-8
  atol: 1.0e-10
  out_rate: 100.0
  gravity: 9.81

bodies:
  - name: upper
    mass: 1.0
    izz: 0.3333333333333333
    length: 2.0
    com: [0.0, -1.0]
    joint: {name: shoulder, type: pin, pos: [0.0, 0.0]}
  - name: lower
    parent: upper
    mass: 1.0
    izz: 0.3333333333333333
    length: 2.0
    com: [0.0, -1.0]
    joint: {name: elbow, type: passive, pos: [0.0, -2.0], k: 0.0, c: 0.0, rest: 0.0}
