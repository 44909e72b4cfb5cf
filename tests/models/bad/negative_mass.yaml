# expect: 6: bodies[0].mass: must be in (0, 10000] (got -1)
name: bad
simulation: {t_end: 1.0, rtol: 1.0e-6, atol: 1.0e-8, out_rate: 100, gravity: 9.81}
bodies:
  - name: rod
    mass: -1.0
    izz: 0.1
    length: 1.0
    com: [0.0, -0.5]
    joint: {name: pin, type: pin, pos: [0.0, 0.0]}
